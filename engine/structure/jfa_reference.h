#pragma once
// C++ mirror of the GPU jump flood (shaders/jfa_init.comp, jfa_step.comp, jfa_resolve.comp and
// shaders/include/structure_jfa.glsl): the tests compare the GPU words to this bit for bit, and
// this to the exact EDT.
//
// Word: one u32 per pixel p = its class (bit 31: kJfaForeground, set when binary(p) != 0) | the
// nearest pixel of the OTHER class found so far, packed x | y << 16 (x < 2^16, y < 2^15), or
// kJfaNoSeed = (32767, 32767) if none. jfaInit sets the class and no seed. A step of length s
// looks at p and its 8 neighbours n = p + s·(dx, dy), dy outer, dx inner, both −1..1, in that
// order, p itself first; a neighbour outside the grid is skipped. Its candidate (jfaCandidate) is
// n itself when n's class differs from p's, else n's seed (same class, so it can be stored as is).
// The candidate with the strictly smallest squared distance to p wins (ties: the first one in that
// order). This is two ordinary jump floods at once (seeds = all background pixels for the
// foreground, and the converse), read with ONE load per neighbour.
// No seed needs no test: kJfaNoSeed is the far point (32767, 32767), and on a grid of at most
// kJfaMaxSize = 16384 pixels a side its squared distance from any pixel, in [2·16384², 2·32767²],
// exceeds that of every real pixel (≤ 2·16383²) and fits in u32. So a no-seed candidate never wins
// (its distance equals the no-seed distance of p or exceeds a real one): it is as if skipped.
//
// Steps: first = the smallest power of two s0 with 2·s0 ≥ clamp, halving down to 1, then the
// variant's extra steps. A pixel whose exact distance is < clamp has its nearest seed within
// Chebyshev distance clamp − 1 ≤ 2·s0 − 1, the reach of s0, …, 1: a first step of 32 for clamp 32
// (the previous rule) only reached pixels whose distance is clamped anyway. Every step is a power
// of two (the GPU maps its invocations with shifts).
// Resolve: |d| = sqrt(d²) of the stored seed, exactly `clamp` when d² ≥ clamp² or there is no
// seed; sign + for foreground, − for background (the definition in edt_reference.h).
//
// Measured error against the exact EDT, clamp 32 (tests/structure_reference_test.cpp), over the
// 147 thresholded PPTBF images tests/data/reference/*/*_binary.png (400²) + the 2 exemplar
// structures (24.0 Mpx in all); s0 = 16:
//   JFA 2.97 px max / 99.918 % exact;  1+JFA 2.02 / 99.974 %;  JFA+1 2.02 / 99.973 %;
//   JFA+2 1.26 / 99.994 %;  1+JFA+2 0.91 / 99.998 %;  JFA+4,2,1 0.28 px / 99.9989 % exact (no image
//   above 0.5 px; 8 steps, padding 38). Random blobs and noise (ErrorOnRandomBlobsAndNoise, clamp
//   32): JFA+4,2,1 0.80 px / 99.990 % (0.14 px with the first step 32).
// Regular tilings (e.g. FloorsPortuguese0052) defeat the shorter variants, hence the default.
// (With the previous first step 32: JFA+4,2,1 0.31 px / 99.9989 %, 9 steps, padding 70.)
//
// Seamless windows: each step reads within its length, so a pixel's result depends only on the
// binary structure within Chebyshev distance jfaPadding(config) = Σ steps, through a computation
// that is translation-invariant (relative offsets, fixed neighbour order). A window computed alone
// with that much padding on each side therefore equals, on its core, the same window cut from any
// larger one, bit for bit; and where the exact distance is < clamp it is the JFA estimate of it,
// elsewhere exactly ±clamp. Grids are limited to 16384 × 16384 (15-bit y, the no-seed point).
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

inline constexpr uint32_t kJfaForeground = 0x80000000u;  // class bit of a word
inline constexpr uint32_t kJfaNoSeed = 0x7FFF7FFFu;      // seed field of a word without a seed
inline constexpr int kJfaMaxSize = 16384;

std::vector<int> jfaSteps(const JfaConfig& config);
int jfaPadding(const JfaConfig& config);  // Σ steps: the padding for seamless windows

inline uint32_t jfaPack(int i, int j) { return uint32_t(i) | (uint32_t(j) << 16); }
inline uint32_t jfaSeed(uint32_t word) { return word & 0x7FFFFFFFu; }  // packed seed or kJfaNoSeed
inline bool jfaIsForeground(uint32_t word) { return (word & kJfaForeground) != 0; }
inline bool jfaHasSeed(uint32_t word) { return jfaSeed(word) != kJfaNoSeed; }
inline int jfaSeedX(uint32_t word) { return int(word & 0xFFFFu); }
inline int jfaSeedY(uint32_t word) { return int((word >> 16) & 0x7FFFu); }
// Squared distance from pixel (i, j) to the word's seed (the far point if none), in u32 like the
// shader.
uint32_t jfaSquaredDistance(uint32_t word, int i, int j);

// Per-pixel functions, same names as in shaders/include/structure_jfa.glsl.
uint32_t jfaInit(bool foreground);
// Candidate offered to the pixel whose word is `own` by the neighbour with word `neighbour` at
// packed position `position`: the neighbour itself if its class differs, else its word.
uint32_t jfaCandidate(uint32_t own, uint32_t neighbour, uint32_t position);
uint32_t jfaStep(const Grid<uint32_t>& words, int i, int j, int step);
float jfaResolve(uint32_t word, int i, int j, int clamp);

// Whole-grid drivers (one dispatch each on the GPU).
Grid<uint32_t> jfaInitGrid(const Binary& binary);
Grid<uint32_t> jfaStepGrid(const Grid<uint32_t>& words, int step);
Grid<uint32_t> jfaSeeds(const Binary& binary, const JfaConfig& config);  // init + all steps: words
Grid<float> jfaResolveGrid(const Grid<uint32_t>& words, int clamp);
Grid<float> jfaSignedDistance(const Binary& binary, const JfaConfig& config);

}  // namespace spt::structure
