#pragma once
// `spt structure make`: a binary structure from a photo (threshold + morphological clean-up).
//
// Luminance: grey (1 or 2 channels: channel 0) or Y = 0.2126 R + 0.7152 G + 0.0722 B on the stored
// (sRGB-encoded) values of channels 0..2; alpha is ignored. Values are expected in [0, 1].
// Thresholds, both returning t with "bright" = (luminance ≥ t):
//   Otsu:    256-bin histogram, bin(v) = min(trunc(256·clamp(v, 0, 1)), 255); the split k
//            maximizing the between-class variance (middle of the first plateau of maxima), bright =
//            bins > k, so t = (k + 1)/256 exactly.
//   2-means: k-means with k = 2 on the luminance, means started at min and max, t = the midpoint
//            of the two means, iterated until t no longer changes (≤ 100 rounds).
// Foreground: by default the MINORITY class (the structure is usually the rarer one: cracks,
// cells, gaps; bright wins an exact tie); Bright / Dark force it; invert flips the result last.
// Clean-up with radius R (0 = none): opening then closing by the disk {dx² + dy² ≤ R²}, computed
// exactly through the squared EDT; pixels outside the image are ignored (neither class). Opening
// removes every foreground speck that contains no whole disk (e.g. specks of diameter < 2R+1),
// closing fills background holes of the same kind. Everything is deterministic.
#include <cstdint>

#include "engine/structure/grid.h"

namespace spt::structure {

// Interleaved pixels (channels per pixel) to luminance in the buffer convention; topRowFirst =
// true for the order images are stored in files (the result is flipped so j = 0 is the bottom).
Grid<float> luminance(const float* pixels, int width, int height, int channels, bool topRowFirst = true);

// White = foreground: luminance > 0.5 (the authors used R > 128).
Binary binaryFromLuminance(const Grid<float>& lum, float threshold = 0.5f);

enum class ThresholdMethod { Otsu, KMeans };
enum class ForegroundClass { Minority, Bright, Dark };

float otsuThreshold(const Grid<float>& lum);
float twoMeansThreshold(const Grid<float>& lum);

Binary erodeDisk(const Binary& b, int radius);
Binary dilateDisk(const Binary& b, int radius);
Binary openDisk(const Binary& b, int radius);   // erode then dilate
Binary closeDisk(const Binary& b, int radius);  // dilate then erode
Binary cleanStructure(const Binary& b, int radius);  // open then close
Binary majority3x3(const Binary& b);  // in-grid 3×3 neighbours, ties → foreground

struct MakeOptions {
  ThresholdMethod method = ThresholdMethod::Otsu;
  ForegroundClass foreground = ForegroundClass::Minority;
  bool invert = false;
  int cleanRadius = 0;
};

struct MadeStructure {
  Binary structure;
  float threshold = 0.0f;       // on the luminance; bright = luminance ≥ threshold
  bool brightIsForeground = true;  // before `invert`
  double foregroundFraction = 0.0;  // of the final structure
};

MadeStructure makeStructure(const Grid<float>& lum, const MakeOptions& options = {});

}  // namespace spt::structure
