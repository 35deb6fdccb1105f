#pragma once
// The infinite plane: a world window and the per-block constants that keep f32 precision
// bounded far from the origin while reproducing REF bit-for-bit in block (0, 0).
//
// World units = pixels of REF's 400×400 frame. Output pixel (i, j) of a Window (j = 0 at the
// bottom, y up) sits at world X = ox + i·scale, Y = oy + j·scale. The world is cut into blocks of
// kBlockSize world units; per pixel (f32, same ops in C++ and GLSL):
//   Xr = oxl + f32(i)·f32(scale);  db = floor(Xr / B);  Xl = Xr − db·B (exact);  column = db
// and everything that depends on the block index bx = bx0 + db is a host-computed constant
// (double, reduced modulo the period of the hash), one entry per column block and per row block:
//   - noise offsets NX[o] = (Ft·zoom·s_o·(bx·B/400)) mod 1024 for the 4 turbulence octaves
//     (the value noise is 1024-periodic in its lattice), NY[o] likewise with by;
//   - model offsets: column part MXc = ((bx·B/400)·c / rescalex · zoom) mod Px,
//     MYc = ((−(bx·B/400))·s · zoom) mod Py; row part MXr = ((by·B/400)·s / rescalex · zoom) mod Px,
//     MYr = ((by·B/400)·c · zoom) mod Py, with c, s the f32 cos(−α), sin(−α).
//   The point process is periodic with Px = 1024 model cells in x and Py = 1024 in y (3072 for
//   tiling id 5 whose row shift is trunc(Y) mod 3), see modelPeriodY().
// For block (0, 0) every offset is exactly 0.
#include <cstdint>
#include <vector>

#include "engine/pptbf/params.h"

namespace spt::pptbf {

inline constexpr int kBlockSize = 1024;    // B, world units per block
inline constexpr float kRefImageSize = 400.0f;  // REF's image width: u = X/400, zoom = 400/R
inline constexpr int kBlockFloats = 8;     // floats per table entry (two vec4 in std430)

struct Window {
    double ox = 0.0, oy = 0.0;  // world position of pixel (0, 0) (bottom-left)
    double scale = 1.0;         // world units per output pixel (> 0)
    int width = 400, height = 400;
};

// Period of the point process in model cells (§ plane design; verified in the tests).
inline constexpr int kModelPeriodX = 1024;
int modelPeriodY(const Params& params);  // 3072 for tiling id 5, else 1024

// One entry of a block table (kBlockFloats floats):
//   [0..3] noise offsets for octaves s = 0.5, 1, 2, 4;  [4] model x offset;  [5] model y offset.
struct BlockEntry {
    float noise[4];
    float modelX, modelY;
    float pad[2];
};
static_assert(sizeof(BlockEntry) == kBlockFloats * sizeof(float));

struct PlaneBlocks {
    int32_t bx0 = 0, by0 = 0;    // floor(ox / B), floor(oy / B)
    float oxl = 0.0f, oyl = 0.0f;  // f32(ox − bx0·B), f32(oy − by0·B), in [0, B)
    float scale = 1.0f;          // f32(window scale)
    float periodX = 1024.0f, periodY = 1024.0f;  // Px, Py (for the in-shader sum reduction)
    std::vector<BlockEntry> columns;  // columns[db]: block bx0 + db (noise = NX, model = MXc, MYc)
    std::vector<BlockEntry> rows;     // rows[db]:    block by0 + db (noise = NY, model = MXr, MYr)
};

// Throws std::invalid_argument for a non-positive/non-finite scale or size, or a window too far
// from the origin (|ox|, |oy| beyond 2^52 world units).
PlaneBlocks makePlaneBlocks(const Params& params, const Window& window);

// Block-local coordinate of pixel index i along one axis (exactly the shader's f32 ops).
struct LocalCoord {
    float local;  // Xl in [0, B)
    int block;    // db: index into the table
};
LocalCoord localCoord(float originLocal, float scale, int i);

}  // namespace spt::pptbf
