#pragma once
// Exemplar analysis, once per exemplar (CPU; the result is shared by the GPU synthesizer and the
// C++ reference):
//   * the appearance vector of every exemplar pixel: the weighted colour channels of ALL maps
//     (alpha ignored) reduced by PCA to 3 dims, plus the exemplar's distance code × distanceWeight
//     (so the neighbourhood match keeps borders continuous);
//   * a Gaussian STACK of it (Lefebvre–Hoppe: full resolution at every level, level k filtered by
//     the [1 2 1]/4 kernel at taps ±2^(k−1) applied k times), quantized to integers (×1024);
//   * per level, the PCA of the 5×5 neighbourhoods (taps u + 2^k·Δ, clamped to the exemplar) to
//     8 dims: an integer projection matrix (×4096) and the projected neighbourhood Ñ_E(u) of every
//     pixel, computed in exact integer arithmetic (the GPU projects output neighbourhoods with the
//     same integers, so a verbatim patch has cost exactly 0);
//   * per level, the k-coherence set of every pixel (kcoherence.h): k positions with similar
//     projected neighbourhoods, away from the pixel and from each other;
//   * per level, the exemplar guidance: the distance code (stack-filtered) and the label code
//     (centre sample), quantized ×1024.
// Exemplar images are in file order (top row first); everything here is bottom-up (row 0 = bottom
// row of the file), the GPU convention, and coordinates are (column, row) in that order.
#include <glm/vec4.hpp>

#include <memory>
#include <string>
#include <vector>

#include "engine/io/image_io.h"
#include "engine/synthesis/common.h"

namespace spt::synthesis {

struct ExemplarMap {
  std::string name;   // file name or role, used in error messages ("albedo.png")
  io::Image image;    // as read by io::readImage: file order
  float weight = 1.0f;  // weight of its channels in the appearance vector (0 = looked up only)
};

struct ExemplarInput {
  std::vector<ExemplarMap> maps;  // at least one; all the same size
  // Exemplar guidance, bottom-up, one per pixel: {distanceCode ∈ [−1, 1] (> 0 inside the
  // foreground), labelCode ∈ [0, 1], 0, 0}. Empty: no structure (pure texture synthesis).
  std::vector<glm::vec4> guidance;
  std::string guidanceName = "exemplar structure";
  float distanceWeight = 0.5f;  // weight of the distance code inside the appearance vector
  int levels = 0;               // 0 = automaticLevels()
  int initBlock = 4;            // must match Params::initBlock (checked by the synthesizer)
  int kCoherence = 0;           // k-coherence positions stored per pixel and level (0–8; 0 = none, no cost)
  int kCoherenceChecks = 64;    // approximate search: distance evaluations per query
};

// Levels such that the coarsest exemplar, min(w, h) / 2^(levels−1), is 16–31 pixels (≥ 1 level).
int automaticLevels(int width, int height);

struct ExemplarLevel {
  std::vector<int32_t> app;    // w·h × kAppDims   quantized appearance stack level
  std::vector<int32_t> nbh;    // w·h × kNbhDims   projected 5×5 neighbourhood Ñ_E
  std::vector<int32_t> guide;  // w·h × 2          {distance code, label code} × 1024
  std::vector<int32_t> proj;   // kNbhDims × kNbhTaps × kAppDims, × 4096
  std::vector<uint32_t> kcoh;  // w·h × k      k-coherence set, x | y << 16 (kcoherence.h)
};

struct ExemplarMapData {
  std::string name;
  int channels = 0;           // of the source image (1–4)
  std::vector<float> rgba;    // w·h × 4, bottom-up (missing channels: 0, alpha 1)
};

struct ExemplarAnalysis {
  int width = 0, height = 0, levels = 0, initBlock = 4;
  int kCoherence = 0;                  // k-coherence positions per pixel (ExemplarLevel::kcoh)
  double kCoherenceSeconds = 0.0;      // part of `seconds` spent on them
  bool hasGuidance = false;
  std::vector<ExemplarLevel> level;    // [0] = finest
  std::vector<ExemplarMapData> maps;
  std::vector<uint8_t> foreground;     // bottom-up, distance code > 0 (for the metrics)
  std::vector<glm::vec4> guidance;     // the input guidance (bottom-up)
  double seconds = 0.0;                // time the analysis took

  size_t pixels() const { return size_t(width) * height; }
};

// Validates the input (one-line std::invalid_argument naming the file: maps of different sizes,
// an exemplar smaller than the 5×5 neighbourhood or than the coarsest block, a guidance of the
// wrong size) and analyses it. Uses up to `threads` CPU threads.
std::shared_ptr<const ExemplarAnalysis> analyzeExemplar(const ExemplarInput& input, int threads = 2);

// The projection of one neighbourhood (the integer formula the GPU uses): a[t·4 + c] is channel c
// of the appearance vector at tap t = (dy+2)·5 + (dx+2); proj[k·100 + t·4 + c] the projection
// (ExemplarLevel::proj in 16 bits: |entries| ≤ kProjScale, |appearance| ≤ kAppClamp).
void projectNeighbourhood(const int16_t* proj, const int16_t* a, int32_t out[kNbhDims]);

}  // namespace spt::synthesis
