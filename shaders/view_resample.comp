#version 450
#extension GL_GOOGLE_include_directive : require
// The tiles' display pixels into the view where a tile is not drawn 1:1: coarser tiles magnified
// as previews, or tiles at a scale between powers of two (nearest pixel, as defined in
// include/view_interface.h). One dispatch draws a whole batch: each work group finds its draw.
#include "view_interface.h"

layout(local_size_x = 32, local_size_y = 8) in;
// Texel buffers: on lavapipe a storage-buffer load is a loop over the lanes, a texel fetch one gather.
layout(set = 0, binding = kResampleBindingAtlas) uniform usamplerBuffer atlas;
layout(set = 0, binding = kResampleBindingDraws) uniform usamplerBuffer draws;
layout(set = 0, binding = kResampleBindingGroups) uniform usamplerBuffer groupDraw;
layout(std430, set = 0, binding = kResampleBindingView) writeonly buffer View { uint view[]; };
layout(push_constant) uniform Push { VIEW_RESAMPLE_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  int g = pc.firstGroup + int(gl_WorkGroupID.x);
  int d = int(texelFetch(groupDraw, g).x);
  ivec4 rect = ivec4(texelFetch(draws, d * kResampleDrawTexels));
  uvec4 geo = texelFetch(draws, d * kResampleDrawTexels + 1);
  ivec4 at = ivec4(texelFetch(draws, d * kResampleDrawTexels + 2));
  float ax = uintBitsToFloat(geo.x), ay = uintBitsToFloat(geo.y), b = uintBitsToFloat(geo.z);
  int size = int(geo.w), k = g - at.y;
  ivec2 s = rect.xy + ivec2(k % at.z, k / at.z) * ivec2(gl_WorkGroupSize.xy) + ivec2(gl_LocalInvocationID.xy);
  if (s.x >= rect.z || s.y >= rect.w) return;
  int i = int(floor(ax + float(s.x) * b + 0.5));
  int j = int(floor(ay + float(pc.viewHeight - 1 - s.y) * b + 0.5));
  if (i < 0 || j < 0 || i >= size || j >= size) return;
  view[uint(s.x) + uint(s.y) * uint(pc.viewWidth)] = texelFetch(atlas, at.x + i + (size - 1 - j) * size).x;
}
