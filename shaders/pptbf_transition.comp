#version 460
// The PPTBF of the pair (A, B) at a per-pixel t, assembled (engine/pptbf/transition_pass.h):
// where t is exactly 0 (1) a pixel is A's (B's) plain PPTBF, rendered by that side's PptbfPass
// over the 64×64 tiles that have such pixels; elsewhere it is the blend stage's (shaders/pptbf_side.comp).
// One invocation per pixel of [first, first + count).
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = kTransitionBindingT) readonly buffer TransitionT { float transitionT[]; };
layout(std430, set = 0, binding = kTransitionBindingPlainField) readonly buffer PlainField { float plainField[]; };
layout(std430, set = 0, binding = kTransitionBindingPlainLabel) readonly buffer PlainLabel { float plainLabel[]; };
layout(std430, set = 0, binding = kTransitionBindingBandField) readonly buffer BandField { float bandField[]; };
layout(std430, set = 0, binding = kTransitionBindingBandLabel) readonly buffer BandLabel { float bandLabel[]; };
layout(std430, set = 0, binding = kTransitionBindingField) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = kTransitionBindingLabel) writeonly buffer LabelOut { float labelOut[]; };
layout(push_constant) uniform TransitionPush { PPTBF_TRANSITION_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
    if (gl_GlobalInvocationID.x >= uint(pc.count)) return;
    uint idx = uint(pc.first) + gl_GlobalInvocationID.x;
    float t = transitionT[idx];
    if (pc.everywhere == 0 && (t == 0.0 || t == 1.0)) {
        uint k = t == 0.0 ? idx : idx + uint(pc.pixels);
        fieldOut[idx] = plainField[k];
        labelOut[idx] = plainLabel[k];
    } else {
        fieldOut[idx] = bandField[idx];
        labelOut[idx] = bandLabel[idx];
    }
}
