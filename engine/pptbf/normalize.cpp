#include "engine/pptbf/normalize.h"

#include <cmath>

namespace spt::pptbf {
namespace {

constexpr int kBins = 100;

// §7.2 step 3: f = f / fmax0, then f·255 in place (two f32 roundings, as REF).
float scaled(float value, float fmax) { return (value / fmax) * 255.0f; }

bool valid(float v) { return std::isfinite(v); }

// §7.2 step 6: piecewise-linear remap min → 0, avg → 0.5, max → 1.
float remap(float v, const ThresholdStats& s) {
    if (v < s.avg) return ((v - s.min) / (s.avg - s.min)) * 0.5f;
    return ((v - s.avg) / (s.max - s.avg)) * 0.5f + 0.5f;
}

}  // namespace

ThresholdStats computeThresholdStats(std::span<const float> field, float threshold, PercentileMode mode) {
    ThresholdStats st;
    // Step 2: max normalization (REF starts from f[0] unguarded; here the first valid value).
    bool have = false;
    for (float f : field) {
        if (!valid(f)) continue;
        if (!have || f > st.fmax) st.fmax = f;
        have = true;
    }
    if (!have || !(st.fmax > 0.0f)) st.fmax = 1.0f;  // REF would divide by 0 (all NaN)
    // Step 5: statistics of the ×255 values, sequential f32 sum, in index order.
    float sum = 0.0f;
    int64_t count = 0;
    for (float f0 : field) {
        const float f = scaled(f0, st.fmax);
        if (!valid(f)) continue;
        sum += f;
        if (count == 0) {
            st.min = st.max = f;
        } else {
            if (f < st.min) st.min = f;
            if (f > st.max) st.max = f;
        }
        ++count;
    }
    st.validCount = count;
    if (count > 0) st.avg = sum / static_cast<float>(count);
    // Step 7: 100-bin histogram of v', each bin an f32 accumulator of 1/(W·H).
    float h[kBins] = {};
    const float inc = 1.0f / static_cast<float>(field.size());
    for (float f0 : field) {
        const float f = scaled(f0, st.fmax);
        if (!valid(f)) continue;
        const float v = remap(f, st);
        int b = static_cast<int>(static_cast<float>(kBins) * v);
        if (!(b >= 0)) b = 0;  // NaN remap (min = avg) and negatives
        if (b > kBins - 1) b = kBins - 1;
        h[b] += inc;
    }
    // Step 8: percentile search for 1 − t.
    const float percent = 1.0f - threshold;
    float acc = 0.0f;
    int i = 0;
    while (i < kBins && acc < percent) {
        acc += h[i];
        ++i;
    }
    float ratio = 0.0f;
    if (mode == PercentileMode::Reference) {
        // REF interpolates with h[i_exit] (the bin after the crossing one); h[100] (out of bounds
        // in REF) is an empty bin here, so the ratio is 0.
        const float hn = i < kBins ? h[i] : 0.0f;
        if (hn > 0.0f) ratio = (percent - (acc - hn)) / hn;
        st.rangea = static_cast<float>(i - 1) / 100.0f + ratio / 100.0f;
    } else {
        // Exact: linear inside the crossing bin j = i_exit − 1.
        const int j = i - 1;
        if (j >= 0 && h[j] > 0.0f) ratio = (percent - (acc - h[j])) / h[j];
        st.rangea = static_cast<float>(j) / 100.0f + ratio / 100.0f;
    }
    return st;
}

float remapped(float value, const ThresholdStats& stats) {
    const float f = scaled(value, stats.fmax);
    if (!valid(f)) return NAN;
    return remap(f, stats);
}

bool binaryAt(float value, const ThresholdStats& stats) {
    const float f = scaled(value, stats.fmax);
    if (!valid(f)) return f > stats.rangea;  // step 9: invalid values compare raw (NaN → false)
    return remap(f, stats) > stats.rangea;
}

uint8_t fieldByte(float value, const ThresholdStats& stats) {
    const float f = scaled(value, stats.fmax);
    if (!(f > 0.0f)) return 0;
    if (f >= 255.0f) return 255;
    return static_cast<uint8_t>(f);
}

}  // namespace spt::pptbf
