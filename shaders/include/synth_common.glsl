// Shared math of the synthesis passes; mirrored line by line by engine/synthesis/common.h and
// engine/synthesis/reference.cpp. All decisions are integer arithmetic (bit-exact everywhere).
#ifndef SYNTH_COMMON_GLSL
#define SYNTH_COMMON_GLSL

#include "synth_interface.h"  // kNbhDims, kNbhTaps, kDiffClamp, kCostCap, the salts, bindings, push layouts

uint synthMix(uint x) {
  x ^= x >> 16; x *= 0x7feb352du; x ^= x >> 15; x *= 0x846ca68bu; x ^= x >> 16;
  return x;
}
uint synthHash(uint seed, uint salt, int level, ivec2 p) {
  uint h = synthMix(seed ^ 0x9e3779b9u);
  h = synthMix(h ^ salt);
  h = synthMix(h ^ uint(level));
  h = synthMix(h ^ uint(p.x));
  return synthMix(h ^ uint(p.y));
}
// floor(a / b) for b > 0, negative a included.
int synthFloorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// Target guidance codes (same rounding as ExemplarLevel::guide): [−1, 1] → [−1024, 1024] etc.
int synthCode(float v) { return int(floor(clamp(v, -1.0, 1.0) * 1024.0 + 0.5)); }
int synthLabel(float v) { return int(floor(clamp(v, 0.0, 1.0) * 1024.0 + 0.5)); }
int synthChi(float v) { return int(floor(clamp(v, 0.0, 1.0) * 256.0 + 0.5)); }

// Guidance cost of one sample: χ·w·((Δcode)² + λ·[labels differ]) in appearance units.
// weight = χ(×256)·w(×16) ≤ 2^16; dd² ≤ 2^22; λQ ≤ 2^22.
uint synthGuideTerm(int tCode, int tLabel, int weight, int eCode, int eLabel, int lambdaQ) {
  int dd = tCode - eCode;
  uint t = uint(dd * dd) + (tLabel != eLabel ? uint(lambdaQ) : 0u);
  return ((t >> 8) * uint(weight)) >> 4;
}

// The coherence penalty factor ×16: κc(×16)·(25 − a)/25, a = coherent taps of 25 (≤ 128).
uint synthCoherenceMul(int coherenceQ, int a) { return uint((coherenceQ * (25 - a) * 41) >> 10); }

uint synthSq(int d) {
  int c = clamp(d, -kDiffClamp, kDiffClamp);
  return uint(c * c);
}

// Whether u lies in the level's valid region [validLo, validHi] (push constants).
bool synthValid(ivec2 u, ivec2 lo, ivec2 hi) { return all(greaterThanEqual(u, lo)) && all(lessThanEqual(u, hi)); }

// Index of absolute pixel q, clamped into the rectangle (origin, size).
int synthRectIndex(ivec2 q, ivec2 origin, ivec2 size) {
  ivec2 c = clamp(q - origin, ivec2(0), size - 1);
  return c.y * size.x + c.x;
}

#endif
