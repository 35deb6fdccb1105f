#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, first pass: every pixel gets its class and no seed (jfaInit,
// engine/structure/jfa_reference.h). Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: uint binary[W·H] (read; != 0 is foreground)
//   binding 1: uint words[W·H]  (write; class bit 31 | seed, see structure_jfa.glsl)
//   push (8 bytes): uint width; uint height
#include "structure_jfa.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, set = 0, binding = 0) readonly buffer BinaryIn { uint binary[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Words { uint words[]; };
layout(push_constant) uniform Push { uint width; uint height; } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  words[k] = jfaInit(binary[k] != 0u);
}
