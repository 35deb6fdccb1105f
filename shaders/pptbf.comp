#version 460
// PPTBF field of one window (docs/pptbf-spec.md §2–§7.1), one invocation per pixel, 8×8 work groups.
// The math lives in shaders/include/pptbf_*.glsl, mirroring engine/pptbf/reference.cpp; the C++
// structs matching these blocks are in engine/pptbf/gpu_layout.h.
//
// Bindings, push constants and specialization constants: shaders/include/pptbf_interface.h (the
// C++ side includes the same file). Specialization constants fold away the code a variant never
// needs (on lavapipe a branch runs both of its sides, masked, so unused code still costs its time):
//   kCacheOnly    the caches cover the window: a pixel they miss (a key outside its block's
//                 rectangle, a border not cached) is appended to the miss list instead of being
//                 computed; a fix-up dispatch (pc.fromList) then computes those pixels in place
//   kCellular     the file has a cellular window (ω ≠ 0)
//   kMixture, kShape, kL2, kFreq  the file's mixture, window shape, L2 norms and whether its
//                 frequency is 0 (−1 / false: read from the uniforms), see PptbfPass::Impl::Variant
//   kBorderCache  with kCacheOnly: the border cache is filled (else borders are marched in place:
//                 files with more than 32 sectors, where caching them all costs more)
//   kInPlace      no cache is read (windows with few pixels per key: coarse pyramid levels; and
//                 the fix-up lists): every pixel draws its own P set and marches its own borders
#extension GL_GOOGLE_include_directive : require

// The per-file switches (pptbf_inputs.glsl) as specialization constants (below).
#define PPTBF_CELLULAR kCellular
#define PPTBF_MIXTURE (kMixture >= 0 ? kMixture : u.mixture)
#define PPTBF_SHAPE (kShape >= 0 ? kShape : u.shape)
#define PPTBF_WNORM (kL2 ? 2.0 : u.wnorm)
#define PPTBF_FNORM (kL2 ? 2.0 : u.fnorm)
#define PPTBF_FREQ_NONZERO (kFreq >= 0 ? kFreq != 0 : u.freq != 0)

#include "pptbf_interface.h"

layout(local_size_x = kPptbfWorkgroupSize, local_size_y = kPptbfWorkgroupSize, local_size_z = 1) in;

#include "pptbf_inputs.glsl"

layout(set = 0, binding = kPptbfBindingBlocks) uniform usamplerBuffer pptbfBlockWords;
layout(std430, set = 0, binding = kPptbfBindingField) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = kPptbfBindingLabel) writeonly buffer LabelOut { float labelOut[]; };
layout(set = 0, binding = kPptbfBindingCellRects) uniform usamplerBuffer pptbfCellRectWords;

// Entry e of the block table (8 words: noise offsets, model offsets) as 2 vec4.
vec4 pptbfBlock(int e, int part) {
    int w = 8 * e + 4 * part;
    return uintBitsToFloat(uvec4(texelFetch(pptbfBlockWords, w).x, texelFetch(pptbfBlockWords, w + 1).x,
                                 texelFetch(pptbfBlockWords, w + 2).x, texelFetch(pptbfBlockWords, w + 3).x));
}
// Rectangle of block b (ix0, iy0, w, h) and its first slot.
ivec4 pptbfCellRect(int b) {
    int w = 8 * b;
    return ivec4(texelFetch(pptbfCellRectWords, w).x, texelFetch(pptbfCellRectWords, w + 1).x,
                 texelFetch(pptbfCellRectWords, w + 2).x, texelFetch(pptbfCellRectWords, w + 3).x);
}
int pptbfCellRectBase(int b) { return int(texelFetch(pptbfCellRectWords, 8 * b + 4).x); }
layout(set = 0, binding = kPptbfBindingPointSets) uniform usamplerBuffer pptbfPointSetsIn;
layout(set = 0, binding = kPptbfBindingBorders) uniform usamplerBuffer pptbfBordersIn;
// Words 4 + 3c .. 6 + 3c: VkDispatchIndirectCommand of fix-up chunk c (pc.fixupChunk pixels of
// the list each, so that no fix-up dispatch is longer than a tile).
layout(std430, set = 0, binding = kPptbfBindingMisses) buffer PptbfMisses {
    uint missCount, missPad0, missPad1, missPad2;
    uint missArgs[3u * uint(kFixupChunks)];
    uint missPixel[];
};
layout(constant_id = kSpecCacheOnly) const bool kCacheOnly = false;
layout(constant_id = kSpecCellular) const bool kCellular = true;
layout(constant_id = kSpecMixture) const int kMixture = -1;  // −1: u.mixture
layout(constant_id = kSpecShape) const int kShape = -1;      // −1: u.shape
layout(constant_id = kSpecL2) const bool kL2 = false;        // true: u.wnorm = u.fnorm = 2
layout(constant_id = kSpecFreq) const int kFreq = -1;        // −1: u.freq ≠ 0 decides; 0: u.freq = 0; 1: ≠ 0
layout(constant_id = kSpecBorderCache) const bool kBorderCache = true;  // kCacheOnly: border misses go to the list
layout(constant_id = kSpecInPlace) const bool kInPlace = false;         // no cache is read

layout(push_constant) uniform PptbfPush { PPTBF_PUSH_FIELDS(SPT_FIELD) } pc;

// Set when a cache missed this pixel (kCacheOnly): its values are then not written.
bool gMiss = false;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#define PPTBF_BORDER_CACHE_READER
#include "pptbf_window.glsl"
#include "pptbf_feature.glsl"
#include "pptbf_eval.glsl"
#include "pptbf_point_cache.glsl"
#include "pptbf_border_cache.glsl"

// The P set of (x, y): from the cache when its key was precomputed, else distribute().
void pointSetAt(float x, float y, int block) {
    if (kInPlace) {
        distribute(x, y);
        return;
    }
    if (pc.useCache != 0) {
        ivec4 key = pavementKey(x, y);
        int slot = pointSlot(key, pptbfCellRect(block), pptbfCellRectBase(block),
                             pavementSubdivision());
        if (slot >= 0) {
            loadPointSet(slot);
            if (pc.borderPoints > 0) {
                gBorderSlot = slot;
                gBorderCandidates = pointSetCandidates(slot);
            }
            return;
        }
    }
    if (kCacheOnly) {
        gMiss = true;
        pN = 0;
    } else {
        distribute(x, y);
    }
}

void main() {
    int i, j;
    if (pc.fromList != 0) {
        uint n = uint(pc.tileX) * uint(pc.fixupChunk) + gl_WorkGroupID.x * uint(kPptbfListGroupSize) + gl_LocalInvocationIndex;
        if (n >= missCount) return;
        uint p = missPixel[n];
        i = int(p % uint(pc.width));
        j = int(p / uint(pc.width));
    } else {
        ivec2 g = ivec2(gl_GlobalInvocationID.xy);
        if (g.x >= pc.tileW || g.y >= pc.tileH) return;
        i = pc.tileX + g.x;
        j = pc.tileY + g.y;
        if (i >= pc.width || j >= pc.height) return;
    }
    int block;
    vec2 q = modelCoordinates(i, j, block);
    pointSetAt(q.x, q.y, block);
    vec2 r = pptbfOfPointSet(q.x, q.y);
    uint idx = uint(i) + uint(j) * uint(pc.width);
    if (kCacheOnly && gMiss) {
        uint n = atomicAdd(missCount, 1u);
        missPixel[n] = idx;
        if (n % uint(kPptbfListGroupSize) == 0u) atomicAdd(missArgs[3u * (n / uint(pc.fixupChunk))], 1u);
        return;
    }
    fieldOut[idx] = r.x;
    labelOut[idx] = r.y;
}
