#version 460
// The PPTBF of the pair (A, B) at a per-pixel t (engine/pptbf/transition_pass.h; the rules:
// shaders/include/pptbf_transition.glsl, docs/transitions.md). Where t is exactly 0 (1) a pixel is
// A's (B's) plain PPTBF, copied from PptbfPass's field (TransitionPass renders it for the rows that
// have such pixels); elsewhere both sides are evaluated. In place (no per-key caches), general (the switches
// come from the uniforms: they differ between the sides).
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfWorkgroupSize, local_size_y = kPptbfWorkgroupSize, local_size_z = 1) in;

#define PPTBF_BATCH
#define PPTBF_SEED_POSITIONS
#include "pptbf_inputs.glsl"

struct TransitionSide { PPTBF_TRANSITION_SIDE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kTransitionBindingSides) readonly buffer Sides { TransitionSide sides[2]; };
layout(std430, set = 0, binding = kTransitionBindingT) readonly buffer TransitionT { float transitionT[]; };
layout(set = 0, binding = kPptbfBindingBlocks) uniform usamplerBuffer pptbfBlockWords;
layout(std430, set = 0, binding = kPptbfBindingField) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = kPptbfBindingLabel) writeonly buffer LabelOut { float labelOut[]; };
layout(std430, set = 0, binding = kTransitionBindingPlainField) readonly buffer PlainField { float plainField[]; };
layout(std430, set = 0, binding = kTransitionBindingPlainLabel) readonly buffer PlainLabel { float plainLabel[]; };
layout(push_constant) uniform TransitionPush { PPTBF_TRANSITION_PUSH_FIELDS(SPT_FIELD) } pc;
// false: the copy-only variant, for tiles without a pixel strictly inside (0, 1). On lavapipe both
// sides of a branch run, so the interpolation costs its full time wherever it is compiled in.
layout(constant_id = kTransitionSpecBlend) const bool kBlend = true;

TransitionSide gSide;
#define PPTBF_PLANE_OXL gSide.oxl
#define PPTBF_PLANE_OYL gSide.oyl
#define PPTBF_PLANE_SCALE gSide.scale
#define PPTBF_PLANE_COLUMNS gSide.columns
#define PPTBF_PLANE_ROWS gSide.rows
#define PPTBF_PLANE_PERIOD_X gSide.periodX
#define PPTBF_PLANE_PERIOD_Y gSide.periodY

vec4 pptbfBlock(int e, int part) {
    int w = 8 * e + 4 * part;
    return uintBitsToFloat(uvec4(texelFetch(pptbfBlockWords, w).x, texelFetch(pptbfBlockWords, w + 1).x,
                                 texelFetch(pptbfBlockWords, w + 2).x, texelFetch(pptbfBlockWords, w + 3).x));
}

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_feature.glsl"
#include "pptbf_eval.glsl"
#include "pptbf_transition.glsl"

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (g.x >= pc.tileW || g.y >= pc.tileH) return;
    int i = pc.tileX + g.x, j = pc.tileY + g.y;
    if (i >= pc.width || j >= pc.height) return;
    uint idx = uint(i) + uint(j) * uint(pc.width);
    float t = transitionT[idx];
    int block;
    if (!kBlend || (pc.blendEverywhere == 0 && (t == 0.0 || t == 1.0))) {
        // t is 0 (1): A's (B's) plain field, rendered by PptbfPass (its caches and variants).
        uint k = t == 0.0 ? idx : idx + uint(pc.width) * uint(pc.height);
        fieldOut[idx] = plainField[k];
        labelOut[idx] = plainLabel[k];
        return;
    }
    PptbfUniformsT a = pptbfBatchUniforms[0], b = pptbfBatchUniforms[1];
    vec4 rawA = vec4(sides[0].aniso, sides[0].phase, sides[0].thickness, 0.0);
    vec4 rawB = vec4(sides[1].aniso, sides[1].phase, sides[1].thickness, 0.0);
    PptbfUniformsT ua = transitionUniforms(a, a, b, rawA, rawB, t);
    PptbfUniformsT ub = transitionUniforms(b, a, b, rawA, rawB, t);
    // A's geometry (its points kept), B's (its points stay), B's value, A's points back, A's value.
    gSide = sides[0];
    u = ua;
    transitionGeometry(0, modelCoordinates(i, j, block));
    transitionKeepPoints();
    gSide = sides[1];
    u = ub;
    transitionGeometry(1, modelCoordinates(i, j, block));
    precise float d0 = transitionLerpKept(tD0[0], tD0[1], t);
    transitionWindows(1, d0 - tD0[1]);
    float vb = transitionValue(1);
    transitionRestorePoints();
    u = ua;
    transitionWindows(0, d0 - tD0[0]);
    float va = transitionValue(0);
    vec3 sa = vec3(sides[0].blendThreshold, sides[0].blendBelow, sides[0].blendAbove);
    vec3 sb = vec3(sides[1].blendThreshold, sides[1].blendBelow, sides[1].blendAbove);
    fieldOut[idx] = transitionBlend(va, vb, t, sa, sb);
    labelOut[idx] = transitionLerpKept(tLabel[0], tLabel[1], t);
}
