#version 460
// Border pre-pass of shaders/pptbf.comp (docs/pptbf-spec.md §5.3): one invocation per (key slot,
// border candidate c, sector fm) of the point-set cache, the four border points of that sector written to
// the border cache (layout in pptbf_border_cache.glsl). Runs after pptbf_cells.comp, only for
// files with a cellular window (ω ≠ 0).
//
// Bindings (set 0): 0 uniforms, 1 tables (as pptbf.comp), 2 point sets (texel, from
// pptbf_cells.comp), 3 PptbfBorders (write).
// Push: invocations [first, first + count) of this dispatch, candidates and sectors per slot.
// c varies fastest, so the lanes of slots with few candidates leave together.
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfPrepassGroupSize, local_size_y = 1, local_size_z = 1) in;

#include "pptbf_inputs.glsl"

layout(set = 0, binding = kBordersBindingPointSets) uniform usamplerBuffer pptbfPointSetsIn;
layout(std430, set = 0, binding = kBordersBindingBorders) writeonly buffer PptbfBorders { float pptbfBorders[]; };

layout(push_constant) uniform BordersPush { PPTBF_BORDERS_PUSH_FIELDS(SPT_FIELD) } pc;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_point_cache.glsl"
#include "pptbf_border_cache.glsl"

void main() {
    int n = int(gl_GlobalInvocationID.x);
    if (n >= pc.count) return;
    n += pc.first;
    int c = n % pc.points, rest = n / pc.points;
    int fm = rest % pc.sectors, slot = rest / pc.sectors;
    int k = borderCandidatePoint(pointSetCandidates(slot), c);
    if (k < 0 || !candidateHasSector(slot, c, fm)) return;
    loadPointSet(slot);
    float alpha0 = pointSectorRotation(k);
    for (int v = -1; v <= 2; ++v) {
        vec2 b = sectorBorder(k, float(fm), v, alpha0);
        int w = borderEntryWord(slot, c, fm, v, pc.points, pc.sectors);
        pptbfBorders[w] = b.x;
        pptbfBorders[w + 1] = b.y;
    }
}
