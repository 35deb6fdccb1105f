#include "engine/io/image_stream.h"

#include <OpenImageIO/imageio.h>

#include <atomic>
#include <string>
#include <system_error>
#include <unistd.h>

#include "engine/io/atomic_file.h"
#include "engine/io/quiet_stderr.h"

namespace spt::io {
namespace fs = std::filesystem;

struct ImageStreamWriter::Impl {
  std::unique_ptr<OIIO::ImageOutput> out;
};

ImageStreamWriter::ImageStreamWriter(const fs::path& path, int width, int height, int channels, PixelType type)
    : impl_(std::make_unique<Impl>()), path_(path), width_(width), height_(height), channels_(channels) {
  checkWritable(path);
  static std::atomic<int> counter{0};
  tmp_ = path;
  tmp_.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                        std::to_string(counter++) + path.extension().string());
  impl_->out = OIIO::ImageOutput::create(path.string());
  if (!impl_->out) throw IoError(path.string() + ": unsupported image format for writing");
  const OIIO::TypeDesc td = type == PixelType::U8    ? OIIO::TypeDesc::UINT8
                            : type == PixelType::U16 ? OIIO::TypeDesc::UINT16
                                                     : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(width, height, channels, td);
  // No time stamp in the file: the same pixels give the same bytes (recipes reproduce files).
  spec.attribute("DateTime", "");
  if (!impl_->out->open(tmp_.string(), spec))
    throw IoError(path.string() + ": cannot open for writing (" + impl_->out->geterror() + ")");
}

ImageStreamWriter::~ImageStreamWriter() {
  if (done_) return;
  if (impl_->out) {
    QuietStderr quiet;  // closing a PNG abandoned before its rows makes libpng print
    impl_->out->close();
  }
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void ImageStreamWriter::writeRows(int rows, const float* pixels) {
  if (rows <= 0) return;
  if (next_ + rows > height_) throw std::logic_error("ImageStreamWriter: too many rows");
  if (!impl_->out->write_scanlines(next_, next_ + rows, 0, OIIO::TypeDesc::FLOAT, pixels))
    throw IoError(path_.string() + ": write failed (" + impl_->out->geterror() + ")");
  next_ += rows;
}

void ImageStreamWriter::finish() {
  if (next_ != height_) throw std::logic_error("ImageStreamWriter: image incomplete");
  if (!impl_->out->close()) throw IoError(path_.string() + ": write failed (" + impl_->out->geterror() + ")");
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
