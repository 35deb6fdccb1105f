#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, first pass: every pixel gets its class and no seed (jfaInit,
// engine/structure/jfa_reference.h). Buffers row-major, index i + j·W, j = 0 the bottom row.
// Bindings and push constants: shaders/include/structure_interface.h.
#include "structure_jfa.glsl"

layout(local_size_x = kStructureGroup, local_size_y = kStructureGroup) in;
layout(std430, set = 0, binding = kJfaInitBindingBinary) readonly buffer BinaryIn { uint binary[]; };
layout(std430, set = 0, binding = kJfaInitBindingWords) writeonly buffer Words { uint words[]; };
layout(push_constant) uniform Push { JFA_INIT_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  words[k] = jfaInit(binary[k] != 0u);
}
