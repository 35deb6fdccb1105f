#pragma once
// PNG through libpng, and EXR through OpenEXR: the formats spt writes and most exemplars come
// in, read and written directly (image_io.h dispatches here). Linking only these two keeps
// spt's start-up short: Debian's OpenImageIO pulls in ~250 shared libraries (OpenCV, FFmpeg,
// GStreamer, ...) whose relocation alone took 0.35 s per process; it now serves the other
// formats as a plugin loaded on demand (oiio_plugin.h).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "engine/io/image_io.h"

namespace spt::io {

bool isPngFile(const std::filesystem::path& path);  // by its signature
bool isExrFile(const std::filesystem::path& path);  // by its magic number

// File-order float images (8/16-bit → [0, 1] as v·(1/255) or v·(1/65535)); PNG colour is as
// stored (unassociated alpha); palettes, low-bit grey and tRNS are expanded to 8-bit channels.
// alphaChannel: the index of the alpha channel (−1: none). IoError on any failure (one line).
Image readPng(const std::filesystem::path& path, size_t maxPixels, int* alphaChannel);
Image readExr(const std::filesystem::path& path, size_t maxPixels, int* alphaChannel);

// Row-streaming writers (top row first) into `file`; the caller handles atomic renaming.
// Integer types: round(clamp(v, 0, 1)·max). EXR: float channels Y | R,G | R,G,B | R,G,B,A, ZIP.
class ScanlineWriter {
 public:
  virtual ~ScanlineWriter() = default;
  virtual void writeRows(int rows, const float* pixels) = 0;  // rows·width·channels floats
  virtual void finish() = 0;
};
std::unique_ptr<ScanlineWriter> makePngWriter(const std::filesystem::path& file, const std::string& name, int width,
                                              int height, int channels, PixelType type);
std::unique_ptr<ScanlineWriter> makeExrWriter(const std::filesystem::path& file, const std::string& name, int width,
                                              int height, int channels);

}  // namespace spt::io
