#version 450
#extension GL_GOOGLE_include_directive : require
// A tile's display: its values (from the engine's passes) colour-mapped by mode into packed 8-bit
// pixels, top row first (include/view_interface.h). Run once per change of the tile or the mode;
// the view is then copied or resampled from these pixels every frame.
#include "view_interface.h"
#include "synth_common.glsl"  // synthMix: the label colours of spt structure render's labels.png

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

uint packBytes(uvec3 b) {
  if (pc.swapRB != 0) b = b.bgr;
  return b.r | (b.g << 8) | (b.b << 16) | (255u << 24);
}

// The encodings of spt structure render's labels.png, guidance.png (the paper's Fig. 2) and
// chi.png (app/spt/cmd_structure.cpp, writeStructureMaps), so the view shows those files' pixels.
uvec3 labelBytes(uint label) {
  if (label == 0u) return uvec3(0u);
  uint h = synthMix(label * 0x9e3779b9u + 0x632be5abu);
  return uvec3(64u) + (uvec3(h, h >> 8, h >> 16) & uvec3(255u)) * 191u / 255u;
}

uvec3 guidanceBytes(GuidancePixel g, int nLabels) {
  float s = min(abs(2.0 * g.code - 1.0), 1.0);
  uint strength = uint(100 + int(150.0 * s));
  uint n = uint(max(nLabels, 1));
  return uvec3(g.code > 0.5 ? strength : 100u, g.code < 0.5 ? strength : 100u,
               g.label != 0u ? 55u + (200u * min(g.label, uint(nLabels))) / n : 0u);
}

uint chiByte(float chi) { return uint(clamp(floor(255.0 * chi + 0.5), 0.0, 255.0)); }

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
    out_ = packBytes(labelBytes(guidance[k].label));
  } else if (kMode == kViewModeGuidance) {
    out_ = packBytes(guidanceBytes(guidance[k], pc.nLabels));
  } else if (kMode == kViewModeChi) {
    out_ = grey(chiByte(guidance[k].chi));
  } else if (kMode == kViewModeTexture) {
    vec4 c = colour[k];
    out_ = pack(pc.nLabels < 3 ? c.rrr : c.rgb);
  } else {
    out_ = pack(binary[k] != 0u ? params.previewForeground.rgb : params.previewBackground.rgb);
  }
  display[uint(p.x) + uint(pc.size - 1 - p.y) * uint(pc.size)] = out_;
}
