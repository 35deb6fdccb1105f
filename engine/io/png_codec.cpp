#include "engine/io/png_codec.h"

#include <png.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfTestFile.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "engine/io/atomic_file.h"

namespace spt::io {
namespace fs = std::filesystem;

namespace {

// libpng reports through these: the first error is kept (and longjmp'd out of), warnings are
// dropped, so nothing reaches stderr and the failure is one line.
struct PngErrors {
  std::string message;
  jmp_buf jump;
};
void pngError(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngErrors*>(png_get_error_ptr(png));
  if (e->message.empty()) e->message = msg ? msg : "libpng error";
  std::longjmp(e->jump, 1);
}
void pngWarning(png_structp, png_const_charp) {}

struct File {
  FILE* f = nullptr;
  explicit File(const fs::path& p, const char* mode) : f(std::fopen(p.c_str(), mode)) {}
  ~File() {
    if (f) std::fclose(f);
  }
};

void checkSize(const fs::path& path, uint64_t w, uint64_t h, size_t maxPixels) {
  if (w == 0 || h == 0) throw IoError(path.string() + ": image has no pixels");
  if (w * h > maxPixels)
    throw IoError(path.string() + ": image is " + std::to_string(w) + "x" + std::to_string(h) + ", larger than the " +
                  std::to_string(maxPixels) + "-pixel limit");
}

uint16_t toInt(float v, float max) {
  if (!(v > 0.0f)) return 0;  // NaN and negatives
  if (v >= 1.0f) return uint16_t(max);
  return uint16_t(v * max + 0.5f);
}

}  // namespace

bool isPngFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char sig[8] = {};
  return in.read(reinterpret_cast<char*>(sig), 8) && png_sig_cmp(sig, 0, 8) == 0;
}

bool isExrFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char m[4] = {};
  return in.read(reinterpret_cast<char*>(m), 4) && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
}

// ---- PNG ----

Image readPng(const fs::path& path, size_t maxPixels, int* alphaChannel) {
  File file(path, "rb");
  if (!file.f) throw IoError(path.string() + ": cannot open (" + std::strerror(errno) + ")");
  PngErrors errors;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &errors, pngError, pngWarning);
  if (!png) throw IoError(path.string() + ": cannot read image (out of memory)");
  png_infop info = png_create_info_struct(png);
  Image img;
  std::vector<png_bytep> rows;
  std::vector<unsigned char> raw;
  // Everything between setjmp and the end stays in plain objects declared above (no destructor
  // skipped by longjmp holds anything but memory freed below).
  if (setjmp(errors.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw IoError(path.string() + ": cannot read image (" + errors.message + ")");
  }
  png_init_io(png, file.f);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (w == 0 || h == 0 || uint64_t(w) * h > maxPixels) {
    png_destroy_read_struct(&png, &info, nullptr);
    checkSize(path, w, h, maxPixels);
  }
  const int colourType = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  png_set_expand(png);  // palette → RGB, grey < 8 bits → 8 bits, tRNS → alpha
  if (depth == 16) png_set_swap(png);  // little-endian 16-bit words
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int outDepth = png_get_bit_depth(png, info);
  const size_t rowBytes = png_get_rowbytes(png, info);
  raw.resize(rowBytes * h);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = raw.data() + y * rowBytes;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);

  img.width = int(w);
  img.height = int(h);
  img.channels = channels;
  img.bitsPerChannel = outDepth;
  img.pixels.resize(size_t(w) * h * channels);
  const size_t n = img.pixels.size();
  if (outDepth == 16) {
    const float s = 1.0f / 65535.0f;
    for (size_t k = 0; k < n; ++k) {
      uint16_t v;
      std::memcpy(&v, raw.data() + 2 * k, 2);
      img.pixels[k] = float(v) * s;
    }
  } else {
    const float s = 1.0f / 255.0f;
    for (size_t k = 0; k < n; ++k) img.pixels[k] = float(raw[k]) * s;
  }
  if (alphaChannel) {
    const bool alpha = (colourType & PNG_COLOR_MASK_ALPHA) || channels == 2 || channels == 4;
    *alphaChannel = alpha ? channels - 1 : -1;
  }
  return img;
}

namespace {

class PngWriter : public ScanlineWriter {
 public:
  PngWriter(const fs::path& file, const std::string& name, int w, int h, int c, PixelType type)
      : file_(file, "wb"), name_(name), w_(w), h_(h), c_(c), sixteen_(type == PixelType::U16) {
    if (!file_.f) throw IoError(name + ": cannot open for writing (" + std::strerror(errno) + ")");
    if (c < 1 || c > 4) throw IoError(name + ": PNG has 1 to 4 channels, not " + std::to_string(c));
    if (type == PixelType::F32) throw IoError(name + ": PNG holds 8 or 16-bit integers, not floats");
    png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, &errors_, pngError, pngWarning);
    info_ = png_ ? png_create_info_struct(png_) : nullptr;
    if (!png_ || !info_) throw IoError(name + ": cannot write (out of memory)");
    if (setjmp(errors_.jump)) throw IoError(name_ + ": write failed (" + errors_.message + ")");
    png_init_io(png_, file_.f);
    static const int kTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                 PNG_COLOR_TYPE_RGB_ALPHA};
    png_set_IHDR(png_, info_, png_uint_32(w), png_uint_32(h), sixteen_ ? 16 : 8, kTypes[c - 1], PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png_, info_);
    if (sixteen_) png_set_swap(png_);
    row_.resize(size_t(w) * c * (sixteen_ ? 2 : 1));
  }
  ~PngWriter() override {
    if (png_) png_destroy_write_struct(&png_, &info_);
  }
  void writeRows(int rows, const float* px) override {
    const size_t n = size_t(w_) * c_;
    for (int r = 0; r < rows; ++r, px += n) {
      if (sixteen_) {
        for (size_t k = 0; k < n; ++k) {
          const uint16_t v = toInt(px[k], 65535.0f);
          std::memcpy(&row_[2 * k], &v, 2);
        }
      } else {
        for (size_t k = 0; k < n; ++k) row_[k] = uint8_t(toInt(px[k], 255.0f));
      }
      emitRow();
    }
  }
  void emitRow() {
    if (setjmp(errors_.jump)) throw IoError(name_ + ": write failed (" + errors_.message + ")");
    png_write_row(png_, row_.data());
  }
  void finish() override {
    if (setjmp(errors_.jump)) throw IoError(name_ + ": write failed (" + errors_.message + ")");
    png_write_end(png_, nullptr);
    png_destroy_write_struct(&png_, &info_);
    png_ = nullptr;
    if (std::fflush(file_.f) != 0 || std::ferror(file_.f)) throw IoError(name_ + ": write failed (disk full?)");
  }

 private:
  File file_;
  std::string name_;
  int w_, h_, c_;
  bool sixteen_;
  PngErrors errors_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
  std::vector<unsigned char> row_;
};

// OIIO's channel names for 1..4 channels, which spt's EXR files have always had.
const char* const kExrNames[4][4] = {{"Y"}, {"R", "G"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};

class ExrWriter : public ScanlineWriter {
 public:
  ExrWriter(const fs::path& file, const std::string& name, int w, int h, int c) : name_(name), w_(w), c_(c) {
    if (c < 1 || c > 4) throw IoError(name + ": 1 to 4 channels, not " + std::to_string(c));
    try {
      Imf::Header header(w, h);
      header.compression() = Imf::ZIP_COMPRESSION;
      for (int k = 0; k < c; ++k) header.channels().insert(kExrNames[c - 1][k], Imf::Channel(Imf::FLOAT));
      out_ = std::make_unique<Imf::OutputFile>(file.c_str(), header);
    } catch (const std::exception& e) {
      throw IoError(name + ": cannot open for writing (" + std::string(e.what()).substr(0, 120) + ")");
    }
  }
  void writeRows(int rows, const float* px) override {
    try {
      // OpenEXR addresses rows by their absolute y: the band's first row is out_->currentScanLine().
      const int y0 = out_->currentScanLine();
      const size_t xs = sizeof(float) * size_t(c_), ys = xs * size_t(w_);
      const char* base = reinterpret_cast<const char*>(px) - ptrdiff_t(y0) * ptrdiff_t(ys);
      Imf::FrameBuffer fb;
      for (int k = 0; k < c_; ++k)
        fb.insert(kExrNames[c_ - 1][k], Imf::Slice(Imf::FLOAT, const_cast<char*>(base) + k * sizeof(float), xs, ys));
      out_->setFrameBuffer(fb);
      out_->writePixels(rows);
    } catch (const std::exception& e) {
      throw IoError(name_ + ": write failed (" + std::string(e.what()).substr(0, 120) + ")");
    }
  }
  void finish() override {
    try {
      out_.reset();  // closes the file
    } catch (const std::exception& e) {
      throw IoError(name_ + ": write failed (" + std::string(e.what()).substr(0, 120) + ")");
    }
  }

 private:
  std::string name_;
  int w_, c_;
  std::unique_ptr<Imf::OutputFile> out_;
};

}  // namespace

std::unique_ptr<ScanlineWriter> makePngWriter(const fs::path& file, const std::string& name, int width, int height,
                                              int channels, PixelType type) {
  return std::make_unique<PngWriter>(file, name, width, height, channels, type);
}

std::unique_ptr<ScanlineWriter> makeExrWriter(const fs::path& file, const std::string& name, int width, int height,
                                              int channels) {
  return std::make_unique<ExrWriter>(file, name, width, height, channels);
}

// ---- EXR ----

Image readExr(const fs::path& path, size_t maxPixels, int* alphaChannel) {
  try {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, h = int64_t(dw.max.y) - dw.min.y + 1;
    checkSize(path, uint64_t(std::max<int64_t>(w, 0)), uint64_t(std::max<int64_t>(h, 0)), maxPixels);
    // Channel order: R, G, B, A / Y, A when present, else the file's (alphabetical) order.
    std::vector<std::string> names;
    bool half = true;
    for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it) {
      names.push_back(it.name());
      half = half && it.channel().type == Imf::HALF;
    }
    auto rank = [](const std::string& n) {
      static const char* order[] = {"R", "G", "B", "Y", "A"};
      for (int k = 0; k < 5; ++k)
        if (n == order[k]) return k;
      return 5;
    };
    std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
    if (names.empty()) throw IoError(path.string() + ": EXR file without channels");
    Image img;
    img.width = int(w);
    img.height = int(h);
    img.channels = int(names.size());
    img.bitsPerChannel = half ? 16 : 32;
    img.pixels.resize(size_t(w) * size_t(h) * names.size());
    const size_t xs = sizeof(float) * names.size(), ys = xs * size_t(w);
    char* base = reinterpret_cast<char*>(img.pixels.data()) - ptrdiff_t(dw.min.x) * ptrdiff_t(xs) -
                 ptrdiff_t(dw.min.y) * ptrdiff_t(ys);
    Imf::FrameBuffer fb;
    for (size_t k = 0; k < names.size(); ++k)
      fb.insert(names[k], Imf::Slice(Imf::FLOAT, base + k * sizeof(float), xs, ys, 1, 1, 0.0));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    if (alphaChannel) {
      *alphaChannel = -1;
      for (size_t k = 0; k < names.size(); ++k)
        if (names[k] == "A") *alphaChannel = int(k);
    }
    return img;
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    std::string why = e.what();
    why = why.substr(0, why.find('\n'));
    throw IoError(path.string() + ": cannot read image (" + why.substr(0, 160) + ")");
  }
}

}  // namespace spt::io
