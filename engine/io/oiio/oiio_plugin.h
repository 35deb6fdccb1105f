#pragma once
// The C interface of libspt_oiio.so, a plugin that reads and writes the image formats other than
// PNG and EXR (JPEG, TIFF, BMP, ...) through OpenImageIO. It is loaded with dlopen only when such
// a file is met (image_io.cpp): linking OpenImageIO into spt itself costs ~0.35 s of dynamic
// linking at every start (Debian's build pulls in ~250 libraries).
#include <cstddef>

extern "C" {

struct SptOiioImage {
  int width, height, channels, bitsPerChannel, alphaChannel;
};

// Reads `path` as float (file order); `alloc(ctx, floats)` returns the destination. Returns 0 and
// fills `error` (one line) on failure. maxPixels is checked from the header.
typedef float* (*SptOiioAlloc)(void* ctx, size_t floats);
int spt_oiio_read(const char* path, size_t maxPixels, int unassociatedAlpha, SptOiioImage* out, SptOiioAlloc alloc,
                  void* ctx, char* error, size_t errorSize);

// Writes `pixels` (width·height·channels floats, file order) to `path` in the format of
// `formatName`'s extension; type 0 = u8, 1 = u16, 2 = float. Returns 0 and fills `error` on failure.
int spt_oiio_write(const char* path, const char* formatName, int width, int height, int channels, int type,
                   const float* pixels, char* error, size_t errorSize);
}
