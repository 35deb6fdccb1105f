#pragma once
// Streaming image output for outputs too large to hold whole in memory (spt synth at 8192²):
// scanlines are written top row first, in bands, straight into a temporary file beside the
// target; finish() renames it over the target (atomic like writeImage), and an object destroyed
// before finish() removes the temporary, so a failed run never leaves a half-written file.
#include <cstdint>
#include <filesystem>
#include <memory>

#include "engine/io/image_io.h"

namespace spt::io {

class ImageStreamWriter {
 public:
  // Opens a temporary file for a width×height image of `channels` channels (format from the
  // extension of `path`; PNG: U8/U16, EXR: F32). Throws IoError.
  ImageStreamWriter(const std::filesystem::path& path, int width, int height, int channels, PixelType type);
  ~ImageStreamWriter();
  ImageStreamWriter(const ImageStreamWriter&) = delete;
  ImageStreamWriter& operator=(const ImageStreamWriter&) = delete;

  // The next `rows` scanlines (file order, top first): rows·width·channels floats in [0, 1] for
  // the integer types (rounded and clamped), any value for F32.
  void writeRows(int rows, const float* pixels);
  int rowsWritten() const { return next_; }
  // All rows must have been written; closes and renames into place.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_, tmp_;
  int width_, height_, channels_, next_ = 0;
  bool done_ = false;
};

}  // namespace spt::io
