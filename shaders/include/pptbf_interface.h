// Interface of shaders/pptbf.comp, pptbf_cells.comp and pptbf_borders.comp (C++:
// engine/pptbf/gpu_layout.h). See interface.h.
#ifndef PPTBF_INTERFACE_H
#define PPTBF_INTERFACE_H
#include "interface.h"

// ---- the plane (engine/pptbf/plane.h) and the point-set cache (engine/pptbf/point_cache.h) ----
SPT_CONST(int, kPlaneBlockSize, 1024)        // B: world units per block of the block table
SPT_CONST(int, kMaxPointSetPoints, 40)       // points of a P set (PPTBF_MAX_POINTS)
SPT_CONST(int, kBorderCandidates, 8)         // border-cache candidate points per key
SPT_CONST(uint, kPointSlotHeader, 4u + 2u * 8u)  // pN, candidate bits, sector masks
SPT_CONST(uint, kPointSlotFloats, 4u + 2u * 8u + 6u * 40u)  // a slot of the point-set cache
SPT_CONST(int, kPptbfWorkgroupSize, 8)       // pptbf.comp: 8×8 work groups
SPT_CONST(int, kPptbfListGroupSize, 64)      // pptbf.comp fix-up dispatches: 64 pixels per group
SPT_CONST(int, kPptbfPrepassGroupSize, 64)   // pptbf_cells.comp, pptbf_borders.comp
// Miss list (binding 8): count + 3 pad words, then one VkDispatchIndirectCommand per fix-up chunk
// (no fix-up dispatch computes more pixels than a tile), then the pixel indices.
SPT_CONST(int, kFixupChunks, 256)
SPT_CONST(int, kMissHeaderWords, 4 + 3 * 256)

// ---- pptbf.comp bindings (set 0) ----
SPT_CONST(int, kPptbfBindingUniforms, 0)   // uniform (std140): PPTBF_UNIFORM_FIELDS
SPT_CONST(int, kPptbfBindingTables, 1)     // texel (R32_UINT): P[1024], RND[1024], APAVEMENT [4][81]
SPT_CONST(int, kPptbfBindingBlocks, 2)     // texel: block table (plane.h BlockEntry, 8 words), columns then rows
SPT_CONST(int, kPptbfBindingField, 3)      // storage: float vv[width·height], i + j·width, j = 0 bottom
SPT_CONST(int, kPptbfBindingLabel, 4)      // storage: float ℓ[width·height]
SPT_CONST(int, kPptbfBindingCellRects, 5)  // texel: CellRect (8 words) per block
SPT_CONST(int, kPptbfBindingPointSets, 6)  // texel: point-set cache slots (kPointSlotFloats each)
SPT_CONST(int, kPptbfBindingBorders, 7)    // texel: border cache
SPT_CONST(int, kPptbfBindingMisses, 8)     // storage: the miss list
SPT_CONST(int, kPptbfBindingCount, 9)
// pptbf_cells.comp: 0 uniforms, 1 tables (as above), 2 point sets (storage, written).
SPT_CONST(int, kCellsBindingPointSets, 2)
// pptbf_borders.comp: 0 uniforms, 1 tables, 2 point sets (texel), 3 borders (storage, written).
SPT_CONST(int, kBordersBindingPointSets, 2)
SPT_CONST(int, kBordersBindingBorders, 3)

// ---- pptbf.comp specialization constant ids (PptbfPass::Impl::Variant) ----
SPT_CONST(int, kSpecCacheOnly, 0)    // bool: cache misses go to the list
SPT_CONST(int, kSpecCellular, 1)     // bool: the file has a cellular window (ω ≠ 0)
SPT_CONST(int, kSpecMixture, 2)      // int: feature mixture, −1 = from the uniforms
SPT_CONST(int, kSpecShape, 3)        // int: window shape, −1 = from the uniforms
SPT_CONST(int, kSpecL2, 4)           // bool: window and feature norms both 2
SPT_CONST(int, kSpecFreq, 5)         // int: −1 from the uniforms, 0 frequency 0, 1 not 0
SPT_CONST(int, kSpecBorderCache, 6)  // bool: with kCacheOnly, the border cache is filled
SPT_CONST(int, kSpecInPlace, 7)      // bool: no cache is read

// ---- pptbf_batch.comp: N (parameter set, window) pairs in one dispatch per variant bucket ----
// Bindings: kPptbfBindingUniforms (storage, PptbfUniformsT[] one per parameter set),
// kPptbfBindingTables, kPptbfBindingBlocks (all windows' block tables, concatenated),
// kPptbfBindingField / kPptbfBindingLabel (one slice per window), and:
SPT_CONST(int, kBatchBindingInstances, 5)  // storage: PPTBF_BATCH_INSTANCE_FIELDS per window
SPT_CONST(int, kBatchBindingCount, 6)
// One window of a batch: its plane constants (plane.h PlaneBlocks), block-table entries, the
// parameter set it uses and where its pixels go.
#define PPTBF_BATCH_INSTANCE_FIELDS(F) \
    F(int, width) F(int, height) \
    F(float, oxl) F(float, oyl) F(float, scale) \
    F(int, columns)     /* first column entry of its block table */ \
    F(int, rows)        /* first row entry */ \
    F(float, periodX) F(float, periodY) \
    F(int, params)      /* index of its parameter set */ \
    F(uint, offset)     /* first pixel of its slice in the field and label buffers */ \
    F(int, pad)
// Push constants: one tile of every window of a bucket (instances first .. first + groups z).
#define PPTBF_BATCH_PUSH_FIELDS(F) \
    F(int, tileX) F(int, tileY) F(int, tileW) F(int, tileH) F(int, first)

// ---- pptbf_stats.comp: REF's normalization and percentile (spec §7.2) of a window, on the
// device (engine/pptbf/threshold_stats_pass.h; host mirror: normalize.h computeThresholdStats and
// structure::rawThreshold). Requests: a slice of a field buffer and up to kStatsThresholds
// foreground fractions each. Five phases (push `phase`); the sequential ones run in chunks of
// kStatsChunk values per dispatch (push `chunk`), because llvmpipe stops a loop nest after 65535
// iterations.
SPT_CONST(int, kStatsBins, 100)
SPT_CONST(int, kStatsGroupSize, 256)
SPT_CONST(int, kStatsLanes, 64)            // phases 1, 3, 4: one lane per request / bin / threshold
SPT_CONST(int, kStatsThresholds, 4)
SPT_CONST(uint, kStatsChunk, 32768u)
SPT_CONST(int, kStatsPhaseMax, 0)          // per request: fmax (parallel), bins cleared
SPT_CONST(int, kStatsPhaseSum, 1)          // per request, chunk by chunk: the ×255 sum, min, max, count
SPT_CONST(int, kStatsPhaseHistogram, 2)    // per request: avg, the 100 bin counts (parallel)
SPT_CONST(int, kStatsPhaseBins, 3)         // per (request, bin), chunk by chunk: the f32 accumulators
SPT_CONST(int, kStatsPhasePercentile, 4)   // per (request, threshold): rangea and the raw threshold
SPT_CONST(int, kStatsBindingField, 0)      // storage: float[] (the slices)
SPT_CONST(int, kStatsBindingRequests, 1)   // storage: PPTBF_STATS_REQUEST_FIELDS per request
SPT_CONST(int, kStatsBindingOut, 2)        // storage: PPTBF_STATS_FIELDS per (request, threshold)
SPT_CONST(int, kStatsBindingState, 3)      // storage: PPTBF_STATS_STATE_FIELDS per request
SPT_CONST(int, kStatsBindingBins, 4)       // storage: uint counts, float accumulators [request][bin]
SPT_CONST(int, kStatsBindingCount, 5)
#define PPTBF_STATS_REQUEST_FIELDS(F) \
    F(uint, offset)    /* first value of the slice */ \
    F(uint, count)     /* values in the slice (REF's W·H) */ \
    F(int, thresholds) /* foreground fractions used, 1..kStatsThresholds */ \
    F(int, exact)      /* PercentileMode: 0 Reference, 1 Exact */ \
    F(float, t0) F(float, t1) F(float, t2) F(float, t3)
#define PPTBF_STATS_STATE_FIELDS(F) \
    F(float, fmax) F(float, sum) F(float, min) F(float, max) F(int, count) F(float, avg) F(int, pad0) F(int, pad1)
#define PPTBF_STATS_FIELDS(F) \
    F(float, fmax) F(float, min) F(float, avg) F(float, max) \
    F(float, rangea)     /* threshold on the remapped value */ \
    F(int, validCount) \
    F(float, raw)        /* T: binary = field > T (structure::rawThreshold) */ \
    F(float, pad)
#define PPTBF_STATS_PUSH_FIELDS(F) F(int, phase) F(int, requests) F(uint, chunk) F(int, pad)
// threshold_batch.comp: binary slices, field > T of each (request, threshold).
SPT_CONST(int, kThresholdBatchBindingField, 0)   // storage: float[] slices
SPT_CONST(int, kThresholdBatchBindingStats, 1)   // storage: the stats above
SPT_CONST(int, kThresholdBatchBindingBinary, 2)  // storage: uint[] one slice per (request, threshold)
#define PPTBF_THRESHOLD_BATCH_PUSH_FIELDS(F) \
    F(uint, fieldOffset) F(uint, count) F(uint, statsIndex) F(uint, binaryOffset)

// binding 0: the per-file constants (host → uniform conversions, spec §1.2; gpu::makeUniforms).
// Only 4-byte scalars: std140 offsets are 4·index.
#define PPTBF_UNIFORM_FIELDS(F) \
    F(int, tiling) F(int, base) F(float, psub) F(int, D) \
    F(int, Nx) F(int, nrelax) F(float, randx) F(float, randy) \
    F(float, jitter) F(float, zoom) F(float, cosA) F(float, sinA) \
    F(float, rescalex) F(float, A0) F(float, Gt) F(float, Ft) \
    F(int, shape) F(float, footprint) F(float, expFoot) F(float, dalpha) \
    F(float, larp) F(float, wnorm) F(float, wsmooth) F(float, wblend) \
    F(float, sigwcell) F(float, expSig) F(int, mixture) F(float, fnorm) \
    F(float, correl) F(float, pow2aniso) F(int, jmin) F(int, jmax) \
    F(float, sigcos) F(float, sigcosvar) F(int, freq) F(float, cosPhase) \
    F(float, sinPhase) F(float, thickExp) F(float, curvature) F(float, orientation) \
    F(int, negativeKeys) F(float, seedJitter) F(int, pad1) F(int, pad2)

// pptbf.comp push constants: a dispatch covers pixels (tileX, tileY) + gid of the window, or
// (fromList) chunk tileX of the miss list.
#define PPTBF_PUSH_FIELDS(F) \
    F(int, width) F(int, height)      /* whole window, output pixels */ \
    F(int, tileX) F(int, tileY)       /* offset of this dispatch in the window */ \
    F(int, tileW) F(int, tileH)       /* size of this dispatch (pixels outside are skipped) */ \
    F(float, oxl) F(float, oyl)       /* plane.h: f32(ox − bx0·B), f32(oy − by0·B) */ \
    F(float, scale)                   /* f32(window scale) */ \
    F(int, rowBase)                   /* first row entry of the block table (= columns) */ \
    F(float, periodX) F(float, periodY) \
    F(int, useCache)                  /* 1: the point-set cache holds this window's keys */ \
    F(int, borderPoints)              /* border cache: points per slot (0: none) */ \
    F(int, borderSectors)             /* border cache: sectors per point */ \
    F(int, fixupChunk)                /* miss-list pixels per fix-up dispatch (multiple of 64) */ \
    F(int, fromList)                  /* 1: a fix-up dispatch */

// pptbf_cells.comp push constants: keys [first, first + count) of one block's rectangle.
#define PPTBF_CELLS_PUSH_FIELDS(F) \
    F(ivec4, rect)  /* ix0, iy0, w, h (point_cache.h CellRect) */ \
    F(int, base)    /* first slot of the rectangle */ \
    F(int, S)       /* pavementSubdivision() */ \
    F(int, first) F(int, count)

// pptbf_borders.comp push constants: invocations [first, first + count) over (slot, k, fm).
#define PPTBF_BORDERS_PUSH_FIELDS(F) \
    F(int, first) F(int, count) \
    F(int, points)   /* borderPoints: cached points per slot */ \
    F(int, sectors)  /* borderSectors: cached sectors per point */


// ---- pptbf_side.comp: one side of the PPTBF of a pair (A, B) at a per-pixel t, run by that
// side's PptbfPass (transition_pass.h). The bindings of pptbf.comp (kPptbfBindingUniforms becomes
// storage, PptbfUniformsT[2]: A's and B's sets; kPptbfBindingBorders unused), and:
SPT_CONST(int, kSideBindingT, 9)             // storage: float t[width·height] (read)
SPT_CONST(int, kSideBindingSides, 10)        // storage: PPTBF_TRANSITION_SIDE_FIELDS[2]
SPT_CONST(int, kSideBindingGeometryOut, 11)  // storage: uint[kSideGeomWords · band pixels]
SPT_CONST(int, kSideBindingGeometryIn, 12)   // texel: the same buffer
SPT_CONST(int, kSpecSideStage, 8)            // int: which stage the variant runs
SPT_CONST(int, kSpecPrepassSide, 0)          // pptbf_side_cells/borders.comp: int, the side (0 = A, 1 = B)
SPT_CONST(int, kSideCellsBindingSides, 3)    // pptbf_side_cells.comp: storage, the sides (after pptbf_cells' 0–2)
SPT_CONST(int, kSideBordersBindingSides, 4)  // pptbf_side_borders.comp: the same (after pptbf_borders' 0–3)
SPT_CONST(int, kSideStageGeometry, 0)        // side A: its geometry into the geometry buffer
SPT_CONST(int, kSideStageValue, 1)           // side B: its value at t
SPT_CONST(int, kSideStageBlend, 2)           // side A: its value from its geometry, blended with B's
// Words of a band pixel in the geometry buffer (each at word · band pixels + pixel).
SPT_CONST(int, kSideGeomNpp, 0)       // A's neighbour count
SPT_CONST(int, kSideGeomLabel, 1)     // A's ℓ
SPT_CONST(int, kSideGeomCv, 2)        // A's cellular value
SPT_CONST(int, kSideGeomD0A, 3)       // A's nearest ordered distance D_0
SPT_CONST(int, kSideGeomD0B, 4)       // B's D_0
SPT_CONST(int, kSideGeomValueB, 5)    // B's value at t
SPT_CONST(int, kSideGeomLabelB, 6)    // B's ℓ
SPT_CONST(int, kSideGeomRanks, 8)     // A's ranked points, 4 indices (8 bits) per word, 5 words
SPT_CONST(int, kSideGeomKernels, 13)  // their kernel counts J, 4 per word, 5 words
SPT_CONST(int, kSideGeomRadii, 18)    // their window radii, 18 words
SPT_CONST(int, kSideGeomWords, 36)

// ---- pptbf_transition.comp: the pair's output, per pixel: the plain render of A (B) where t is
// exactly 0 (1), else the blend stage's (engine/pptbf/transition_pass.h).
SPT_CONST(int, kTransitionBindingT, 0)           // storage: float t[width·height] (read)
SPT_CONST(int, kTransitionBindingPlainField, 1)  // storage: float[2·width·height], A's then B's plain field
SPT_CONST(int, kTransitionBindingPlainLabel, 2)  // storage: the same for ℓ
SPT_CONST(int, kTransitionBindingBandField, 3)   // storage: the blend stage's field (side A's PptbfPass)
SPT_CONST(int, kTransitionBindingBandLabel, 4)   // storage: its ℓ
SPT_CONST(int, kTransitionBindingField, 5)       // storage: the output field
SPT_CONST(int, kTransitionBindingLabel, 6)       // storage: the output ℓ
SPT_CONST(int, kTransitionBindingCount, 7)
// One side's parameters behind derived constants and its side of the blend; in sides[0], the
// band's layout and whether the pixels at t = 0 or 1 are interpolated too (tests).
#define PPTBF_TRANSITION_SIDE_FIELDS(F) \
    F(float, aniso)                   /* η (p18): pow2aniso = 2^η */ \
    F(float, phase)                   /* φ0 in radians: cosPhase, sinPhase */ \
    F(float, thickness)               /* τ (p25): thickExp = 1/(τ + 1e−4) */ \
    F(float, blendThreshold) F(float, blendBelow) F(float, blendAbove)  /* its side of transition_blend.glsl */ \
    F(int, everywhere)                /* 1: interpolate where t is 0 or 1 too */ \
    F(int, bandRow0)                  /* first row of the band the geometry buffer holds */ \
    F(int, bandPixels)                /* its pixels (width · rows) */ \
    F(float, uniformT)                /* the band's one t (−1: t varies): the pre-passes' t */ \
    F(int, pad1) F(int, pad2)
#define PPTBF_TRANSITION_PUSH_FIELDS(F) \
    F(int, pixels) F(int, first) F(int, count)  /* the window's pixels; this dispatch's */ \
    F(int, everywhere)                /* 1: the blend stage's everywhere (tests) */

#endif
