#version 450
// The output: the finest coordinate map cut to the window, and every material map looked up
// through it (one coordinate map → consistent albedo, normal, roughness, ...).
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = kSynthGroup2D, local_size_y = kSynthGroup2D) in;
layout(std430, set = 0, binding = kLookupBindingState) readonly buffer State { ivec2 state[]; };
layout(std430, set = 0, binding = kLookupBindingMaps) readonly buffer Maps { vec4 maps[]; };
layout(std430, set = 0, binding = kLookupBindingCoords) writeonly buffer OutCoords { ivec2 outCoords[]; };
layout(std430, set = 0, binding = kLookupBindingOutMaps) writeonly buffer OutMaps { vec4 outMaps[]; };
layout(push_constant) uniform Push { SYNTH_LOOKUP_PUSH_FIELDS(SPT_FIELD) } pc;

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
