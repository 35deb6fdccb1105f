#pragma once
// The C++ side of shaders/pptbf*.comp: shaders/include/pptbf_interface.h (the same file the
// shaders include) gives the bindings, constants and field lists; the structs here are made from
// those lists, with their std140/std430 offsets checked.
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"

namespace spt::pptbf::gpu {

using uint = uint32_t;
using ivec4 = glm::ivec4;
#include "shaders/include/pptbf_interface.h"  // bindings, constants, block field lists

// Binding kPptbfBindingUniforms (std140; only 4-byte scalars, so the offsets are 4·index).
struct Uniforms {
    PPTBF_UNIFORM_FIELDS(SPT_FIELD)
};
static_assert(sizeof(int) == 4 && sizeof(float) == 4);
static_assert(sizeof(Uniforms) == 176);
static_assert(offsetof(Uniforms, jitter) == 32);
static_assert(offsetof(Uniforms, shape) == 64);
static_assert(offsetof(Uniforms, sigwcell) == 96);
static_assert(offsetof(Uniforms, sigcos) == 128);
static_assert(offsetof(Uniforms, orientation) == 156);
static_assert(offsetof(Uniforms, negativeKeys) == 160);

// Binding kPptbfBindingTables (read as R32_UINT words).
struct Tables {
    int32_t perm[1024];
    float noise[1024];
    float apavSX[81], apavSY[81], apavDX0[81], apavDY0[81];  // [q·9 + k]
};
static_assert(offsetof(Tables, noise) == 4096);
static_assert(offsetof(Tables, apavSX) == 8192);
static_assert(offsetof(Tables, apavDY0) == 8192 + 3 * 324);
static_assert(sizeof(Tables) == 8192 + 4 * 324);

// Binding kPptbfBindingBlocks: plane.h BlockEntry (2 vec4) per column block, then per row block.
static_assert(sizeof(BlockEntry) == 32);
static_assert(kPlaneBlockSize == kBlockSize);

// Push constants (≤ 128 bytes).
struct Push {
    PPTBF_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(Push) == 68);
static_assert(offsetof(Push, oxl) == 24);
static_assert(offsetof(Push, rowBase) == 36);
static_assert(offsetof(Push, periodY) == 44);
static_assert(offsetof(Push, fromList) == 64);

struct CellsPush {
    PPTBF_CELLS_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(CellsPush) == 32 && offsetof(CellsPush, base) == 16);

struct BordersPush {
    PPTBF_BORDERS_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(BordersPush) == 16);

// The same per-file constants as the C++ reference (computed once on the host, so the GPU does
// not depend on its own cos/sin/exp/pow for them).
Uniforms makeUniforms(const Params& params, NegativeKeys negativeKeys = NegativeKeys::Periodic);
Tables makeTables();
// Push constants for a dispatch of the tile (tileX, tileY, tileW, tileH) of `window`.
Push makePush(const PlaneBlocks& blocks, const Window& window, int tileX, int tileY, int tileW, int tileH);

}  // namespace spt::pptbf::gpu
