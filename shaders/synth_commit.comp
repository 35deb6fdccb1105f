#version 450
// Copies the pixels of one parity class in the sub-pass's work rectangle from scratch back into the
// state (after synth_correct).
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = kSynthGroup2D, local_size_y = kSynthGroup2D) in;
layout(std430, set = 0, binding = kCommitBindingScratch) readonly buffer Scratch { ivec2 scratch[]; };
layout(std430, set = 0, binding = kCommitBindingState) buffer State { ivec2 state[]; };
layout(push_constant) uniform Push { SYNTH_COMMIT_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  ivec2 g = ivec2(gl_GlobalInvocationID.xy);
  ivec2 off = (pc.parity - pc.workOrigin) & 1;
  ivec2 cnt = (pc.workSize - off + 1) >> 1;
  if (g.x >= cnt.x || g.y >= cnt.y) return;
  int i = synthRectIndex(pc.workOrigin + off + 2 * g, pc.origin, pc.size);
  state[i] = scratch[i];
}
