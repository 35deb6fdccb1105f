#version 450
#extension GL_GOOGLE_include_directive : require
// Binary structure from the PPTBF field: binary = field > threshold (raw value; 1 = foreground).
// Mirrors thresholdBinary in engine/structure/guidance_reference.h; the threshold value comes from
// the statistics window (percentile, or the REF-equivalent raw value of threshold_reference.h).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: float field[W·H]   (read)
//   binding 1: uint  binary[W·H]  (write; 0 or 1)
//   push (12 bytes): uint width; uint height; float threshold
#include "structure_guidance.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, set = 0, binding = 0) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = 1) writeonly buffer BinaryOut { uint binary[]; };
layout(push_constant) uniform Push { uint width; uint height; float threshold; } pc;

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  binary[k] = thresholdBinary(field[k], pc.threshold);
}
