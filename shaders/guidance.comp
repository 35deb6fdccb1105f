#version 450
#extension GL_GOOGLE_include_directive : require
// Guidance of the procedural structure: distance code, label, χ (guidancePixel in
// engine/structure/guidance_reference.h, which defines each term).
// Buffers row-major, index i + j·W, j = 0 the bottom row.
//   binding 0: float field[W·H]     (read; raw PPTBF value)
//   binding 1: float ell[W·H]       (read; the PPTBF's per-cell label value ℓ ∈ [0, 1])
//   binding 2: float distance[W·H]  (read; jfa_resolve's signed distance)
//   binding 3: Guidance guidance[W·H] (write; {float code; float chi; uint label; uint reserved})
//   push (32 bytes): uint width; uint height; int nLabels; float chi; float bandLo; float bandHi;
//                    float codeRange; float codePower   (χ band = (bandLo, bandHi])
#include "structure_guidance.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
struct Guidance {
  float code;
  float chi;
  uint label;
  uint reserved;
};
layout(std430, set = 0, binding = 0) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = 1) readonly buffer Ell { float ell[]; };
layout(std430, set = 0, binding = 2) readonly buffer Distance { float distance[]; };
layout(std430, set = 0, binding = 3) writeonly buffer GuidanceOut { Guidance guidance[]; };
layout(push_constant) uniform Push {
  uint width;
  uint height;
  int nLabels;
  float chi;
  float bandLo;
  float bandHi;
  float codeRange;
  float codePower;
} pc;

Guidance guidancePixel(float f, float l, float sd) {
  Guidance g;
  g.code = distanceCode(sd, pc.codeRange, pc.codePower);
  g.chi = guidanceChi(f, pc.bandLo, pc.bandHi, pc.chi);
  g.label = guidanceLabel(sd > 0.0, l, pc.nLabels);
  g.reserved = 0u;
  return g;
}

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.width || p.y >= pc.height) return;
  uint k = p.x + p.y * pc.width;
  guidance[k] = guidancePixel(field[k], ell[k], distance[k]);
}
