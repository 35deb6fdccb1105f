#pragma once
// Images through OpenImageIO: PNG (8/16-bit), EXR (float), anything else OIIO reads.
// In memory an Image is float, interleaved channels, rows in FILE order (row 0 = top row).
// spt's GPU buffers have row 0 at the bottom (y up); flipRows() converts between the two.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace spt::io {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;  // width*height*channels; 8/16-bit files map to [0,1]
  int bitsPerChannel = 0;     // of the file it was read from (8, 16, 32 for float)

  float& at(int x, int y, int c = 0) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c = 0) const { return pixels[(size_t(y) * width + x) * channels + c]; }
};

enum class PixelType { U8, U16, F32 };

// Reads an image; throws IoError (one line naming the file) when it is missing, a directory,
// not an image, or larger than maxPixels (refused from the header). Nothing else reaches
// stderr (libpng's own error printing is silenced; its reason is in the IoError).
// `unassociatedAlpha`: keep colour channels as stored (no premultiplication); `alphaChannel`
// (optional) receives the alpha channel's index (-1: none).
Image readImage(const std::filesystem::path& path, size_t maxPixels = size_t(1) << 28,
                bool unassociatedAlpha = false, int* alphaChannel = nullptr);

// Writes atomically. The format follows the extension (.png, .exr, .tif, ...); PNG supports
// U8/U16, EXR is written as float (half is not used: exact values round-trip).
void writeImage(const std::filesystem::path& path, const Image& image, PixelType type);

// Single-channel helpers for buffers in spt's bottom-up row order.
void writeGray8BottomUp(const std::filesystem::path& path, int width, int height,
                        const std::vector<uint8_t>& bottomUp);
void writeFloatBottomUp(const std::filesystem::path& path, int width, int height, int channels,
                        const std::vector<float>& bottomUp);

// Reverses the row order of a width*height*channels array in place.
template <class T>
void flipRows(std::vector<T>& data, int width, int height, int channels = 1) {
  const size_t row = size_t(width) * channels;
  for (int y = 0; y < height / 2; ++y)
    for (size_t k = 0; k < row; ++k)
      std::swap(data[size_t(y) * row + k], data[size_t(height - 1 - y) * row + k]);
}

}  // namespace spt::io
