#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, one step of length `step` = 2^`log2Step` (jfaStep, engine/structure/jfa_reference.h,
// which documents the algorithm: p itself first, then the 8 neighbours p + step·(dx, dy), dy outer,
// dx inner; jfaCandidate of each; the strictly nearest wins; neighbours outside the grid skipped).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
// Bindings and push constants: shaders/include/structure_interface.h.
//
// Layout of the work, for speed on lavapipe (where every load of a storage buffer is a loop over
// the lanes, and a texel fetch is one vector gather): an invocation computes the 2×2 pixels
// (x0, y0) + step·{0, 1}², x0 = 2·step·(bx >> log2Step) + (bx & (step − 1)) (y0 alike), and fetches
// the 4×4 words (x0, y0) + step·{−1, 0, 1, 2}² they need, each once: 4 fetches per pixel, not 9.
// Each pixel then runs jfaStep's sequence of comparisons exactly. A word outside the grid is
// replaced by kJfaNoSeed at position kJfaNoSeed: its candidate is then a no-seed word whatever the
// classes, i.e. the far point, which never wins (as if skipped, see jfa_reference.h).
#include "structure_jfa.glsl"

layout(local_size_x = kJfaStepGroup, local_size_y = kJfaStepGroup) in;
layout(set = 0, binding = kJfaStepBindingIn) uniform usamplerBuffer wordsIn;
layout(std430, set = 0, binding = kJfaStepBindingOut) writeonly buffer WordsOut { uint wordsOut[]; };
layout(push_constant) uniform Push { JFA_STEP_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  int W = int(pc.width), H = int(pc.height), s = pc.step, l = pc.log2Step;
  int bx = int(gl_GlobalInvocationID.x), by = int(gl_GlobalInvocationID.y);
  int x0 = ((bx >> l) << (l + 1)) + (bx & (s - 1));
  int y0 = ((by >> l) << (l + 1)) + (by & (s - 1));
  if (x0 >= W || y0 >= H) return;
  int xs[4], ys[4];
  bool inX[4], inY[4];
  for (int u = 0; u < 4; ++u) {
    int x = x0 + s * (u - 1), y = y0 + s * (u - 1);
    inX[u] = uint(x) < uint(W);
    inY[u] = uint(y) < uint(H);
    xs[u] = clamp(x, 0, W - 1);
    ys[u] = clamp(y, 0, H - 1);
  }
  uint word[4][4], position[4][4];
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 4; ++u) {
      uint w = texelFetch(wordsIn, xs[u] + ys[v] * W).r;
      bool inside = inX[u] && inY[v];
      word[v][u] = inside ? w : kJfaNoSeed;
      position[v][u] = inside ? jfaPack(xs[u], ys[v]) : kJfaNoSeed;
    }
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      int i = x0 + s * a, j = y0 + s * b;
      uint own = word[b + 1][a + 1];
      uint best = own;
      uint bestD2 = jfaSquaredDistance(own, i, j);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0) continue;
          uint candidate = jfaCandidate(own, word[b + 1 + dy][a + 1 + dx], position[b + 1 + dy][a + 1 + dx]);
          uint d2 = jfaSquaredDistance(candidate, i, j);
          if (d2 < bestD2) {
            best = candidate;
            bestD2 = d2;
          }
        }
      if (i < W && j < H) wordsOut[i + j * W] = best;
    }
}
