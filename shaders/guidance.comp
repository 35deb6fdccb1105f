#version 450
#extension GL_GOOGLE_include_directive : require
// Guidance of the procedural structure: distance code, label, χ (guidancePixel in
// engine/structure/guidance_reference.h, which defines each term).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
// Bindings and push constants: shaders/include/structure_interface.h.
#include "structure_guidance.glsl"

layout(local_size_x = kStructureGroup, local_size_y = kStructureGroup) in;
struct Guidance {
  float code;
  float chi;
  uint label;
  uint reserved;
};
layout(std430, set = 0, binding = kGuidanceBindingField) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = kGuidanceBindingEll) readonly buffer Ell { float ell[]; };
layout(std430, set = 0, binding = kGuidanceBindingDistance) readonly buffer Distance { float distance[]; };
layout(std430, set = 0, binding = kGuidanceBindingOut) writeonly buffer GuidanceOut { Guidance guidance[]; };
layout(std430, set = 0, binding = kGuidanceBindingT) readonly buffer TransitionT { float transitionT[]; };
layout(push_constant) uniform Push { GUIDANCE_PUSH_FIELDS(SPT_FIELD) } pc;
// Whether the pass has a t buffer (GuidancePass made for a transition): a specialization
// constant, since lavapipe runs both sides of a branch and the t read costs a storage load per lane.
layout(constant_id = 0) const bool kTransition = true;

Guidance guidancePixel(float f, float l, float sd, float lo, float hi) {
  Guidance g;
  g.code = unitDistanceCode(sd, pc.codeRange, pc.codePower);
  g.chi = guidanceChi(f, lo, hi, pc.chi);
  g.label = guidanceLabel(sd > 0.0, l, pc.nLabels);
  g.reserved = 0u;
  return g;
}

void main() {
  // The pixels [x0, x1) × [y0, y1) of the W × H buffers (GuidancePass::setRect).
  uvec2 p = gl_GlobalInvocationID.xy + uvec2(pc.x0, pc.y0);
  if (p.x >= pc.x1 || p.y >= pc.y1) return;
  uint k = p.x + p.y * pc.width;
  float lo = pc.bandLo, hi = pc.bandHi;
  if (kTransition && pc.useT != 0u) {
    float t = transitionT[k];
    vec3 sa = vec3(pc.thresholdA, pc.belowA, pc.aboveA), sb = vec3(pc.thresholdB, pc.belowB, pc.aboveB);
    lo = transitionBlend(pc.bandLo, pc.bandLoB, t, sa, sb);
    hi = transitionBlend(pc.bandHi, pc.bandHiB, t, sa, sb);
  }
  guidance[k] = guidancePixel(field[k], ell[k], distance[k], lo, hi);
}
