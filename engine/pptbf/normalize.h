#pragma once
// Host normalization and percentile threshold of REF (docs/pptbf-spec.md §7.2), with the UB fixed:
// statistics come from an explicit statistics field (default: the 400×400 reference window), then
// any window is thresholded per pixel with the same stats, so tiles agree seamlessly.
#include <cstdint>
#include <span>

namespace spt::pptbf {

enum class PercentileMode {
    Reference,  // REF: interpolates with the bin after the crossing one (§7.2 step 8); default
    Exact,      // within the crossing bin (the corrected percentile)
};

struct ThresholdStats {
    float fmax = 1.0f;   // max of the raw field (valid values only; 1 if none is positive)
    float min = 0.0f;    // of the ×255 values f/fmax·255 (valid values)
    float avg = 0.0f;
    float max = 0.0f;
    float rangea = 0.0f; // threshold on the remapped value v' (binary = v' > rangea)
    int64_t validCount = 0;
};

// §7.2 steps 2–8 over `field` (index order i + j·W, as REF scans it) for threshold t (line 1).
// Defects fixed: NaN/Inf never reach max/min (skipped; the first valid value initializes);
// the out-of-bounds h[100] read is treated as an empty bin (ratio 0).
ThresholdStats computeThresholdStats(std::span<const float> field, float threshold,
                                     PercentileMode mode = PercentileMode::Reference);

// REF's per-pixel f32 ops: f/fmax·255 → piecewise remap → v' > rangea (invalid values compare raw).
bool binaryAt(float value, const ThresholdStats& stats);
// The remapped value v' in [0, 1] (§7.2 step 6) of a valid value; NaN for invalid ones.
float remapped(float value, const ThresholdStats& stats);
// REF's display byte of `_pptbf.png`: trunc(f/fmax·255), clamped to 0..255 (NaN → 0).
uint8_t fieldByte(float value, const ThresholdStats& stats);

}  // namespace spt::pptbf
