// Per-key cache of the point process (pptbf-spec.md §4.7): distribute() depends only on the
// tessellation key (pavementKey), so pptbf_cells.comp computes the P set once per key of the
// window and pptbf.comp loads it instead of recomputing it per pixel. Same functions, same
// inputs: the loaded set is bit-identical to distribute(x, y).
// Needs pptbf_point_process.glsl. The writer (pptbf_cells.comp) defines PPTBF_POINT_SETS_WRITER
// and a float storage buffer `pptbfPointSets[]`; the reader (pptbf.comp) a uniform texel buffer
// `pptbfPointSetsIn` of the same words (one vector gather per fetch on lavapipe). Layout of a slot (kPointSlotFloats floats):
//   [0] pN (exact small integer as float), [1..3] unused,
//   [4 + 6k ...] point k: px, py, cx, cy, dx, dy.
#ifndef PPTBF_POINT_CACHE_GLSL
#define PPTBF_POINT_CACHE_GLSL

const uint kPointSlotFloats = 4u + 6u * uint(PPTBF_MAX_POINTS);  // engine/pptbf/point_cache.h

// Slot of `key` inside a block's rectangle of keys (ix0, iy0, w, h) starting at slot `base`,
// or -1 when the key is outside it. S = pavementSubdivision().
int pointSlot(ivec4 key, ivec4 rect, int base, int S) {
    int cx = key.x - rect.x, cy = key.y - rect.y;
    if (cx < 0 || cy < 0 || cx >= rect.z || cy >= rect.w) return -1;
    if (key.z < 0 || key.w < 0 || key.z >= S || key.w >= S) return -1;
    return base + (cy * rect.z + cx) * (S * S) + key.w * S + key.z;
}

// Key of slot index `n` (0-based inside the rectangle), the inverse of pointSlot.
ivec4 keyOfSlot(int n, ivec4 rect, int S) {
    int sub = n % (S * S), cell = n / (S * S);
    return ivec4(rect.x + cell % rect.z, rect.y + cell / rect.z, sub % S, sub / S);
}

#ifdef PPTBF_POINT_SETS_WRITER
// Writes the current P set (after distributeKey) to `slot`.
void storePointSet(int slot) {
    uint b = uint(slot) * kPointSlotFloats;
    pptbfPointSets[b] = float(pN);
    for (int k = 0; k < pN; ++k) {
        uint o = b + 4u + 6u * uint(k);
        pptbfPointSets[o] = pPx[k];
        pptbfPointSets[o + 1u] = pPy[k];
        pptbfPointSets[o + 2u] = pCx[k];
        pptbfPointSets[o + 3u] = pCy[k];
        pptbfPointSets[o + 4u] = pDx[k];
        pptbfPointSets[o + 5u] = pDy[k];
    }
}

#else
float pointSetWord(uint i) { return uintBitsToFloat(texelFetch(pptbfPointSetsIn, int(i)).x); }

// Reads the P set of `slot` into the point arrays, as distributeKey would have left them.
void loadPointSet(int slot) {
    uint b = uint(slot) * kPointSlotFloats;
    pN = int(pointSetWord(b));
    for (int k = 0; k < pN; ++k) {
        uint o = b + 4u + 6u * uint(k);
        pPx[k] = pointSetWord(o);
        pPy[k] = pointSetWord(o + 1u);
        pCx[k] = pointSetWord(o + 2u);
        pCy[k] = pointSetWord(o + 3u);
        pDx[k] = pointSetWord(o + 4u);
        pDy[k] = pointSetWord(o + 5u);
    }
}
#endif

#endif
