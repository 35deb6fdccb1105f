#pragma once
// C++ mirrors of the blocks of shaders/pptbf.comp (binding table at the top of that file).
#include <cstddef>
#include <cstdint>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"

namespace spt::pptbf::gpu {

inline constexpr uint32_t kBindingUniforms = 0;  // uniform, std140: Uniforms
inline constexpr uint32_t kBindingTables = 1;    // uniform texel buffer (R32_UINT words): Tables
inline constexpr uint32_t kBindingBlocks = 2;    // uniform texel buffer: BlockEntry[] (columns, then rows)
inline constexpr uint32_t kBindingField = 3;     // storage: float[width·height]
inline constexpr uint32_t kBindingLabel = 4;     // storage: float[width·height]
inline constexpr uint32_t kBindingCellRects = 5; // uniform texel buffer: CellRect[] (point_cache.h), per block
inline constexpr uint32_t kBindingPointSets = 6; // uniform texel buffer: float slots (point_cache.h)
inline constexpr uint32_t kBindingBorders = 7;   // uniform texel buffer: border points (point_cache.h)
inline constexpr uint32_t kWorkgroupSize = 8;    // 8×8

// binding 0 (std140; only 4-byte scalars, so the offsets are 4·index).
struct Uniforms {
    int32_t tiling, base; float psub; int32_t D;
    int32_t Nx, nrelax; float randx, randy;
    float jitter, zoom, cosA, sinA;
    float rescalex, A0, Gt, Ft;
    int32_t shape; float footprint, expFoot, dalpha;
    float larp, wnorm, wsmooth, wblend;
    float sigwcell, expSig; int32_t mixture; float fnorm;
    float correl, pow2aniso; int32_t jmin, jmax;
    float sigcos, sigcosvar; int32_t freq; float cosPhase;
    float sinPhase, thickExp, curvature, orientation;
    int32_t negativeKeys;  // 0 = NegativeKeys::Periodic, 1 = NegativeKeys::Reference
    int32_t pad[3];
};
static_assert(sizeof(Uniforms) == 176);
static_assert(offsetof(Uniforms, jitter) == 32);
static_assert(offsetof(Uniforms, shape) == 64);
static_assert(offsetof(Uniforms, sigwcell) == 96);
static_assert(offsetof(Uniforms, sigcos) == 128);
static_assert(offsetof(Uniforms, orientation) == 156);
static_assert(offsetof(Uniforms, negativeKeys) == 160);

// binding 1 (std430).
struct Tables {
    int32_t perm[1024];
    float noise[1024];
    float apavSX[81], apavSY[81], apavDX0[81], apavDY0[81];  // [q·9 + k]
};
static_assert(offsetof(Tables, noise) == 4096);
static_assert(offsetof(Tables, apavSX) == 8192);
static_assert(offsetof(Tables, apavDY0) == 8192 + 3 * 324);
static_assert(sizeof(Tables) == 8192 + 4 * 324);

// binding 2: plane.h BlockEntry (2 vec4) per column block, then per row block.
static_assert(sizeof(BlockEntry) == 32);

// Push constants (≤ 128 bytes).
struct Push {
    int32_t width, height;  // whole window
    int32_t tileX, tileY;   // offset of this dispatch in the window
    int32_t tileW, tileH;   // size of this dispatch
    float oxl, oyl, scale;  // PlaneBlocks
    int32_t rowBase;        // = PlaneBlocks::columns.size()
    float periodX, periodY;
    int32_t useCache;       // 1: the point-set cache holds this window's keys
    int32_t borderPoints;   // border cache: points per slot (0: none)
    int32_t borderSectors;  // border cache: sectors per point
    int32_t fixupChunk;     // pixels of the miss list per fix-up dispatch (tileX: the chunk)
    int32_t fromList;       // 1: a fix-up dispatch (the pixels of the list's chunk tileX)
};
static_assert(sizeof(Push) == 68);
static_assert(offsetof(Push, oxl) == 24);
static_assert(offsetof(Push, rowBase) == 36);
static_assert(offsetof(Push, periodY) == 44);

// Push constants of shaders/pptbf_cells.comp: one chunk of one block's rectangle of keys.
struct CellsPush {
    int32_t ix0, iy0, w, h;  // the rectangle (point_cache.h CellRect)
    int32_t base;            // its first slot
    int32_t subdivision;     // S
    int32_t first, count;    // keys [first, first + count) of the rectangle
};
static_assert(sizeof(CellsPush) == 32);

// Push constants of shaders/pptbf_borders.comp: invocations [first, first + count) over
// (slot, k, fm), k fastest.
struct BordersPush {
    int32_t first, count;
    int32_t points, sectors;  // per slot, per point
};
static_assert(sizeof(BordersPush) == 16);

// The same per-file constants as the C++ reference (computed once on the host, so the GPU does
// not depend on its own cos/sin/exp/pow for them).
Uniforms makeUniforms(const Params& params, NegativeKeys negativeKeys = NegativeKeys::Periodic);
Tables makeTables();
// Push constants for a dispatch of the tile (tileX, tileY, tileW, tileH) of `window`.
Push makePush(const PlaneBlocks& blocks, const Window& window, int tileX, int tileY, int tileW, int tileH);

}  // namespace spt::pptbf::gpu
