#version 450
// Correction sub-pass (Lefebvre–Hoppe 2005 §3.3, with guidance): for the pixels of one 2×2 parity
// class of ABSOLUTE positions, the best exemplar coordinate among the k-coherence candidates
// (Tong et al. 2002; Lefebvre–Hoppe 2005 §3.3) and a random walk, by the cost
//   |Ñ_S(p) − Ñ_E(u)|² (8-D PCA of the 5×5 appearance neighbourhood)
//   + Σ over the cross {0, ±2x, ±2y}: χ·w·((Δcode)² + λ·[labels differ])
//   + χ·σ·[the structure (code sign) at u differs from the target's at p],
// saturated at kCostCap, then ×(1 + κc·(25 − a)/25) with a the 5×5 taps whose coordinate
// continues u (coherence preference), random-walk candidates ×(1 + κ), k-coherence ones
// ×(1 + kPenalty). Candidates, in this order (ties keep the earlier one): the pixel's own
// coordinate S(p), then for each coherence source u = S(p + d) − spacing·d (d = 0 first, then the
// 3×3 neighbours in row order; a source equal to an earlier one is skipped): u itself (not for
// d = 0) and its k-coherence set (the analysis' similar positions, kcoh[u][j], j < kCount); then
// the random walk around the best. Strict (the valid region, synth_interface.h): a candidate
// outside the level's valid region is not produced (the random walk draws inside it), nor one
// equal to the coordinate of one of the pixel's 4 neighbours (two neighbours showing the same
// exemplar pixel make the streaks of issue 13; the pixel's own coordinate, when it is such a
// repeat, loses to any other candidate); else (recipes from before) candidates are clamped to the
// exemplar.
// Computes the class's pixels inside the work rectangle (LevelPlan::work, common.h: the pixels that
// can still reach what the finer level reads; the reference computes the whole level rectangle, and
// the GPU == reference tests show the rest changes nothing there).
// Reads `state`, writes `scratch` (synth_commit copies the class back). Mirror: reference.cpp.
// Written with vectors so software rasterizers stay fast; every read-only input is a uniform texel
// buffer: on lavapipe a texel fetch is one vector gather while a storage- or uniform-buffer load
// is a loop over the lanes (even at an index every invocation shares: the projection's 200 ivec4
// loads per pixel were 45 % of the kernel's time as a uniform block), and a pixel's words come in
// one fetch (views of 2 or 4 words per texel). The exemplar data are packed by the host (Synthesizer) into 16-bit
// halves: app 2 words, nbh 4 words, eguide 1 word per pixel.
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = kSynthGroup2D, local_size_y = kSynthGroup2D) in;
// Texel formats (Synthesizer): state RG32 (x, y) per pixel; app RG32 {a.x | a.y << 16, a.z | a.w << 16};
// nbh RGBA32, 4 words of two int16 (dimensions 2j, 2j + 1); eguide R32, code | label << 16 (int16 each).
layout(set = 0, binding = kCorrectBindingState) uniform usamplerBuffer state;
layout(std430, set = 0, binding = kCorrectBindingScratch) writeonly buffer Scratch { ivec2 scratch[]; };
layout(set = 0, binding = kCorrectBindingApp) uniform usamplerBuffer app;
layout(set = 0, binding = kCorrectBindingNbh) uniform usamplerBuffer nbh;
layout(set = 0, binding = kCorrectBindingEGuide) uniform usamplerBuffer eguide;
// This level's projection, transposed, RGBA32 (an ivec4 per texel): PROJ((t·4 + c)·2 + h) = rows
// 4h..4h+3 at tap t, channel c.
layout(set = 0, binding = kCorrectBindingProj) uniform usamplerBuffer projTexels;
#define PROJ(i) ivec4(texelFetch(projTexels, (i)))
// tguide: RGBA32, vec4 per pixel (float bits; x, y, z used).
layout(set = 0, binding = kCorrectBindingTGuide) uniform usamplerBuffer tguide;
// k-coherence sets of every level: kcoh[(level·w·h + u.y·w + u.x)·kStride + j] = x | y << 16.
layout(set = 0, binding = kCorrectBindingKCoh) uniform usamplerBuffer kcoh;
// k-coherence candidates per source (Params::kCoherence clamped to the analysis' k). A
// specialization constant: on lavapipe a loop body runs at least once, masked, so a push
// constant 0 would still cost a candidate per source.
layout(constant_id = kCorrectSpecCount) const int kCount = 0;

layout(push_constant) uniform Push { SYNTH_CORRECT_PUSH_FIELDS(SPT_FIELD) } pc;

int gLevelBase;
ivec4 nS0, nS1;
int gNeighbours[4];  // strict: the 4 neighbours' coordinates, packed (candidates equal to one are refused)
bool refused(ivec2 u) {
  if (pc.strict == 0) return false;
  if (!synthValid(u, pc.validLo, pc.validHi)) return true;
  int pu = (u.x & 0xffff) | (u.y << 16);
  return pu == gNeighbours[0] || pu == gNeighbours[1] || pu == gNeighbours[2] || pu == gNeighbours[3];
}
ivec4 tCodeA, tLabelA, tWeightA;  // cross samples 1..4
int tCode0, tLabel0, tWeight0;     // centre
int tSign0;                        // χ·σQ at the centre (the structure term)
bool anyGuide;
// The source each 5×5 tap continues, S(p + t) − spacing·t, packed x | y << 16 for one compare
// (x and y each span less than 2^16 values, so the packing keeps equality).
int r5[kNbhTaps];
int packXY(ivec2 v) { return (v.x & 0xffff) | (v.y << 16); }

ivec2 clampEx(ivec2 u) { return clamp(u, ivec2(0), pc.exSize - 1); }
int exIndex(ivec2 u) { return gLevelBase + u.y * pc.exSize.x + u.x; }
ivec2 S(ivec2 q) { return ivec2(texelFetch(state, synthRectIndex(q, pc.origin, pc.size)).rg); }
// The two signed 16-bit halves of a word.
ivec2 lohi(uint w) { return ivec2(bitfieldExtract(int(w), 0, 16), bitfieldExtract(int(w), 16, 16)); }
ivec4 lohi2(uint a, uint b) { return ivec4(lohi(a), lohi(b)); }

uint sq4(ivec4 d) {
  ivec4 c = clamp(d, ivec4(-kDiffClamp), ivec4(kDiffClamp));
  ivec4 s = c * c;
  return uint(s.x) + uint(s.y) + uint(s.z) + uint(s.w);
}

uint guideAt(ivec2 u, int tc, int tl, int tw) {
  ivec2 eg = lohi(texelFetch(eguide, exIndex(clampEx(u))).r);
  return synthGuideTerm(tc, tl, tw, eg.x, eg.y, pc.lambdaQ);
}

// c ×(1 + κc·(25 − a)/25), a = the taps of the 5×5 whose coordinate continues u.
uint coherencePenalized(ivec2 u, uint c) {
  int a = 0, pu = packXY(u);
  for (int t = 0; t < kNbhTaps; ++t) a += int(r5[t] == pu);
  return c + (c >> 4) * synthCoherenceMul(pc.coherenceQ, a);
}

uint cost(ivec2 u) {  // u already clamped
  uvec4 w = texelFetch(nbh, exIndex(u));
  ivec4 n0 = lohi2(w.x, w.y);
  ivec4 n1 = lohi2(w.z, w.w);
  uint c = sq4(nS0 - n0) + sq4(nS1 - n1);
  if (anyGuide) {
    int d = 2 * pc.spacing;
    ivec2 eg = lohi(texelFetch(eguide, exIndex(u)).r);  // the centre sample, u is clamped
    if (tWeight0 != 0) c += synthGuideTerm(tCode0, tLabel0, tWeight0, eg.x, eg.y, pc.lambdaQ);
    if (tSign0 != 0 && (eg.x > 0) != (tCode0 > 0)) c += uint(tSign0);
    if (tWeightA.x != 0) c += guideAt(u + ivec2(d, 0), tCodeA.x, tLabelA.x, tWeightA.x);
    if (tWeightA.y != 0) c += guideAt(u + ivec2(-d, 0), tCodeA.y, tLabelA.y, tWeightA.y);
    if (tWeightA.z != 0) c += guideAt(u + ivec2(0, d), tCodeA.z, tLabelA.z, tWeightA.z);
    if (tWeightA.w != 0) c += guideAt(u + ivec2(0, -d), tCodeA.w, tLabelA.w, tWeightA.w);
  }
  return coherencePenalized(u, min(c, kCostCap));
}

// The k-coherence set of source u (kCount of them, penalized).
void kCoherenceCandidates(ivec2 u, inout ivec2 best, inout uint bestCost) {
  int kb = exIndex(u) * pc.kStride;
  for (int j = 0; j < kCount; ++j) {
    uint v = texelFetch(kcoh, kb + j).r;
    ivec2 k = ivec2(int(v & 0xffffu), int(v >> 16));
    if (refused(k)) continue;
    uint cc = cost(k);
    cc += (cc >> 4) * uint(pc.kPenaltyQ);
    if (cc < bestCost) { bestCost = cc; best = k; }
  }
}

void target(ivec2 q, out int code, out int label, out int weight, out int chi) {
  vec4 t = uintBitsToFloat(texelFetch(tguide, synthRectIndex(q, pc.origin, pc.size)));
  code = synthCode(t.x);
  label = synthLabel(t.y);
  chi = synthChi(t.z);
  weight = chi * pc.guidanceQ;
}

void main() {
  ivec2 g = ivec2(gl_GlobalInvocationID.xy);
  ivec2 off = (pc.parity - pc.workOrigin) & 1;
  ivec2 cnt = (pc.workSize - off + 1) >> 1;
  if (g.x >= cnt.x || g.y >= cnt.y) return;
  ivec2 p = pc.workOrigin + off + 2 * g;
  gLevelBase = pc.level * pc.exSize.x * pc.exSize.y;

  // Output neighbourhood: appearance at the neighbours' coordinates, projected (exact integers).
  // The 3×3 centre of the 5×5 coordinates is kept for the coherence sources.
  ivec4 acc0 = ivec4(0), acc1 = ivec4(0);
  ivec2 s3[9];
  for (int t = 0; t < kNbhTaps; ++t) {
    ivec2 dt = ivec2(t % 5 - 2, t / 5 - 2);
    ivec2 st = S(p + dt);
    r5[t] = packXY(st - pc.spacing * dt);
    if (abs(dt.x) <= 1 && abs(dt.y) <= 1) s3[(dt.y + 1) * 3 + dt.x + 1] = st;
    uvec2 aw = texelFetch(app, exIndex(st)).rg;
    ivec4 a = lohi2(aw.x, aw.y);
    acc0 += PROJ(t * 8 + 0) * a.x + PROJ(t * 8 + 2) * a.y + PROJ(t * 8 + 4) * a.z + PROJ(t * 8 + 6) * a.w;
    acc1 += PROJ(t * 8 + 1) * a.x + PROJ(t * 8 + 3) * a.y + PROJ(t * 8 + 5) * a.z + PROJ(t * 8 + 7) * a.w;
  }
  nS0 = acc0 >> 12;
  nS1 = acc1 >> 12;

  int c, l, w, x;
  target(p, tCode0, tLabel0, tWeight0, x);
  tSign0 = x * pc.signQ;
  target(p + ivec2(2, 0), c, l, w, x);  tCodeA.x = c; tLabelA.x = l; tWeightA.x = w;
  target(p + ivec2(-2, 0), c, l, w, x); tCodeA.y = c; tLabelA.y = l; tWeightA.y = w;
  target(p + ivec2(0, 2), c, l, w, x);  tCodeA.z = c; tLabelA.z = l; tWeightA.z = w;
  target(p + ivec2(0, -2), c, l, w, x); tCodeA.w = c; tLabelA.w = l; tWeightA.w = w;
  anyGuide = tWeight0 != 0 || tSign0 != 0 || any(notEqual(tWeightA, ivec4(0)));

  // Coherence sources and their k-coherence sets (self first: ties keep it). The d = 0 source
  // is outside the loop: its own cost is the pixel's (a masked call would still cost its time).
  gNeighbours[0] = packXY(s3[1]);
  gNeighbours[1] = packXY(s3[3]);
  gNeighbours[2] = packXY(s3[5]);
  gNeighbours[3] = packXY(s3[7]);
  ivec2 best = s3[4];
  // Strict: the pixel's own coordinate when it repeats a neighbour's (two upsampled children that
  // collide) competes as the worst candidate, so any other one replaces it.
  uint bestCost = refused(best) ? 0xffffffffu : cost(best);
  ivec2 src[9];
  src[0] = clampEx(s3[4]);
  int nSrc = 1;
  kCoherenceCandidates(src[0], best, bestCost);
  for (int t = 1; t < 9; ++t) {
    int n = t <= 4 ? t - 1 : t;  // the 3×3 neighbours 0..8 without the centre 4
    ivec2 d = ivec2(n % 3 - 1, n / 3 - 1);
    ivec2 u = s3[n] - pc.spacing * d;
    if (refused(u)) continue;
    u = clampEx(u);
    bool seen = false;
    for (int j = 0; j < nSrc; ++j) seen = seen || all(equal(src[j], u));
    if (seen) continue;
    src[nSrc++] = u;
    uint cc = cost(u);
    if (cc < bestCost) { bestCost = cc; best = u; }
    kCoherenceCandidates(u, best, bestCost);
  }
  // Random walk around the best, radius halved per sample.
  for (int i = 0; i < pc.randomSamples; ++i) {
    int r = max((pc.randomRadius * pc.spacing) >> i, 1);
    uint m = uint(2 * r + 1);
    uint h = synthHash(pc.seed, kSaltRandom + uint(pc.pass * 8 + i), pc.level, p);
    ivec2 u;
    if (pc.strict != 0) {  // uniform in the part of the square inside the valid region
      ivec2 lo = max(best - r, pc.validLo), hi = min(best + r, pc.validHi);
      uvec2 n = uvec2(hi - lo + 1);
      u = lo + ivec2(int(h % n.x), int(synthMix(h) % n.y));
      if (refused(u)) continue;
    } else {
      u = clampEx(best + ivec2(int(h % m) - r, int(synthMix(h) % m) - r));
    }
    uint cc = cost(u);
    cc += (cc >> 4) * uint(pc.penaltyQ);  // coherence preference
    if (cc < bestCost) { bestCost = cc; best = u; }
  }
  scratch[synthRectIndex(p, pc.origin, pc.size)] = best;
}
