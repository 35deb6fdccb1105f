#version 450
// Packs the structure stage's outputs of one level into the synthesizer's guidance contract
// (engine/synthesis/procedural_guidance.h, packGuidance() is the C++ mirror):
//   out = {distanceCode(dF), label / N, χ, 0} over the core of the padded window, where
//   dF = sign(d)·((|d| − ½)·2^k + ½) is the level distance d converted to finest pixels and
//   distanceCode(x) = sign(x)·min(|x|/range, 1)^power.
// Bindings and push constants: shaders/include/synth_interface.h (distance: jump flood, signed,
// level pixels over the padded window PW = W + 2·pad; guidance: the structure stage's; packed:
// the core, row-major, j = 0 the bottom row).
#extension GL_GOOGLE_include_directive : require
#include "synth_interface.h"

layout(local_size_x = 16, local_size_y = 16) in;
struct Guidance {
  float code;
  float chi;
  uint label;
  uint reserved;
};
layout(std430, set = 0, binding = kPackBindingDistance) readonly buffer Distance { float distance[]; };
layout(std430, set = 0, binding = kPackBindingGuidance) readonly buffer GuidanceIn { Guidance guidance[]; };
layout(std430, set = 0, binding = kPackBindingPacked) writeonly buffer Packed { vec4 packed[]; };
layout(push_constant) uniform Push { SYNTH_PACK_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = (p.x + pc.pad) + (p.y + pc.pad) * pc.paddedWidth;
  float d = distance[k];
  float a = (abs(d) - 0.5) * pc.spacing + 0.5;
  float m = pow(min(a / pc.range, 1.0), pc.power);
  float code = d > 0.0 ? m : -m;
  Guidance g = guidance[k];
  packed[p.x + p.y * pc.width] = vec4(code, float(g.label) / pc.nLabels, g.chi, 0.0);
}
