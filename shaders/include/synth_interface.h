// Interface of the synthesis shaders (synth_init, synth_upsample, synth_correct, synth_commit,
// synth_lookup, synth_guidance_pack; C++: engine/synthesis/common.h and synthesizer.cpp). See
// interface.h.
#ifndef SYNTH_INTERFACE_H
#define SYNTH_INTERFACE_H
#include "interface.h"

// ---- fixed sizes and cost units (engine/synthesis/common.h explains each) ----
SPT_CONST(int, kAppDims, 4)        // D': appearance vector
SPT_CONST(int, kNbhDims, 8)        // d: PCA dims of the 5×5 neighbourhood
SPT_CONST(int, kNbhTaps, 25)       // 5×5
SPT_CONST(int, kDiffClamp, 8191)   // per-dim neighbourhood difference clamp before squaring
SPT_CONST(uint, kCostCap, (1u << 27) - 1u)  // a correction cost saturates here before the penalties
SPT_CONST(uint, kSaltInit, 1u)     // hash salts: the purpose of each random choice
SPT_CONST(uint, kSaltJitter, 2u)
SPT_CONST(uint, kSaltRandom, 16u)
SPT_CONST(int, kSynthGroup2D, 8)   // 8×8 work groups (upsample, correct, commit, lookup)
SPT_CONST(int, kSynthInitGroup, 64)

// ---- bindings (set 0) ----
// synth_init
SPT_CONST(int, kInitBindingState, 0)    // storage: ivec2 state[]   (written)
SPT_CONST(int, kInitBindingEGuide, 1)   // texel R32: exemplar code | label << 16
SPT_CONST(int, kInitBindingTGuide, 2)   // texel R32: target guidance vec4 bits
// synth_upsample (also the jitter of the coarsest level: src = dst's own state)
SPT_CONST(int, kUpsampleBindingSrc, 0)  // storage: ivec2 (read)
SPT_CONST(int, kUpsampleBindingDst, 1)  // storage: ivec2 (written)
// synth_correct
SPT_CONST(int, kCorrectBindingState, 0)    // texel RG32: state (x, y)
SPT_CONST(int, kCorrectBindingScratch, 1)  // storage: ivec2 (written)
SPT_CONST(int, kCorrectBindingApp, 2)      // texel RG32: appearance, 4 × int16
SPT_CONST(int, kCorrectBindingNbh, 3)      // texel RGBA32: projected neighbourhood, 8 × int16
SPT_CONST(int, kCorrectBindingEGuide, 4)   // texel R32: exemplar code | label << 16
SPT_CONST(int, kCorrectBindingProj, 5)     // texel RGBA32: the level's projection, transposed
SPT_CONST(int, kCorrectBindingTGuide, 6)   // texel RGBA32: target guidance vec4 bits
SPT_CONST(int, kCorrectBindingKCoh, 7)     // texel R32: k-coherence sets, x | y << 16
SPT_CONST(int, kCorrectBindingCount, 8)
SPT_CONST(int, kCorrectSpecCount, 0)       // specialization: k-coherence candidates per source
// synth_commit
SPT_CONST(int, kCommitBindingScratch, 0)  // storage: ivec2 (read)
SPT_CONST(int, kCommitBindingState, 1)    // storage: ivec2 (written for one parity class)
// synth_lookup
SPT_CONST(int, kLookupBindingState, 0)    // storage: ivec2 (finest level)
SPT_CONST(int, kLookupBindingMaps, 1)     // storage: vec4 exemplar maps, all concatenated
SPT_CONST(int, kLookupBindingCoords, 2)   // storage: ivec2 out
SPT_CONST(int, kLookupBindingOutMaps, 3)  // storage: vec4 out
// synth_guidance_pack
SPT_CONST(int, kPackBindingDistance, 0)   // storage: float jump-flood distance (padded window)
SPT_CONST(int, kPackBindingGuidance, 1)   // storage: structure Guidance (padded window)
SPT_CONST(int, kPackBindingPacked, 2)     // storage: vec4 out (core)

// ---- push constants ----
// validLo, validHi: the level's valid region (synthValidRange / Params::validRange): coordinates
// whose whole 5×5 neighbourhood and guidance cross lie inside the exemplar; strict = 1 keeps every
// coordinate there (0: recipes from before, coordinates clamped to the exemplar).
#define SYNTH_INIT_PUSH_FIELDS(F) \
    F(ivec2, origin) F(ivec2, size) F(ivec2, exSize) F(ivec2, validLo) F(ivec2, validHi) \
    F(int, level) F(int, spacing) F(int, block) F(int, candidates) F(uint, seed) F(int, guidanceQ) F(int, lambdaQ) \
    F(int, strict)
#define SYNTH_UPSAMPLE_PUSH_FIELDS(F) \
    F(ivec2, origin) F(ivec2, size) F(ivec2, srcOrigin) F(ivec2, srcSize) F(ivec2, exSize) F(ivec2, validLo) \
    F(ivec2, validHi) F(int, level) F(int, spacing) F(int, upsample) F(uint, seed) F(int, jitterQ) F(int, strict)
// workOrigin, workSize (synth_correct, synth_commit): the part of the level's rectangle (origin,
// size: the buffers' layout) that this sub-pass computes (LevelPlan::work, common.h).
#define SYNTH_CORRECT_PUSH_FIELDS(F) \
    F(ivec2, origin) F(ivec2, size) F(ivec2, exSize) F(ivec2, parity) F(ivec2, validLo) F(ivec2, validHi) \
    F(ivec2, workOrigin) F(ivec2, workSize) F(int, level) F(int, spacing) F(uint, seed) F(int, pass) F(int, strict) \
    F(int, randomSamples) F(int, randomRadius) F(int, guidanceQ) F(int, lambdaQ) F(int, penaltyQ) \
    F(int, kStride) F(int, kPenaltyQ) F(int, coherenceQ) F(int, signQ)
#define SYNTH_COMMIT_PUSH_FIELDS(F) \
    F(ivec2, origin) F(ivec2, size) F(ivec2, parity) F(ivec2, workOrigin) F(ivec2, workSize)
#define SYNTH_LOOKUP_PUSH_FIELDS(F) \
    F(ivec2, origin) F(ivec2, size) F(ivec2, window) F(ivec2, windowSize) F(ivec2, exSize) F(int, nMaps)
#define SYNTH_PACK_PUSH_FIELDS(F) \
    F(uint, width) F(uint, height) F(uint, paddedWidth) F(uint, pad) \
    F(float, spacing) /* 2^k */ F(float, range) F(float, power) F(float, nLabels)

#endif
