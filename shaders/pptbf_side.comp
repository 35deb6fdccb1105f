#version 460
// One side of the PPTBF of a pair (A, B) at a per-pixel t (engine/pptbf/transition_pass.h; the
// rules: shaders/include/pptbf_transition.glsl, docs/transitions.md §7), run by that side's
// PptbfPass with its per-key point-set cache (filled at jitter 1: the raw points, jittered here
// at the interpolated and at the side's own jitter) and a variant specialized to the side's
// switches, like pptbf.comp. Three stages, one dispatch sequence each (kSideStage):
//   geometry (A)  A's point process, ranks, radii, J, ℓ and cellular value at t, into the
//                 geometry buffer; its nearest ordered distance D_0^A for B
//   value (B)     B's geometry and value at t, its radii moved by D_0(t) − D_0^B
//   blend (A)     A's value from the stored geometry (its point set reloaded, nothing ranked
//                 again), radii moved by D_0(t) − D_0^A, blended with B's → field, label
// So each side costs about one optimized evaluation of its own, and no shader holds both sides'
// code (on lavapipe every branch runs both of its sides, masked). Pixels at t = 0 or 1 are left
// alone (TransitionPass copies the plain renders there) unless the sides say `everywhere`.
// Where the band has one t (sides[0].uniformT ≥ 0), the cellular windows' borders come from the
// side's border cache (pptbf_side_cells.comp, pptbf_side_borders.comp, kBorderCache); else
// they are marched in place (the cells move with t from pixel to pixel).
#extension GL_GOOGLE_include_directive : require

#define PPTBF_CELLULAR kCellular
#define PPTBF_MIXTURE (kMixture >= 0 ? kMixture : u.mixture)
#define PPTBF_SHAPE (kShape >= 0 ? kShape : u.shape)
#define PPTBF_WNORM (kL2 ? 2.0 : u.wnorm)
#define PPTBF_FNORM (kL2 ? 2.0 : u.fnorm)
#define PPTBF_FREQ_NONZERO (kFreq >= 0 ? kFreq != 0 : u.freq != 0)

#include "pptbf_interface.h"

layout(local_size_x = kPptbfWorkgroupSize, local_size_y = kPptbfWorkgroupSize, local_size_z = 1) in;

// `u`: this pixel's uniforms of the side at t (transitionUniforms), from A's and B's sets.
#define PPTBF_BATCH
#define PPTBF_SEED_POSITIONS
#include "pptbf_inputs.glsl"

struct TransitionSide { PPTBF_TRANSITION_SIDE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kSideBindingSides) readonly buffer Sides { TransitionSide sides[2]; };
layout(std430, set = 0, binding = kSideBindingT) readonly buffer TransitionT { float transitionT[]; };
layout(set = 0, binding = kPptbfBindingBlocks) uniform usamplerBuffer pptbfBlockWords;
layout(std430, set = 0, binding = kPptbfBindingField) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = kPptbfBindingLabel) writeonly buffer LabelOut { float labelOut[]; };
layout(set = 0, binding = kPptbfBindingCellRects) uniform usamplerBuffer pptbfCellRectWords;
layout(set = 0, binding = kPptbfBindingPointSets) uniform usamplerBuffer pptbfPointSetsIn;
layout(set = 0, binding = kPptbfBindingBorders) uniform usamplerBuffer pptbfBordersIn;
layout(std430, set = 0, binding = kPptbfBindingMisses) buffer PptbfMisses {
    uint missCount, missPad0, missPad1, missPad2;
    uint missArgs[3u * uint(kFixupChunks)];
    uint missPixel[];
};
// The geometry buffer, word w of band pixel p at w·n + p (n = sides[0].bandPixels): written by
// the geometry and value stages, read (one gather per word) by the value and blend stages.
layout(std430, set = 0, binding = kSideBindingGeometryOut) writeonly buffer GeometryOut { uint geometryOut[]; };
layout(set = 0, binding = kSideBindingGeometryIn) uniform usamplerBuffer geometryIn;

layout(constant_id = kSpecCacheOnly) const bool kCacheOnly = false;
layout(constant_id = kSpecCellular) const bool kCellular = true;
layout(constant_id = kSpecMixture) const int kMixture = -1;
layout(constant_id = kSpecShape) const int kShape = -1;
layout(constant_id = kSpecL2) const bool kL2 = false;
layout(constant_id = kSpecFreq) const int kFreq = -1;
layout(constant_id = kSpecInPlace) const bool kInPlace = false;
layout(constant_id = kSpecBorderCache) const bool kBorderCache = false;  // kCacheOnly: border misses go to the list
layout(constant_id = kSpecSideStage) const int kStage = kSideStageGeometry;
const int kSide = kStage == kSideStageValue ? 1 : 0;

layout(push_constant) uniform PptbfPush { PPTBF_PUSH_FIELDS(SPT_FIELD) } pc;

bool gMiss = false;

vec4 pptbfBlock(int e, int part) {
    int w = 8 * e + 4 * part;
    return uintBitsToFloat(uvec4(texelFetch(pptbfBlockWords, w).x, texelFetch(pptbfBlockWords, w + 1).x,
                                 texelFetch(pptbfBlockWords, w + 2).x, texelFetch(pptbfBlockWords, w + 3).x));
}
ivec4 pptbfCellRect(int b) {
    int w = 8 * b;
    return ivec4(texelFetch(pptbfCellRectWords, w).x, texelFetch(pptbfCellRectWords, w + 1).x,
                 texelFetch(pptbfCellRectWords, w + 2).x, texelFetch(pptbfCellRectWords, w + 3).x);
}
int pptbfCellRectBase(int b) { return int(texelFetch(pptbfCellRectWords, 8 * b + 4).x); }

#define PPTBF_BORDER_CACHE_READER
#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_feature.glsl"
#include "pptbf_eval.glsl"
#include "pptbf_point_cache.glsl"
#include "pptbf_border_cache.glsl"
#define PPTBF_TRANSITION_SIDES  // transitionSideUniforms over `sides`
#include "pptbf_transition.glsl"

// The side's P set at (x, y) at this pixel's jitters: the cached raw points jittered, else
// distribute() (the same set, bit for bit).
void sidePointSet(float x, float y, int block) {
    if (!kInPlace && pc.useCache != 0) {
        ivec4 key = pavementKey(x, y);
        int slot = pointSlot(key, pptbfCellRect(block), pptbfCellRectBase(block), pavementSubdivision());
        if (slot >= 0) {
            loadPointSet(slot);
            jitterPointSet();
            if (pc.borderPoints > 0) {  // the band has one t: its borders are cached (pptbf_side_borders.comp)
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

// Pixel idx to the fix-up pass's list (a key or a border the caches do not hold).
void listMiss(uint idx) {
    uint n = atomicAdd(missCount, 1u);
    missPixel[n] = idx;
    if (n % uint(kPptbfListGroupSize) == 0u) atomicAdd(missArgs[3u * (n / uint(pc.fixupChunk))], 1u);
}

uint gBand;  // this pixel's index in the band
uint geometryWord(int w) { return texelFetch(geometryIn, w * sides[0].bandPixels + int(gBand)).x; }
void putGeometry(int w, uint v) { geometryOut[uint(w) * uint(sides[0].bandPixels) + gBand] = v; }
float geometryFloat(int w) { return uintBitsToFloat(geometryWord(w)); }
void putGeometryFloat(int w, float v) { putGeometry(w, floatBitsToUint(v)); }

// Side A's geometry: npp, ℓ, cv, D_0, ranks (4 per word), J (4 per word), radii.
void storeGeometry() {
    putGeometry(kSideGeomNpp, uint(tNpp[0]));
    putGeometryFloat(kSideGeomLabel, tLabel[0]);
    putGeometryFloat(kSideGeomCv, tCv[0]);
    putGeometryFloat(kSideGeomD0A, tD0[0]);
    for (int w = 0; w < (PPTBF_MAX_NEIGHBOURS + 3) / 4; ++w) {
        uint ranks = 0u, js = 0u;
        for (int b = 0; b < 4; ++b) {
            int r = 4 * w + b;
            if (r >= tNpp[0]) break;
            ranks |= uint(mink[r]) << uint(8 * b);
            js |= uint(tJ[0][r] & 0xFF) << uint(8 * b);
        }
        putGeometry(kSideGeomRanks + w, ranks);
        putGeometry(kSideGeomKernels + w, js);
    }
    for (int r = 0; r < tNpp[0]; ++r) putGeometryFloat(kSideGeomRadii + r, tRp[0][r]);
}
void loadGeometry() {
    int npp = int(geometryWord(kSideGeomNpp));
    tNpp[0] = npp;
    tLabel[0] = geometryFloat(kSideGeomLabel);
    tCv[0] = geometryFloat(kSideGeomCv);
    tD0[0] = geometryFloat(kSideGeomD0A);
    for (int r = 0; r < npp; ++r) {
        uint ranks = geometryWord(kSideGeomRanks + r / 4), js = geometryWord(kSideGeomKernels + r / 4);
        mink[r] = int((ranks >> uint(8 * (r % 4))) & 0xFFu);
        tJ[0][r] = int(js >> uint(8 * (r % 4)) & 0xFFu);
        tRp[0][r] = geometryFloat(kSideGeomRadii + r);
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
    uint idx = uint(i) + uint(j) * uint(pc.width);
    float t = transitionT[idx];
    if (sides[0].everywhere == 0 && (t == 0.0 || t == 1.0)) return;
    gBand = idx - uint(sides[0].bandRow0) * uint(pc.width);
    u = transitionSideUniforms(kSide, t);
    int block;
    vec2 q = modelCoordinates(i, j, block);
    sidePointSet(q.x, q.y, block);
    if (kCacheOnly && gMiss) {
        listMiss(idx);
        return;
    }
    if (kStage == kSideStageGeometry) {
        transitionGeometry(0, q);
        if (kCacheOnly && gMiss) {  // a border the cache does not hold
            listMiss(idx);
            return;
        }
        storeGeometry();
    } else if (kStage == kSideStageValue) {
        transitionGeometry(1, q);
        if (kCacheOnly && gMiss) {
            listMiss(idx);
            return;
        }
        precise float d0 = transitionLerpKept(geometryFloat(kSideGeomD0A), tD0[1], t);
        transitionWindows(1, d0 - tD0[1]);
        putGeometryFloat(kSideGeomD0B, tD0[1]);
        putGeometryFloat(kSideGeomValueB, transitionValue(1));
        putGeometryFloat(kSideGeomLabelB, tLabel[1]);
    } else {
        tQ[0] = q;
        loadGeometry();
        precise float d0 = transitionLerpKept(tD0[0], geometryFloat(kSideGeomD0B), t);
        transitionWindows(0, d0 - tD0[0]);
        float va = transitionValue(0);
        vec3 sa = vec3(sides[0].blendThreshold, sides[0].blendBelow, sides[0].blendAbove);
        vec3 sb = vec3(sides[1].blendThreshold, sides[1].blendBelow, sides[1].blendAbove);
        fieldOut[idx] = transitionBlend(va, geometryFloat(kSideGeomValueB), t, sa, sb);
        labelOut[idx] = transitionLerpKept(tLabel[0], geometryFloat(kSideGeomLabelB), t);
    }
}
