#version 460
// PPTBF field of one window (pptbf-spec.md §2–§7.1), one invocation per pixel, 8×8 work groups.
// The math lives in shaders/include/pptbf_*.glsl, mirroring engine/pptbf/reference.cpp; the C++
// structs matching these blocks are in engine/pptbf/gpu_layout.h.
//
// Bindings (set 0):
//   0  uniform  PptbfUniforms (std140)   per-file constants (host → uniform conversions, §1.2)
//   1  texel    pptbfTables (R32_UINT)   P[1024] i32, RND[1024] f32, APAVEMENT SX, SY, DX0, DY0 [81] f32
//   2  texel    pptbfBlockWords          plane.h block table, 8 words per entry,
//                                        column entries first, row entries from pc.rowBase
//   3  storage  FieldOut      (std430)   float value[] (vv), index i + j·width, j = 0 bottom row
//   4  storage  LabelOut      (std430)   float label[] (ℓ in [0, 1], §7.1), same indexing
//   5  texel    pptbfCellRectWords       8 words per block (column + row·columns): the rectangle
//                                        of cells (ix0, iy0, w, h) whose keys are cached, then
//                                        the first slot (point_cache.h CellRect)
//   6  texel    pptbfPointSetsIn (R32_UINT) float slots (pptbf_point_cache.glsl), from pptbf_cells.comp
//   7  texel    pptbfBordersIn (R32_UINT)   border points per (slot, k, fm) (pptbf_border_cache.glsl),
//                                        from pptbf_borders.comp
//   8  storage  PptbfMisses (std430)     the pixels the caches missed: their count, one indirect
//                                        dispatch (groups, 1, 1) per chunk, the pixel indices
// Specialization constants, so that the code a variant never needs is not compiled at all (on
// lavapipe a branch runs both of its sides, masked, so unused code still costs its time):
//   0  kCacheOnly  the caches cover the window: a pixel they miss (a key outside its block's
//                  rectangle, a border not cached) is appended to binding 8 instead of being
//                  computed; a fix-up dispatch (pc.fromList) then computes those pixels in place
//   1  kCellular   the file has a cellular window (ω ≠ 0)
//   2–5            the file's mixture, window shape, L2 norms and whether its frequency is 0
//                  (−1 / false: read from the uniforms), see PptbfPass::Impl::Variant
//   6  kBorderCache with kCacheOnly: the border cache is filled (else borders are marched in place:
//                  files with more than 32 sectors, where caching them all costs more)
//   7  kInPlace    no cache is read (windows with few pixels per key: coarse pyramid levels; and
//                  the fix-up lists): every pixel draws its own P set and marches its own borders
// Push constants: window size, tile offset (the dispatch covers pixels tileOffset + gid), plane
// constants (oxl, oyl, scale, rowBase, periodX, periodY), and whether the point-set cache is
// filled (useCache; a key outside its block's rectangle is computed in place), the border
// cache's points and sectors per slot (borderPoints = 0: no border cache), and whether the
// dispatch computes chunk tileX of binding 8's list (fromList; an indirect dispatch, 64 per group).
#extension GL_GOOGLE_include_directive : require

// The per-file switches (pptbf_inputs.glsl) as specialization constants (below).
#define PPTBF_CELLULAR kCellular
#define PPTBF_MIXTURE (kMixture >= 0 ? kMixture : u.mixture)
#define PPTBF_SHAPE (kShape >= 0 ? kShape : u.shape)
#define PPTBF_WNORM (kL2 ? 2.0 : u.wnorm)
#define PPTBF_FNORM (kL2 ? 2.0 : u.fnorm)
#define PPTBF_FREQ_NONZERO (kFreq >= 0 ? kFreq != 0 : u.freq != 0)

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

#include "pptbf_inputs.glsl"

layout(set = 0, binding = 2) uniform usamplerBuffer pptbfBlockWords;
layout(std430, set = 0, binding = 3) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = 4) writeonly buffer LabelOut { float labelOut[]; };
layout(set = 0, binding = 5) uniform usamplerBuffer pptbfCellRectWords;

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
layout(set = 0, binding = 6) uniform usamplerBuffer pptbfPointSetsIn;
layout(set = 0, binding = 7) uniform usamplerBuffer pptbfBordersIn;
// Words 4 + 3c .. 6 + 3c: VkDispatchIndirectCommand of fix-up chunk c (pc.fixupChunk pixels of
// the list each, so that no fix-up dispatch is longer than a tile); PptbfPass kFixupChunks.
const uint kFixupChunks = 256u;
layout(std430, set = 0, binding = 8) buffer PptbfMisses {
    uint missCount, missPad0, missPad1, missPad2;
    uint missArgs[3u * kFixupChunks];
    uint missPixel[];
};
layout(constant_id = 0) const bool kCacheOnly = false;
layout(constant_id = 1) const bool kCellular = true;
layout(constant_id = 2) const int kMixture = -1;  // −1: u.mixture
layout(constant_id = 3) const int kShape = -1;    // −1: u.shape
layout(constant_id = 4) const bool kL2 = false;   // true: u.wnorm = u.fnorm = 2
layout(constant_id = 5) const int kFreq = -1;     // −1: u.freq ≠ 0 decides; 0: u.freq = 0; 1: ≠ 0
layout(constant_id = 6) const bool kBorderCache = true;  // kCacheOnly: border misses go to the list
layout(constant_id = 7) const bool kInPlace = false;     // no cache is read

layout(push_constant) uniform PptbfPush {
    int width; int height;    // whole window, output pixels
    int tileX; int tileY;     // pixel offset of this dispatch inside the window
    int tileW; int tileH;     // size of this dispatch (pixels outside are skipped)
    float oxl; float oyl;     // plane.h: f32(ox − bx0·B), f32(oy − by0·B)
    float scale;              // f32(window scale)
    int rowBase;              // index of the first row entry in the block table (= number of columns)
    float periodX; float periodY;
    int useCache;             // 1: the cell rectangles / point sets hold this window's point sets
    int borderPoints;         // border cache: points per slot (0: none)
    int borderSectors;        // border cache: sectors per point
    int fixupChunk;           // pixels of the miss list per fix-up dispatch (a multiple of 64)
    int fromList;             // 1: a fix-up dispatch, the pixels of list chunk tileX
} pc;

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
        uint n = uint(pc.tileX) * uint(pc.fixupChunk) + gl_WorkGroupID.x * 64u + gl_LocalInvocationIndex;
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
        if (n % 64u == 0u) atomicAdd(missArgs[3u * (n / uint(pc.fixupChunk))], 1u);
        return;
    }
    fieldOut[idx] = r.x;
    labelOut[idx] = r.y;
}
