#include "engine/io/oiio/oiio_plugin.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <string>

namespace {
void setError(char* error, size_t size, std::string why) {
  const size_t nl = why.find('\n');
  if (nl != std::string::npos) why.resize(nl);
  std::snprintf(error, size, "%s", why.c_str());
}
}  // namespace

extern "C" int spt_oiio_read(const char* path, size_t maxPixels, int unassociatedAlpha, SptOiioImage* out,
                             SptOiioAlloc alloc, void* ctx, char* error, size_t errorSize) {
  OIIO::ImageSpec config;
  if (unassociatedAlpha) config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) {
    std::string why = OIIO::geterror();
    setError(error, errorSize, "cannot read image (" + (why.empty() ? std::string("not a readable image") : why) + ")");
    return 0;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    setError(error, errorSize, "image has no pixels");
    return 0;
  }
  if (size_t(spec.width) * size_t(spec.height) > maxPixels) {
    setError(error, errorSize, "image is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                   ", larger than the " + std::to_string(maxPixels) + "-pixel limit");
    return 0;
  }
  out->width = spec.width;
  out->height = spec.height;
  out->channels = spec.nchannels;
  out->bitsPerChannel = int(spec.format.size()) * 8;
  out->alphaChannel = spec.alpha_channel;
  float* dst = alloc(ctx, size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, dst)) {
    setError(error, errorSize, "cannot decode image (" + in->geterror() + ")");
    return 0;
  }
  in->close();
  return 1;
}

extern "C" int spt_oiio_write(const char* path, const char* formatName, int width, int height, int channels, int type,
                              const float* pixels, char* error, size_t errorSize) {
  auto out = OIIO::ImageOutput::create(formatName);
  if (!out) {
    setError(error, errorSize, "unsupported image format for writing");
    return 0;
  }
  const OIIO::TypeDesc td = type == 0 ? OIIO::TypeDesc::UINT8 : type == 1 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
  OIIO::ImageSpec spec(width, height, channels, td);
  spec.attribute("DateTime", "");
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, pixels) || !out->close()) {
    setError(error, errorSize, "write failed (" + out->geterror() + ")");
    return 0;
  }
  return 1;
}
