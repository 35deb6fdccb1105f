#version 450
#extension GL_GOOGLE_include_directive : require
// Jump flood, last pass: signed distance to the structure border in pixels, + inside the
// foreground, − outside, |d| clamped at `clamp` (jfaResolve, engine/structure/jfa_reference.h;
// the definition of the distance is in engine/structure/edt_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
// Bindings and push constants: shaders/include/structure_interface.h.
#include "structure_jfa.glsl"

layout(local_size_x = kStructureGroup, local_size_y = kStructureGroup) in;
layout(set = 0, binding = kJfaResolveBindingWords) uniform usamplerBuffer words;
layout(std430, set = 0, binding = kJfaResolveBindingDistance) writeonly buffer Distance { float distance[]; };
layout(push_constant) uniform Push { JFA_RESOLVE_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  distance[k] = jfaResolve(texelFetch(words, int(k)).r, int(p.x), int(p.y), pc.clamp);
}
