#pragma once
// Plan of the per-key point-set cache of PptbfPass (shaders/pptbf_cells.comp fills it,
// shaders/pptbf.comp reads it; layout in shaders/include/pptbf_point_cache.glsl).
//
// distribute() depends only on the tessellation key (cell ix, iy and sub-square qx, qy), so
// its P set is computed once per key instead of once per pixel. Model coordinates are
// continuous inside a plane block (plane.h) but jump between blocks, so each block of the window
// gets its own rectangle of cells: the host bounds the block's model coordinates (the
// turbulence displacement is at most |A0|·(1 + |Gt| + |Gt|² + |Gt|³)·max|RND|), adds a margin,
// and numbers the keys of the rectangle. A pixel whose key still falls outside (it cannot, up to
// f32 rounding far beyond the margin) computes distribute() itself: the cache never changes a
// pixel, it only saves work.
#include <cstdint>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/plane.h"

namespace spt::pptbf {

// Sizes shared with the shaders (shaders/include/pptbf_interface.h).
using gpu::kBorderCandidates;
using gpu::kMaxPointSetPoints;
using gpu::kPointSlotFloats;

// One block's rectangle (two ivec4 in the shader): cells [ix0, ix0 + w) × [iy0, iy0 + h),
// keys numbered from slot `base`, S² keys per cell.
struct CellRect {
    int32_t ix0 = 0, iy0 = 0, w = 0, h = 0;
    int32_t base = 0, pad[3] = {0, 0, 0};
};
static_assert(sizeof(CellRect) == 32);

struct PointCachePlan {
    std::vector<CellRect> rects;  // one per block, index column + row · columns
    int subdivision = 1;          // S: sub-squares per cell side (pavementSubdivision)
    int64_t slots = 0;            // keys in all rectangles
};

// Sub-squares per cell side that the base tessellation branches on (GLSL pavementSubdivision).
int pavementSubdivision(const gpu::Uniforms& u);

// Rectangles for the rows [rowBegin, rowEnd) of `window` (other blocks get empty rectangles).
PointCachePlan planPointCache(const gpu::Uniforms& u, const PlaneBlocks& blocks, const Window& window,
                              int rowBegin, int rowEnd);

}  // namespace spt::pptbf
