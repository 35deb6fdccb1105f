#version 460
// Many PPTBF windows in one dispatch (engine/pptbf/pptbf_batch.h): work group z is the window
// (instance pc.first + z), each with its own parameter set, plane constants, block table and
// output slice. The same math as pptbf.comp (shaders/include/pptbf_*.glsl), in place (no
// per-key caches: a batch is many small windows), specialized to one bucket's switches
// (PptbfBatch groups the windows by the specialization their files take), so every window gives
// the pixels pptbf.comp gives it alone (tested).
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kPptbfWorkgroupSize, local_size_y = kPptbfWorkgroupSize, local_size_z = 1) in;

#define PPTBF_BATCH
#define PPTBF_CELLULAR kCellular
#define PPTBF_MIXTURE (kMixture >= 0 ? kMixture : u.mixture)
#define PPTBF_SHAPE (kShape >= 0 ? kShape : u.shape)
#define PPTBF_WNORM (kL2 ? 2.0 : u.wnorm)
#define PPTBF_FNORM (kL2 ? 2.0 : u.fnorm)
#define PPTBF_FREQ_NONZERO (kFreq >= 0 ? kFreq != 0 : u.freq != 0)
layout(constant_id = kSpecCellular) const bool kCellular = true;
layout(constant_id = kSpecMixture) const int kMixture = -1;
layout(constant_id = kSpecShape) const int kShape = -1;
layout(constant_id = kSpecL2) const bool kL2 = false;
layout(constant_id = kSpecFreq) const int kFreq = -1;

#include "pptbf_inputs.glsl"

struct BatchInstance { PPTBF_BATCH_INSTANCE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kBatchBindingInstances) readonly buffer Instances { BatchInstance instances[]; };
layout(set = 0, binding = kPptbfBindingBlocks) uniform usamplerBuffer pptbfBlockWords;
layout(std430, set = 0, binding = kPptbfBindingField) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = kPptbfBindingLabel) writeonly buffer LabelOut { float labelOut[]; };
layout(push_constant) uniform BatchPush { PPTBF_BATCH_PUSH_FIELDS(SPT_FIELD) } pc;

BatchInstance gInstance;
#define PPTBF_PLANE_OXL gInstance.oxl
#define PPTBF_PLANE_OYL gInstance.oyl
#define PPTBF_PLANE_SCALE gInstance.scale
#define PPTBF_PLANE_COLUMNS gInstance.columns
#define PPTBF_PLANE_ROWS gInstance.rows
#define PPTBF_PLANE_PERIOD_X gInstance.periodX
#define PPTBF_PLANE_PERIOD_Y gInstance.periodY

// Entry e of the block table (8 words: noise offsets, model offsets) as 2 vec4.
vec4 pptbfBlock(int e, int part) {
    int w = 8 * e + 4 * part;
    return uintBitsToFloat(uvec4(texelFetch(pptbfBlockWords, w).x, texelFetch(pptbfBlockWords, w + 1).x,
                                 texelFetch(pptbfBlockWords, w + 2).x, texelFetch(pptbfBlockWords, w + 3).x));
}

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_feature.glsl"
#include "pptbf_eval.glsl"

void main() {
    gInstance = instances[pc.first + int(gl_WorkGroupID.z)];
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (g.x >= pc.tileW || g.y >= pc.tileH) return;
    int i = pc.tileX + g.x, j = pc.tileY + g.y;
    if (i >= gInstance.width || j >= gInstance.height) return;
    u = pptbfBatchUniforms[gInstance.params];
    int block;
    vec2 q = modelCoordinates(i, j, block);
    vec2 r = pptbf(q.x, q.y);
    uint idx = gInstance.offset + uint(i) + uint(j) * uint(gInstance.width);
    fieldOut[idx] = r.x;
    labelOut[idx] = r.y;
}
