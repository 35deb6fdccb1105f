#pragma once
// Exact Euclidean distance transforms on the pixel grid (C++ reference, no GPU).
//
// Definition of "distance to the structure border" used everywhere in spt:
//   * distances are measured between pixel CENTRES, in pixels, on the grid of the buffer
//     (pixel (i, j) has its centre at (i, j); there is no half-pixel offset anywhere);
//   * a foreground pixel p (structure(p) = 1) gets  d(p) = + min |p − q| over background pixels q;
//   * a background pixel p (structure(p) = 0) gets  d(p) = − min |p − q| over foreground pixels q;
//   * so |d| ≥ 1 everywhere: the border lies between the pixels with d = +1 and d = −1 and no
//     pixel has d = 0. The distance is the exact Euclidean one (sqrt of an integer), not a
//     chamfer or BFS ring count;
//   * only pixels of the grid count: outside the grid is "nothing" (neither class). A pixel
//     whose opposite class does not occur in the grid gets ±infinity, or ±clamp when clamped;
//   * clamping: |d| is replaced by min(|d|, clamp), decided on the integer squared distance
//     (d² ≥ clamp² gives exactly clamp), see clampedDistance().
//
// squaredEdt is Felzenszwalb–Huttenlocher (separable lower envelope of parabolas) in exact integer
// arithmetic; squaredEdtBruteForce is the O(N²) definition itself, kept to test it.
#include <cstdint>
#include <limits>

#include "engine/structure/grid.h"

namespace spt::structure {

// Squared distance of a pixel with no seed in the grid.
inline constexpr int64_t kEdtInfinity = std::numeric_limits<int64_t>::max() / 4;

// For every pixel, the squared distance (an integer) from its centre to the nearest centre of a
// pixel with seeds(i, j) != 0; kEdtInfinity where the grid has no seed.
Grid<int64_t> squaredEdt(const Binary& seeds);
Grid<int64_t> squaredEdtBruteForce(const Binary& seeds);

// min(sqrt(d2), clamp) as f32: exactly `clamp` when d2 ≥ clamp² (also for kEdtInfinity),
// else sqrtf(float(d2)) (correctly rounded; float(d2) is exact for d2 < 2^24).
float clampedDistance(int64_t d2, float clamp);

// Signed distance to the border (definition above), clamped at `clamp` pixels.
Grid<float> signedDistance(const Binary& structure,
                           float clamp = std::numeric_limits<float>::infinity());
Grid<float> signedDistanceBruteForce(const Binary& structure,
                                     float clamp = std::numeric_limits<float>::infinity());

// The pixels with structure == 0 as seeds (and the converse); helpers for the two halves above.
Binary complement(const Binary& structure);

}  // namespace spt::structure
