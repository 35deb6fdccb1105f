// Interface of the structure shaders (threshold, jfa_init, jfa_step, jfa_resolve, guidance; C++:
// engine/structure/*_pass.cpp). See interface.h. Buffers are row-major, index i + j·W, j = 0 the
// bottom row.
#ifndef STRUCTURE_INTERFACE_H
#define STRUCTURE_INTERFACE_H
#include "interface.h"

SPT_CONST(int, kStructureGroup, 16)   // 16×16 work groups (threshold, jfa_init, jfa_resolve, guidance)
SPT_CONST(int, kJfaStepGroup, 8)      // jfa_step: 8×8

// threshold: binary = field > threshold
SPT_CONST(int, kThresholdBindingField, 0)   // storage: float field[W·H]
SPT_CONST(int, kThresholdBindingBinary, 1)  // storage: uint binary[W·H] (written; 0 or 1)
SPT_CONST(int, kThresholdBindingT, 2)       // storage: float t[W·H] of a transition (read when useT ≠ 0)
// A transition (docs/transitions.md): the threshold of pixel k is transitionBlend(threshold,
// thresholdB, t[k], side A, side B) (transition_blend.glsl; a side: its threshold, below, above).
#define THRESHOLD_PUSH_FIELDS(F) \
    F(uint, width) F(uint, height) F(float, threshold) F(float, thresholdB) F(uint, useT) \
    F(float, belowA) F(float, aboveA) F(float, belowB) F(float, aboveB)
// jfa_init: seed words from the binary
SPT_CONST(int, kJfaInitBindingBinary, 0)  // storage: uint binary[W·H] (≠ 0 is foreground)
SPT_CONST(int, kJfaInitBindingWords, 1)   // storage: uint words[W·H] (written; structure_jfa.glsl)
#define JFA_INIT_PUSH_FIELDS(F) F(uint, width) F(uint, height)
// jfa_step: one flood step
SPT_CONST(int, kJfaStepBindingIn, 0)      // texel R32: words (read)
SPT_CONST(int, kJfaStepBindingOut, 1)     // storage: uint words (written)
#define JFA_STEP_PUSH_FIELDS(F) F(uint, width) F(uint, height) F(int, step) F(int, log2Step)
// jfa_resolve: the signed distance
SPT_CONST(int, kJfaResolveBindingWords, 0)     // texel R32: the last step's words
SPT_CONST(int, kJfaResolveBindingDistance, 1)  // storage: float distance[W·H] (written)
#define JFA_RESOLVE_PUSH_FIELDS(F) F(uint, width) F(uint, height) F(int, clamp)
// guidance: distance code, χ, label
SPT_CONST(int, kGuidanceBindingField, 0)     // storage: float field[W·H] (raw PPTBF value)
SPT_CONST(int, kGuidanceBindingEll, 1)       // storage: float ℓ[W·H]
SPT_CONST(int, kGuidanceBindingDistance, 2)  // storage: float distance[W·H]
SPT_CONST(int, kGuidanceBindingOut, 3)       // storage: Guidance[W·H] {code, χ, label, reserved} (written)
SPT_CONST(int, kGuidanceBindingT, 4)         // storage: float t[W·H] of a transition (read when useT ≠ 0)
#define GUIDANCE_PUSH_FIELDS(F) \
    F(uint, width) F(uint, height) F(int, nLabels) F(float, chi) F(float, bandLo) F(float, bandHi) \
    F(float, codeRange) F(float, codePower) F(float, bandLoB) F(float, bandHiB) F(uint, useT) \
    F(float, thresholdA) F(float, belowA) F(float, aboveA) F(float, thresholdB) F(float, belowB) F(float, aboveB) \
    F(uint, x0) F(uint, y0) F(uint, x1) F(uint, y1)

#endif
