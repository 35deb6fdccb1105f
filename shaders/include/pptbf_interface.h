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
    F(int, negativeKeys) F(int, pad0) F(int, pad1) F(int, pad2)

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

#endif
