#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, first pass: every pixel starts with no seed (jfaInit, engine/structure/jfa_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: uint seeds[W·H]  (write; packed x | y << 16, 0xFFFFFFFF = none)
//   push (8 bytes): uint width; uint height
#include "structure_jfa.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, set = 0, binding = 0) writeonly buffer Seeds { uint seeds[]; };
layout(push_constant) uniform Push { uint width; uint height; } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  seeds[p.x + p.y * pc.width] = jfaInit();
}
