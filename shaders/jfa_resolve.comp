#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, last pass: signed distance to the structure border in pixels, + inside the
// foreground, − outside, |d| clamped at `clamp` (jfaResolve, engine/structure/jfa_reference.h;
// the definition of the distance is in engine/structure/edt_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: uint  binary[W·H]    (read)
//   binding 1: uint  seeds[W·H]     (read; the last step's output)
//   binding 2: float distance[W·H]  (write)
//   push (12 bytes): uint width; uint height; int clamp
#include "structure_jfa.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, set = 0, binding = 0) readonly buffer BinaryIn { uint binary[]; };
layout(std430, set = 0, binding = 1) readonly buffer SeedsIn { uint seeds[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Distance { float distance[]; };
layout(push_constant) uniform Push { uint width; uint height; int clamp; } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  distance[k] = jfaResolve(binary[k] != 0u, seeds[k], int(p.x), int(p.y), pc.clamp);
}
