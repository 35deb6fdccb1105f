#version 460
// Point-set pre-pass of a transition side (shaders/pptbf_side.comp) whose band has one t
// (sides[0].uniformT ≥ 0: `spt render --t`, `spt morph`): as pptbf_cells.comp, but the slot keeps
// the raw points (jitter 1, which the side stages jitter per pixel) while the border candidates
// are those of the points at the side's uniforms at t (transitionUniforms: the interpolated
// jitter, λ and norms; the draws at the side's own jitter), so that pptbf_side_borders.comp can
// cache the borders the stages would march.
//
// Bindings (set 0): 0 the pair's uniforms (gpu::Uniforms[2], storage), 1 tables, 2 point sets
// (write), kSideCellsBindingSides the sides. Specialization: kSpecPrepassSide. Push: as pptbf_cells.comp.
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfPrepassGroupSize, local_size_y = 1, local_size_z = 1) in;

#define PPTBF_BATCH
#define PPTBF_SEED_POSITIONS
#include "pptbf_inputs.glsl"

struct TransitionSide { PPTBF_TRANSITION_SIDE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kSideCellsBindingSides) readonly buffer Sides { TransitionSide sides[2]; };
layout(std430, set = 0, binding = kCellsBindingPointSets) buffer PptbfPointSets { float pptbfPointSets[]; };
layout(push_constant) uniform CellsPush { PPTBF_CELLS_PUSH_FIELDS(SPT_FIELD) } pc;
layout(constant_id = kSpecPrepassSide) const int kSide = 0;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#define PPTBF_POINT_SETS_WRITER
#include "pptbf_point_cache.glsl"
#define PPTBF_TRANSITION_SIDES
#include "pptbf_transition_uniforms.glsl"

void main() {
    int n = int(gl_GlobalInvocationID.x);
    if (n >= pc.count) return;
    n += pc.first;
    u = transitionSideUniforms(kSide, sides[0].uniformT);
    float jitter = u.jitter;
    u.jitter = 1.0;
    ivec4 key = keyOfSlot(n, pc.rect, pc.S);
    distributeKey(key);
    storePoints(pc.base + n);
    u.jitter = jitter;
    jitterPointSet();
    storeCandidates(pc.base + n, key);
}
