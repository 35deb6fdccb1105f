#pragma once
// Plain C++ reference of the per-pixel PPTBF (docs/pptbf-spec.md §2–§7.1), f32 in the spec's
// evaluation order. shaders/include/pptbf_*.glsl mirrors it function by function.
#include <cstdint>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"

namespace spt::pptbf {

struct PixelValue {
    float value;  // vv, the PPTBF value (≥ 0), uPPTBFImage of REF
    float label;  // ℓ in [0, 1]: the random value of the nearest cell (§7.1)
};

// Label index for N labels: min(trunc(N·ℓ), N−1) (REF can output N when ℓ = 1; fixed here).
inline int labelIndex(float label, int nbLabels) {
    int k = static_cast<int>(static_cast<float>(nbLabels) * (label > 0.0f ? label : 0.0f));
    return k < nbLabels - 1 ? k : (nbLabels > 0 ? nbLabels - 1 : 0);
}

// How a negative f32 seed key becomes u32: uint(negative float) is UB in REF's GLSL (§3.6, §10.5),
// and so is GLSL % of a negative row index (§4.2 row shift).
enum class NegativeKeys {
    // Default, the fix: floor then wrap (uint(int(floor(v)))), row shift with the mathematical
    // mod. Defined everywhere and exactly periodic (period 1024 model cells; 3072 in y for tiling
    // 5), which the infinite plane needs.
    Periodic,
    // What REF's published images show (llvmpipe on an AVX-512 CPU, vcvttps2udq): 0xFFFFFFFF for
    // v ≤ −1, 0 for −1 < v < 0, so every cell with a negative key shares the same random values;
    // row shift with C's % (sign of the dividend). Reproduces REF in its negative region (7 of the
    // 147 files); not periodic, so not seamless across block borders.
    Reference,
};
struct ReferenceOptions {
    NegativeKeys negativeKeys = NegativeKeys::Periodic;
};

// One pixel of a window (j = 0 is the bottom row).
PixelValue evaluatePixel(const Params& params, const PlaneBlocks& blocks, const Window& window, int i, int j,
                         const ReferenceOptions& options = {});

// Model coordinates (x, y) of a window pixel (§2, with the block offsets of plane.h), for tests.
struct ModelPoint {
    float x, y;
};
ModelPoint modelCoordinatesAt(const Params& params, const PlaneBlocks& blocks, int i, int j);
// Position of the nearest feature point (rank 0 of §4.10) at model coordinates (x, y), for tests.
ModelPoint nearestFeaturePoint(const Params& params, float x, float y, const ReferenceOptions& options = {});

// The model function at model coordinates (x, y) (§4–§6), for tests.
PixelValue evaluateModel(const Params& params, float x, float y, const ReferenceOptions& options = {});

struct RenderOptions {
    int threads = 0;  // 0: std::thread::hardware_concurrency()
    ReferenceOptions reference{};
};
// Whole window, row-major i + j·W. `labels` (optional) receives ℓ per pixel.
std::vector<float> renderField(const Params& params, const Window& window, std::vector<float>* labels = nullptr,
                               const RenderOptions& options = {});

// PRNG (§3.3–§3.4), exposed for the test vectors.
struct Prng {
    uint32_t state = 0;
    void seed(uint32_t x, uint32_t y, uint32_t z);  // §3.3
    float next();                                   // §3.4
};
int32_t phi(int32_t n);              // §3.2, P[n & 1023] (REF for n ≥ −10240)
float inoise(int32_t ix, int32_t iy);  // §3.5
float cnoise2D(float x, float y);      // §3.5

}  // namespace spt::pptbf
