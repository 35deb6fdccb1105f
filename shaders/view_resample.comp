#version 450
#extension GL_GOOGLE_include_directive : require
// A tile's display pixels into the view where the tile is not drawn 1:1: a coarser tile magnified
// as a preview, or any tile at a scale between powers of two (nearest pixel, as defined in
// include/view_interface.h).
#include "view_interface.h"

layout(local_size_x = 32, local_size_y = 8) in;
// A texel buffer: on lavapipe a storage-buffer load is a loop over the lanes, a texel fetch one gather.
layout(set = 0, binding = 0) uniform usamplerBuffer display;
layout(std430, set = 0, binding = 1) writeonly buffer View { uint view[]; };
layout(push_constant) uniform Push { VIEW_RESAMPLE_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  ivec2 s = pc.rect.xy + ivec2(gl_GlobalInvocationID.xy);
  if (s.x >= pc.rect.z || s.y >= pc.rect.w) return;
  int i = int(floor(pc.ax + float(s.x) * pc.b + 0.5));
  int j = int(floor(pc.ay + float(pc.viewHeight - 1 - s.y) * pc.b + 0.5));
  if (i < 0 || j < 0 || i >= pc.size || j >= pc.size) return;
  view[uint(s.x) + uint(s.y) * uint(pc.viewWidth)] = texelFetch(display, i + (pc.size - 1 - j) * pc.size).x;
}
