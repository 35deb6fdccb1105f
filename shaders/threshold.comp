#version 450
#extension GL_GOOGLE_include_directive : require
// Binary structure from the PPTBF field: binary = field > threshold (raw value; 1 = foreground).
// Mirrors thresholdBinary in engine/structure/guidance_reference.h; the threshold value comes from
// the statistics window (percentile, or the REF-equivalent raw value of threshold_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
// Bindings and push constants: shaders/include/structure_interface.h.
#include "structure_guidance.glsl"

layout(local_size_x = kStructureGroup, local_size_y = kStructureGroup) in;
layout(std430, set = 0, binding = kThresholdBindingField) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = kThresholdBindingBinary) writeonly buffer BinaryOut { uint binary[]; };
layout(std430, set = 0, binding = kThresholdBindingT) readonly buffer TransitionT { float transitionT[]; };
layout(push_constant) uniform Push { THRESHOLD_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  float threshold = pc.useT != 0u ? transitionBlend(pc.threshold, pc.thresholdB, transitionT[k], vec3(pc.threshold, pc.belowA, pc.aboveA), vec3(pc.thresholdB, pc.belowB, pc.aboveB)) : pc.threshold;
  binary[k] = thresholdBinary(field[k], threshold);
}
