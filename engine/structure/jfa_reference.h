#pragma once
// C++ mirror of the GPU jump flood (shaders/jfa_init.comp, jfa_step.comp, jfa_resolve.comp): the
// tests compare the GPU seed buffers to this bit for bit, and this to the exact EDT.
//
// Algorithm: one buffer of packed seeds, one u32 per pixel. Pixel p of class c = (binary(p) != 0)
// stores the nearest pixel of the OTHER class found so far (kJfaNoSeed if none). A step of
// length s looks at p and its 8 neighbours n = p + s·(dx, dy), dy outer, dx inner, both −1..1,
// in that order, p itself first; a neighbour outside the grid is skipped. Its candidate is n
// itself when n is of the other class, else n's stored seed. The candidate with the strictly
// smallest squared distance to p wins (ties: the first one in that order). This is two ordinary
// jump floods at once (seeds = all background pixels for the foreground, and the converse).
//
// Steps: first = the largest power of two ≤ clamp, halving down to 1, which reaches every pixel
// within `clamp` pixels (Chebyshev reach 2·first − 1 ≥ clamp), plus the variant's extra steps.
// Resolve: |d| = sqrt(d²) of the stored seed, exactly `clamp` when d² ≥ clamp² or there is no
// seed; sign + for foreground, − for background (the definition in edt_reference.h).
//
// Measured error against the exact EDT, clamp 32 (tests/structure_reference_test.cpp), over the
// 147 thresholded PPTBF images tests/data/reference/*/*_binary.png (400²) + the 2 exemplar
// structures (24.0 Mpx in all):
//   JFA 3.43 px max / 99.909 % exact;  JFA+1 3.23 / 99.967 %;  JFA+2 2.08 / 99.992 %;
//   1+JFA+2 0.99 / 99.998 %;  JFA+4,2,1 0.31 px / 99.9989 % exact (no image above 0.5 px).
// Regular tilings (e.g. FloorsPortuguese0052) defeat the shorter variants, hence the default.
//
// Seamless windows: each step reads within its length, so a pixel's result depends only on the
// binary structure within Chebyshev distance jfaPadding(config) = Σ steps, through a computation
// that is translation-invariant (relative offsets, fixed neighbour order). A window computed alone
// with that much padding on each side therefore equals, on its core, the same window cut from any
// larger one, bit for bit; and where the exact distance is < clamp it is the JFA estimate of it,
// elsewhere exactly ±clamp. Grids are limited to 32768 × 32768 (16-bit packing, u32 d²).
#include <cstdint>
#include <vector>

#include "engine/structure/grid.h"

namespace spt::structure {

enum class JfaVariant {
  Plain,       // s0, s0/2, …, 1
  OnePlusJfa,  // 1, s0, …, 1
  JfaPlusOne,  // s0, …, 1, 1
  JfaPlusTwo,  // s0, …, 1, 2, 1
  JfaPlusFour, // s0, …, 1, 4, 2, 1 (a short second round): the default, see below
};

struct JfaConfig {
  int clamp = 32;  // pixels, ≥ 1: |distance| saturates here
  JfaVariant variant = JfaVariant::JfaPlusFour;
};

inline constexpr uint32_t kJfaNoSeed = 0xFFFFFFFFu;
inline constexpr int kJfaMaxSize = 32768;

std::vector<int> jfaSteps(const JfaConfig& config);
int jfaPadding(const JfaConfig& config);  // Σ steps: the padding for seamless windows

inline uint32_t jfaPack(int i, int j) { return uint32_t(i) | (uint32_t(j) << 16); }
inline int jfaSeedX(uint32_t seed) { return int(seed & 0xFFFFu); }
inline int jfaSeedY(uint32_t seed) { return int(seed >> 16); }
// Squared distance from pixel (i, j) to a (valid) seed, in u32 like the shader.
uint32_t jfaSquaredDistance(uint32_t seed, int i, int j);

// Per-pixel functions, same names as in shaders/include/structure_jfa.glsl.
uint32_t jfaInit();
uint32_t jfaStep(const Binary& binary, const Grid<uint32_t>& seeds, int i, int j, int step);
float jfaResolve(bool foreground, uint32_t seed, int i, int j, int clamp);

// Whole-grid drivers (one dispatch each on the GPU).
Grid<uint32_t> jfaInitGrid(int width, int height);
Grid<uint32_t> jfaStepGrid(const Binary& binary, const Grid<uint32_t>& seeds, int step);
Grid<uint32_t> jfaSeeds(const Binary& binary, const JfaConfig& config);  // init + all steps
Grid<float> jfaResolveGrid(const Binary& binary, const Grid<uint32_t>& seeds, int clamp);
Grid<float> jfaSignedDistance(const Binary& binary, const JfaConfig& config);

}  // namespace spt::structure
