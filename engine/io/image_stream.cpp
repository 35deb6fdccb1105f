#include "engine/io/image_stream.h"

#include <atomic>
#include <string>
#include <system_error>
#include <unistd.h>

#include "engine/io/atomic_file.h"
#include "engine/io/png_codec.h"

namespace spt::io {
namespace fs = std::filesystem;

struct ImageStreamWriter::Impl {
  std::unique_ptr<ScanlineWriter> out;
};

ImageStreamWriter::ImageStreamWriter(const fs::path& path, int width, int height, int channels, PixelType type)
    : impl_(std::make_unique<Impl>()), path_(path), width_(width), height_(height), channels_(channels) {
  checkWritable(path);
  static std::atomic<int> counter{0};
  tmp_ = path;
  tmp_.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                        std::to_string(counter++) + path.extension().string());
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") impl_->out = makePngWriter(tmp_, path.string(), width, height, channels, type);
  else if (ext == ".exr") impl_->out = makeExrWriter(tmp_, path.string(), width, height, channels);
  else throw IoError(path.string() + ": streamed outputs are PNG or EXR");
}

ImageStreamWriter::~ImageStreamWriter() {
  if (done_) return;
  impl_->out.reset();
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void ImageStreamWriter::writeRows(int rows, const float* pixels) {
  if (rows <= 0) return;
  if (next_ + rows > height_) throw std::logic_error("ImageStreamWriter: too many rows");
  impl_->out->writeRows(rows, pixels);
  next_ += rows;
}

void ImageStreamWriter::finish() {
  if (next_ != height_) throw std::logic_error("ImageStreamWriter: image incomplete");
  impl_->out->finish();
  impl_->out.reset();
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) {
    fs::remove(tmp_, ec);
    throw IoError(path_.string() + ": cannot move the finished file into place");
  }
  done_ = true;
}

}  // namespace spt::io
