#pragma once
// C++ reference of the guidance (paper §5.1; spec §9.3–9.4 for what the authors' code did).
// Mirrored by shaders/guidance.comp and shaders/threshold.comp (same function names).
//
// Threshold and ε band, in percentile terms. A PercentileTable holds a sorted sample s[0..n−1] of
// the PPTBF values of the statistics window (NaN and ±Inf dropped). Its quantile is the lower
// empirical one:  Q(q) = −inf for q ≤ 0,  s[n−1] for q ≥ 1,  else s[ceil(q·n) − 1]
// (so at least a fraction q of the sample is ≤ Q(q)). With the file's threshold t, a foreground
// FRACTION (spec §7.2), P = 1 − t is the threshold's percentile and
//   threshold value  T = Q(P),            binary = (field > T)          (thresholdBinary)
//   χ band           B = (Q(P−ε), Q(P+ε)] (half-open: ε = 0 gives the empty band)
//   χ(pixel)         = 0 if field ∈ B, else the user's χ                 (guidanceChi)
// so the band holds about 2ε·n of the sample, ε·n on each side of the threshold (clamped at the
// ends of the distribution). The authors' band (spec §9.3) was asymmetric: with P' = 1 − 0.9·t
// and GUIDE ∈ [0,1] it ran from percentile P'·GUIDE to P' + (1−P')·(1−GUIDE); ε is our one
// symmetric width. NaN fields are background and never in the band.
//
// Distance code. One function of the signed distance, signedDistanceCode(d) =
// sign(d)·min(|d|/range, 1)^power ∈ [−1, 1] (the synthesis guidance, synthesis/guidance.h); the
// structure stage's guidance map stores it in [0, 1], the same function on both sides:
//   unitDistanceCode(d) = 0.5 + 0.5·signedDistanceCode(d)
// with d the signed distance of edt_reference.h (pixels, |d| ≥ 1, + inside), range = the JFA clamp
// (pixels; default 32) and power = FEATPOWER (0.1, the authors' value, spec §9.3). > 0.5 is
// foreground, < 0.5 background; power < 1 stresses the border (d = ±1 already gives 0.5 ± 0.35
// with range 32). Unlike the authors' code (PPTBF value as a proxy on the procedural side, a
// BFS ring count capped at 10 on the exemplar side) both sides use the same Euclidean distance.
//
// Labels: 0 = background; foreground label = labelFromValue(ℓ, N) = 1 + min(trunc(N·ℓ), N − 1),
// ℓ the PPTBF's per-cell label value (spec §7.1; ℓ < 0 or NaN counts as 0). The exemplar side
// quantizes its per-component ℓ the same way (components.h), so N is the exemplar's nLabels.
#include <cstdint>
#include <limits>
#include <vector>

#include "engine/structure/components.h"
#include "engine/structure/grid.h"

namespace spt::structure {

class PercentileTable {
 public:
  explicit PercentileTable(std::vector<float> sample);  // sorts; drops NaN and ±Inf
  float value(double q) const;                          // Q(q) above
  double rank(float v) const;                           // fraction of the sample ≤ v
  std::size_t size() const { return sorted_.size(); }

 private:
  std::vector<float> sorted_;
};

struct Band {
  float lo = 0.0f, hi = 0.0f;  // (lo, hi]
  bool contains(float f) const { return lo < f && f <= hi; }
};

float thresholdValue(const PercentileTable& stats, double foregroundFraction);
Band chiBand(const PercentileTable& stats, double foregroundFraction, double epsilon);

// Per-pixel functions, same names as in the shaders.
uint32_t thresholdBinary(float field, float threshold);  // 1 if field > threshold
uint32_t labelFromValue(float ell, int nLabels);
uint32_t guidanceLabel(bool foreground, float ell, int nLabels);
float signedDistanceCode(float signedDistance, float range, float power);  // [−1, 1]
float unitDistanceCode(float signedDistance, float range, float power);    // [0, 1]
float guidanceChi(float field, float bandLo, float bandHi, float chi);

struct GuidanceParams {
  int nLabels = 1;
  float chi = 1.0f;         // the user's χ
  Band band{};              // from chiBand
  float codeRange = 32.0f;  // pixels, = JFA clamp
  float codePower = 0.1f;   // FEATPOWER
};

// One guidance pixel; this is also the std430 layout of the GPU guidance buffer (16 bytes).
struct GuidancePixel {
  float code = 0.5f;
  float chi = 0.0f;
  uint32_t label = 0;
  uint32_t reserved = 0;
};
static_assert(sizeof(GuidancePixel) == 16);

GuidancePixel guidancePixel(float field, float ell, float signedDistance, const GuidanceParams& p);
Grid<uint32_t> thresholdGrid(const Grid<float>& field, float threshold);
Grid<GuidancePixel> proceduralGuidance(const Grid<float>& field, const Grid<float>& ell,
                                       const Grid<float>& signedDistance, const GuidanceParams& p);

// Exemplar side, once per exemplar: 3×3 majority filter (optional, as the authors), exact signed
// distance clamped at codeRange, component labels; guidance with χ = 1 everywhere.
struct ExemplarGuidanceOptions {
  float codeRange = 32.0f;
  float codePower = 0.1f;
  bool majority = true;
  LabelOptions labels{};
};
struct ExemplarGuidance {
  Binary structure;        // after the majority filter
  Grid<float> distance;    // signed, clamped at codeRange
  ExemplarLabels labels;   // labels.nLabels is the N to give the PPTBF side
  Grid<GuidancePixel> guidance;
};
ExemplarGuidance exemplarGuidance(const Binary& structure, const ExemplarGuidanceOptions& o = {});

}  // namespace spt::structure
