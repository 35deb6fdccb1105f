#version 460
// Border pre-pass of a transition side whose band has one t (after pptbf_side_cells.comp): as
// pptbf_borders.comp, the four border points of (key slot, candidate, sector), at the side's
// uniforms at t (transitionUniforms), the slot's raw points jittered as the side stages jitter
// them (jitterPointSet), so that a stage reads the same bits it would march.
//
// Bindings (set 0): 0 the pair's uniforms (storage), 1 tables, 2 point sets (texel), 3 borders
// (write), kSideBordersBindingSides the sides. Specialization: kSpecPrepassSide. Push: as pptbf_borders.comp.
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfPrepassGroupSize, local_size_y = 1, local_size_z = 1) in;

#define PPTBF_BATCH
#define PPTBF_SEED_POSITIONS
#include "pptbf_inputs.glsl"

struct TransitionSide { PPTBF_TRANSITION_SIDE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kSideBordersBindingSides) readonly buffer Sides { TransitionSide sides[2]; };
layout(set = 0, binding = kBordersBindingPointSets) uniform usamplerBuffer pptbfPointSetsIn;
layout(std430, set = 0, binding = kBordersBindingBorders) writeonly buffer PptbfBorders { float pptbfBorders[]; };
layout(push_constant) uniform BordersPush { PPTBF_BORDERS_PUSH_FIELDS(SPT_FIELD) } pc;
layout(constant_id = kSpecPrepassSide) const int kSide = 0;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_point_cache.glsl"
#include "pptbf_border_cache.glsl"
#define PPTBF_TRANSITION_SIDES
#include "pptbf_transition_uniforms.glsl"

void main() {
    int n = int(gl_GlobalInvocationID.x);
    if (n >= pc.count) return;
    n += pc.first;
    int c = n % pc.points, rest = n / pc.points;
    int fm = rest % pc.sectors, slot = rest / pc.sectors;
    int k = borderCandidatePoint(pointSetCandidates(slot), c);
    if (k < 0 || !candidateHasSector(slot, c, fm)) return;
    u = transitionSideUniforms(kSide, sides[0].uniformT);
    loadPointSet(slot);
    jitterPointSet();
    float alpha0 = pointSectorRotation(k);
    for (int v = -1; v <= 2; ++v) {
        vec2 p = sectorBorder(k, float(fm), v, alpha0);
        int w = borderEntryWord(slot, c, fm, v, pc.points, pc.sectors);
        pptbfBorders[w] = p.x;
        pptbfBorders[w + 1] = p.y;
    }
}
