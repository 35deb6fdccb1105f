#pragma once
// Shared definitions of the synthesizer (C++ side of shaders/include/synth_common.glsl):
// absolute rectangles, floor division, the world-anchored hash, the integer cost units and the
// synthesis parameters. Everything that decides a coordinate is integer arithmetic, so the GPU
// passes and the C++ reference (reference.h) agree bit for bit on any device.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/synthesis/gpu_interface.h"

namespace spt::synthesis {

// ---- fixed sizes (those the shaders share: shaders/include/synth_interface.h) ----
using gpu::kAppDims;  // D': per-pixel appearance vector (3 PCA dims of the maps + distance code)
using gpu::kNbhDims;  // d: PCA dims of the 5×5 neighbourhood of appearance vectors
using gpu::kNbhTaps;  // 5×5
inline constexpr int kAppScale = 1024;  // appearance quantization: 1.0 → 1024
inline constexpr int kAppClamp = 2047;
inline constexpr int kProjScale = 4096;  // projection entries × 4096, sums >> 12
inline constexpr int kProjShift = 12;
using gpu::kDiffClamp;  // per-dim neighbourhood difference clamp before squaring
// A correction cost saturates at kCostCap before the coherence penalty: ×(1 + 8) and then ×(1 + 2)
// keep it inside 32 bits.
using gpu::kCostCap;
inline constexpr int kCodeScale = 1024;  // distance and label codes: [−1, 1] → [−1024, 1024]
inline constexpr int kChiScale = 256;    // χ: [0, 1] → [0, 256]
inline constexpr int kSubPassRadius = 2;  // a correction sub-pass reads the state within 2 px
inline constexpr int kSubPasses = 4;      // 2×2 parity classes of absolute positions
// The parity classes of a pass, in order (x, y parity of the absolute position).
inline constexpr struct { int x, y; } kParityOrder[kSubPasses] = {{0, 0}, {1, 1}, {0, 1}, {1, 0}};

// Hash salts (the "purpose" key of each random choice).
using gpu::kSaltInit;
using gpu::kSaltJitter;
using gpu::kSaltRandom;

// A rectangle of absolute pixels of one level: [x0, x0+w) × [y0, y0+h). Coordinates are world
// pixels of that level (finest level: the plane's output pixels); |x|, |y| < 2^30.
struct Rect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  int x1() const { return x0 + w; }
  int y1() const { return y0 + h; }
  long long area() const { return (long long)w * h; }
  bool contains(const Rect& o) const {
    return o.x0 >= x0 && o.y0 >= y0 && o.x1() <= x1() && o.y1() <= y1();
  }
  Rect expanded(int pad) const { return {x0 - pad, y0 - pad, w + 2 * pad, h + 2 * pad}; }
  bool operator==(const Rect&) const = default;
};

// ⌊a / b⌋ for b > 0, also for negative a (GLSL: synthFloorDiv).
inline int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
// The smallest rectangle of the next coarser level whose children cover r.
Rect parentRect(const Rect& r);
// r grown outwards to multiples of b.
Rect alignedRect(const Rect& r, int b);

// 32-bit finalizer (lowbias32) and the key hash: every random choice of the synthesizer is
// synthHash(seed, salt, level, absolute position), never a counter or call order.
inline uint32_t synthMix(uint32_t x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
inline uint32_t synthHash(uint32_t seed, uint32_t salt, int level, int x, int y) {
  uint32_t h = synthMix(seed ^ 0x9e3779b9u);
  h = synthMix(h ^ salt);
  h = synthMix(h ^ uint32_t(level));
  h = synthMix(h ^ uint32_t(x));
  return synthMix(h ^ uint32_t(y));
}

inline constexpr int kMaxPasses = 16;  // correction passes at one level

// Synthesis parameters. Levels are numbered from the finest (0, spacing 1) to the coarsest
// (levels−1, spacing 2^(levels−1) exemplar pixels per output pixel): a Gaussian stack, as in
// Lefebvre–Hoppe 2005, so coordinates are always finest exemplar pixels.
struct Params {
  uint32_t seed = 1;
  int levels = 0;              // 0 = automatic: coarsest exemplar ≈ 16–31 level pixels wide
  int initBlock = 4;           // coarsest level: block size of the initialization (level pixels)
  int initCandidates = 96;     // exemplar positions tried per block
  // Correction passes per level from the finest (level 0); the last entry serves every coarser
  // level. Levels 1–2 place the structure and level 2 and up set the patches: their extra passes
  // raise adherence and lower the patch energy (docs/synthesis_smears.md, issue 13 item 4), and
  // cost little since each sub-pass computes only its dependency cone.
  std::vector<int> passSchedule = {1, 2, 6, 4};
  float jitter = 0.12f;        // jitter strength r (L–H): offset ⌊h·r·H + ½⌋, H ∈ [−1, 1]²; breaks up the
                               // large verbatim regions the coherence penalty would grow (0.1: asphalt 0.73 %)
  float jitterFinest = 0.0f;   // jitter at the finest level
  int randomSamples = 1;       // random-walk candidates per correction (1: patch energy −4 to −5 % vs 2, all limits kept)
  int randomRadius = 16;       // first random-walk radius in level pixels (×spacing), halved per sample
                               // (8: cells patch energy +0.02, adherence +0.01)
  float randomPenalty = 1.0f;   // κ: random-walk candidates cost ×(1 + κ) (coherence preference, ≤ 2)
  float guidanceWeight = 4.0f; // w: weight of a guidance sample against the appearance SSD (≤ 16)
  float labelWeight = 0.1f;    // λ: label mismatch cost, in squared distance-code units (≤ 4; 0.5: patch
                               // energy +8 to +10 %, the sign term keeps the structure instead)
  int kCoherence = 0;          // k-coherence candidates per coherence source (≤ the analysis' k; 0 = plain
                               // coherence; measured: k = 4 raises adherence but worsens the patch energy)
  float kCoherencePenalty = 0.5f;  // k-coherence candidates cost ×(1 + this) (coherence preference, ≤ 2)
  // Coherence preference (Ashikhmin 2001, graded): a correction candidate u costs
  // ×(1 + κc·(25 − a)/25), a = the 5×5 taps t whose coordinate continues u (S(p + t) = u + h·t).
  // Without it the correction leaves ~5 px patches and the patch energy stays ≈ 0.71.
  float coherencePenalty = 8.0f;  // κc, ≤ 8
  // Structure term: a candidate whose exemplar structure (sign of the distance code) at u differs
  // from the target's at p costs χ·σ more, in the units of w·(Δcode)² (what adherence measures).
  // Stronger at the coarse levels, where the structure is placed, than at the finest, where it
  // would trade patch energy for a pixel or two of boundary.
  float signWeight = 22.0f;  // σ, ≤ 32
  float signWeightFinest = 12.0f;  // σ at the finest level (< 0: signWeight)
  float guidanceWeightFinest = -1.0f;  // w of the correction at the finest level (< 0: guidanceWeight);
                                       // levels between: geometric (or linear, with a 0) blend
  // Keep every coordinate in its level's valid region (validRange): no coordinate is pinned to the
  // exemplar's border, where a 5×5 neighbourhood does not exist (clamped there, border pixels
  // repeated along rows and columns: the "smears" of recipes from before, which run with false).
  bool validRegion = true;

  int passes(int level) const;
  // passSchedule with every coarse level at n (spt synth --passes-coarse).
  void setCoarsePasses(int n);
  // Integer forms used by the kernels.
  int jitterQ(int level) const;   // r × 1000, in [0, 1000]
  int guidanceQ() const;          // w × 16, in [0, 256]
  int lambdaQ() const;            // λ × 2^20, in [0, 2^22]
  int penaltyQ() const;           // κ × 16, in [0, 32]
  int kPenaltyQ() const;          // k-coherence penalty × 16, in [0, 32]
  int coherenceQ() const;         // κc × 16, in [0, 128]
  int signQ(int level = 1) const; // σ × 4096 at `level`, in [0, 2^17] (× χ(×256): the cost)
  int guidanceQ(int level, int levels) const;  // the correction's w × 16 at `level`
};

// The valid region of a level: exemplar coordinates u (finest pixels, bottom-up) whose whole 5×5
// neighbourhood u + 2^level·Δ, |Δ| ≤ 2, and guidance cross u ± 2·2^level lie inside the exemplar,
// i.e. margin m = 2·2^level on each side (at most (size − 1)/2, so it is never empty). A parent in
// level k + 1's region gives children in level k's (margin 4s − s ≥ 2s, s = 2^k), and a jitter of
// at most s from them too, so the synthesis keeps every coordinate valid without clamping.
struct ValidRange {
  int x0, y0, x1, y1;  // inclusive
  bool contains(int x, int y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};
ValidRange validRange(int level, int exWidth, int exHeight);

// One level of a window's plan: the absolute rectangle computed there.
struct LevelPlan {
  int level = 0;
  int spacing = 1;  // 2^level
  int passes = 0;
  Rect rect;        // computed rectangle: the core and the dependency cone of its correction
  Rect core;        // the part the finer level (or the window) reads
  // work[s]: the rectangle correction sub-pass s (0 ≤ s < kSubPasses·passes, in order) computes,
  // the core widened by the reach of the sub-passes after it; work.back() == core. Pixels outside
  // it cannot reach the core before the level ends, so they are not computed.
  std::vector<Rect> work;
};

// The rectangle whose state must be right before a correction sub-pass of parity class
// (parityX, parityY) for its result to be right on n: n, and the 5×5 reach (kSubPassRadius) of n's pixels
// of that class. On each axis an edge pixel of the other parity does not read, so the cone grows
// by 1 or 2 per sub-pass (5 or 6 per pass) rather than 2.
Rect subPassNeed(const Rect& n, int parityX, int parityY);

// The rectangles of every level for one finest-level window; [0] = finest. A pixel of the window
// depends only on the state of plan[k].rect at each level k, so any window gives the pixels of
// the same window cut from a larger one.
std::vector<LevelPlan> planLevels(const Rect& window, const Params& params, int levels);

}  // namespace spt::synthesis
