#version 450
#extension GL_GOOGLE_include_directive : require
// A tile's display: its values (from the engine's passes) colour-mapped by mode into packed 8-bit
// pixels, top row first (include/view_interface.h). Run once per change of the tile or the mode;
// the view is then copied or resampled from these pixels every frame.
#include "view_interface.h"

layout(local_size_x = 32, local_size_y = 8) in;

struct GuidancePixel { float code; float chi; uint label; uint reserved; };

layout(std430, set = 0, binding = 0) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = 1) readonly buffer Binary { uint binary[]; };
layout(std430, set = 0, binding = 2) readonly buffer Distance { float distance[]; };
layout(std430, set = 0, binding = 3) readonly buffer Guidance { GuidancePixel guidance[]; };
layout(std430, set = 0, binding = 4) readonly buffer Colour { vec4 colour[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Display { uint display[]; };
layout(std430, set = 0, binding = 6) readonly buffer Params {
  float fieldThreshold[256];
  vec4 previewForeground;
  vec4 previewBackground;
} params;

layout(push_constant) uniform Push { VIEW_TILE_PUSH_FIELDS(SPT_FIELD) } pc;
// The mode is a specialization constant: llvmpipe runs every side of a branch it cannot prove
// uniform, so one pipeline per mode keeps a pixel to the loads its mode needs.
layout(constant_id = 0) const int kMode = 1;

uint fieldByte(float v) {
  // The largest k with v >= fieldThreshold[k] (thresholds increase with k); NaN compares false.
  uint lo = 0u;
  for (uint step = 128u; step > 0u; step >>= 1u)
    if (lo + step <= 255u && v >= params.fieldThreshold[lo + step]) lo += step;
  return lo;
}

vec3 labelColour(uint label) {
  if (label == 0u) return vec3(0.12);
  uint h = label * 0x9E3779B1u;
  h ^= h >> 15; h *= 0x85EBCA77u; h ^= h >> 13;
  return vec3(float(h & 255u), float((h >> 8) & 255u), float((h >> 16) & 255u)) / 255.0 * 0.7 + 0.3;
}

vec3 distanceColour(float d) {
  // Signed distance in pixels: orange inside, blue outside, darker with |d|, an isoline every 8.
  float a = clamp(abs(d) / 32.0, 0.0, 1.0);
  vec3 inside = mix(vec3(1.0, 0.85, 0.55), vec3(0.55, 0.2, 0.05), a);
  vec3 outside = mix(vec3(0.6, 0.8, 1.0), vec3(0.05, 0.15, 0.4), a);
  vec3 c = d > 0.0 ? inside : outside;
  float ring = abs(fract(abs(d) / 8.0 + 0.5) - 0.5) * 8.0;  // pixels to the nearest isoline
  if (abs(d) < 31.0 && ring < 0.5) c *= 0.75;
  return c;
}

uint pack(vec3 c) {
  uvec3 b = uvec3(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5));
  if (pc.swapRB != 0) b = b.bgr;
  return b.r | (b.g << 8) | (b.b << 16) | (255u << 24);
}

uint grey(uint g) { return g | (g << 8) | (g << 16) | (255u << 24); }

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= pc.size || p.y >= pc.size) return;
  uint k = uint(p.x + pc.offset) + uint(p.y + pc.offset) * uint(pc.pitch);
  uint out_;
  if (kMode == kViewModeField) {
    out_ = grey(fieldByte(field[k]));
  } else if (kMode == kViewModeBinary) {
    out_ = grey(binary[k] != 0u ? 255u : 0u);
  } else if (kMode == kViewModeDistance) {
    out_ = pack(distanceColour(distance[k]));
  } else if (kMode == kViewModeLabels) {
    out_ = pack(labelColour(guidance[k].label));
  } else if (kMode == kViewModeGuidance) {
    GuidancePixel g = guidance[k];
    out_ = pack(vec3(g.code, float(g.label) / float(max(pc.nLabels, 1)), g.chi));
  } else if (kMode == kViewModeChi) {
    out_ = pack(vec3(guidance[k].chi));
  } else if (kMode == kViewModeTexture) {
    vec4 c = colour[k];
    out_ = pack(pc.nLabels < 3 ? c.rrr : c.rgb);
  } else {
    out_ = pack(binary[k] != 0u ? params.previewForeground.rgb : params.previewBackground.rgb);
  }
  display[uint(p.x) + uint(pc.size - 1 - p.y) * uint(pc.size)] = out_;
}
