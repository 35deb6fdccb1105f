#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, one step of length `step` (jfaStep, engine/structure/jfa_reference.h, which documents
// the algorithm: p itself first, then the 8 neighbours p + step·(dx, dy), dy outer, dx inner; a
// neighbour of the other class is itself the candidate, one of the same class offers its seed;
// the strictly nearest candidate wins; neighbours outside the grid are skipped).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: uint binary[W·H]    (read; != 0 is foreground)
//   binding 1: uint seedsIn[W·H]   (read)
//   binding 2: uint seedsOut[W·H]  (write)
//   push (12 bytes): uint width; uint height; int step
#include "structure_jfa.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, set = 0, binding = 0) readonly buffer BinaryIn { uint binary[]; };
layout(std430, set = 0, binding = 1) readonly buffer SeedsIn { uint seedsIn[]; };
layout(std430, set = 0, binding = 2) writeonly buffer SeedsOut { uint seedsOut[]; };
layout(push_constant) uniform Push { uint width; uint height; int step; } pc;

uint jfaStep(int i, int j, int step) {
  int W = int(pc.width), H = int(pc.height);
  bool c = binary[i + j * W] != 0u;
  uint best = seedsIn[i + j * W];
  uint bestD2 = best == kJfaNoSeed ? 0xFFFFFFFFu : jfaSquaredDistance(best, i, j);
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      int x = i + step * dx, y = j + step * dy;
      if (x < 0 || y < 0 || x >= W || y >= H) continue;
      uint candidate = (binary[x + y * W] != 0u) != c ? jfaPack(x, y) : seedsIn[x + y * W];
      if (candidate == kJfaNoSeed) continue;
      uint d2 = jfaSquaredDistance(candidate, i, j);
      if (d2 < bestD2) {
        best = candidate;
        bestD2 = d2;
      }
    }
  }
  return best;
}

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  seedsOut[p.x + p.y * pc.width] = jfaStep(int(p.x), int(p.y), pc.step);
}
