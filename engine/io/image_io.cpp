#include "engine/io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "engine/io/atomic_file.h"
#include "engine/io/quiet_stderr.h"

namespace spt::io {
namespace fs = std::filesystem;


Image readImage(const fs::path& path, size_t maxPixels, bool unassociatedAlpha, int* alphaChannel) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a directory, expected an image");
  QuietStderr quiet;  // declared before `in`: libpng may also print when the reader closes
  OIIO::ImageSpec config;
  if (unassociatedAlpha) config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path.string(), &config);
  if (!in) {
    std::string why = OIIO::geterror();
    if (why.empty()) why = "not a readable image";
    const size_t nl = why.find('\n');
    if (nl != std::string::npos) why.resize(nl);
    throw IoError(path.string() + ": cannot read image (" + why + ")");
  }
  const OIIO::ImageSpec& spec = in->spec();
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  if (img.width <= 0 || img.height <= 0 || img.channels <= 0)
    throw IoError(path.string() + ": image has no pixels");
  if (size_t(img.width) * img.height > maxPixels)
    throw IoError(path.string() + ": image is " + std::to_string(img.width) + "x" +
                  std::to_string(img.height) + ", larger than the " + std::to_string(maxPixels) +
                  "-pixel limit");
  img.bitsPerChannel = int(spec.format.size()) * 8;
  if (alphaChannel) *alphaChannel = spec.alpha_channel;
  img.pixels.resize(size_t(img.width) * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
    std::string why = in->geterror();
    throw IoError(path.string() + ": cannot decode image (" + why.substr(0, why.find('\n')) + ")");
  }
  in->close();
  return img;
}

void writeImage(const fs::path& path, const Image& image, PixelType type) {
  checkWritable(path);
  writeAtomically(path, [&](const fs::path& tmp) {
    auto out = OIIO::ImageOutput::create(path.string());  // format from the real extension
    if (!out) throw IoError(path.string() + ": unsupported image format for writing");
    const OIIO::TypeDesc td = type == PixelType::U8    ? OIIO::TypeDesc::UINT8
                              : type == PixelType::U16 ? OIIO::TypeDesc::UINT16
                                                       : OIIO::TypeDesc::FLOAT;
    OIIO::ImageSpec spec(image.width, image.height, image.channels, td);
    if (!out->open(tmp.string(), spec))
      throw IoError(path.string() + ": cannot open for writing (" + out->geterror() + ")");
    // OIIO converts float [0,1] to the integer types with rounding and clamping.
    if (!out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()))
      throw IoError(path.string() + ": write failed (" + out->geterror() + ")");
    if (!out->close()) throw IoError(path.string() + ": write failed (" + out->geterror() + ")");
  });
}

void writeGray8BottomUp(const fs::path& path, int width, int height,
                        const std::vector<uint8_t>& bottomUp) {
  checkWritable(path);
  writeAtomically(path, [&](const fs::path& tmp) {
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) throw IoError(path.string() + ": unsupported image format for writing");
    OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::UINT8);
    if (!out->open(tmp.string(), spec))
      throw IoError(path.string() + ": cannot open for writing (" + out->geterror() + ")");
    // Negative y stride: file row 0 (top) is buffer row height-1.
    const uint8_t* last = bottomUp.data() + size_t(height - 1) * width;
    if (!out->write_image(OIIO::TypeDesc::UINT8, last, 1, -OIIO::stride_t(width)))
      throw IoError(path.string() + ": write failed (" + out->geterror() + ")");
    if (!out->close()) throw IoError(path.string() + ": write failed (" + out->geterror() + ")");
  });
}

void writeFloatBottomUp(const fs::path& path, int width, int height, int channels,
                        const std::vector<float>& bottomUp) {
  Image img;
  img.width = width;
  img.height = height;
  img.channels = channels;
  img.pixels = bottomUp;
  flipRows(img.pixels, width, height, channels);
  writeImage(path, img, PixelType::F32);
}

}  // namespace spt::io
