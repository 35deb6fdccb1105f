#version 450
// The output: the finest coordinate map cut to the window, and every material map looked up
// through it (one coordinate map → consistent albedo, normal, roughness, ...).
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, set = 0, binding = 0) readonly buffer State { ivec2 state[]; };
layout(std430, set = 0, binding = 1) readonly buffer Maps { vec4 maps[]; };
layout(std430, set = 0, binding = 2) writeonly buffer OutCoords { ivec2 outCoords[]; };
layout(std430, set = 0, binding = 3) writeonly buffer OutMaps { vec4 outMaps[]; };
layout(push_constant) uniform Push {
  ivec2 origin; ivec2 size; ivec2 window; ivec2 windowSize; ivec2 exSize; int nMaps;
} pc;

void main() {
  ivec2 g = ivec2(gl_GlobalInvocationID.xy);
  if (g.x >= pc.windowSize.x || g.y >= pc.windowSize.y) return;
  ivec2 u = state[synthRectIndex(pc.window + g, pc.origin, pc.size)];
  int i = g.y * pc.windowSize.x + g.x;
  outCoords[i] = u;
  int n = pc.exSize.x * pc.exSize.y, e = u.y * pc.exSize.x + u.x;
  int wn = pc.windowSize.x * pc.windowSize.y;
  for (int m = 0; m < pc.nMaps; ++m) outMaps[m * wn + i] = maps[m * n + e];
}
