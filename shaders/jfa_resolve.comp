#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, last pass: signed distance to the structure border in pixels, + inside the
// foreground, − outside, |d| clamped at `clamp` (jfaResolve, engine/structure/jfa_reference.h;
// the definition of the distance is in engine/structure/edt_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: uniform texel buffer (R32_UINT) words[W·H] (read; the last step's output)
//   binding 1: float distance[W·H] (write)
//   push (12 bytes): uint width; uint height; int clamp
#include "structure_jfa.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(set = 0, binding = 0) uniform usamplerBuffer words;
layout(std430, set = 0, binding = 1) writeonly buffer Distance { float distance[]; };
layout(push_constant) uniform Push { uint width; uint height; int clamp; } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  distance[k] = jfaResolve(texelFetch(words, int(k)).r, int(p.x), int(p.y), pc.clamp);
}
