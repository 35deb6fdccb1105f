#version 460
// Point-set pre-pass of shaders/pptbf.comp: one invocation per tessellation key of a block's
// rectangle, distributeKey (docs/pptbf-spec.md §4.1–4.8, relaxation included) written to its slot,
// with the points that are candidates for the border cache (pptbf_point_cache.glsl).
// Keys and slots: pptbf_point_cache.glsl; rectangles: engine/pptbf/point_cache.h.
//
// Bindings (set 0): 0 uniforms, 1 tables (as pptbf.comp), 2 PptbfPointSets (write).
// Push: the rectangle (ix0, iy0, w, h), its first slot, the subdivision S, and the range of
// keys [first, first + count) of this dispatch (dispatches are chunked).
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfPrepassGroupSize, local_size_y = 1, local_size_z = 1) in;

#include "pptbf_inputs.glsl"

layout(std430, set = 0, binding = kCellsBindingPointSets) buffer PptbfPointSets { float pptbfPointSets[]; };

layout(push_constant) uniform CellsPush { PPTBF_CELLS_PUSH_FIELDS(SPT_FIELD) } pc;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#define PPTBF_POINT_SETS_WRITER
#include "pptbf_point_cache.glsl"

void main() {
    int n = int(gl_GlobalInvocationID.x);
    if (n >= pc.count) return;
    n += pc.first;
    ivec4 key = keyOfSlot(n, pc.rect, pc.S);
    distributeKey(key);
    storePointSet(pc.base + n, key);
}
