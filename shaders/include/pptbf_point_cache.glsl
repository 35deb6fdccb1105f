// Per-key cache of the point process (docs/pptbf-spec.md §4.7): distribute() depends only on the
// tessellation key (pavementKey), so pptbf_cells.comp computes the P set once per key of the
// window and pptbf.comp loads it instead of recomputing it per pixel. Same functions, same
// inputs: the loaded set is bit-identical to distribute(x, y).
// Needs pptbf_point_process.glsl. The writer (pptbf_cells.comp) defines PPTBF_POINT_SETS_WRITER
// and a float storage buffer `pptbfPointSets[]`; the reader (pptbf.comp) a uniform texel buffer
// `pptbfPointSetsIn` of the same words (one vector gather per fetch on lavapipe). Layout of a slot (kPointSlotFloats floats):
//   [0] pN (exact small integer as float),
//   [1..3] the border candidates (pptbf_border_cache.glsl): bit k set when point k is the
//          nearest one somewhere in the key's square; bits 0–15, 16–31, 32–39,
//   [4 + 2c, 5 + 2c] candidate c's sector mask, bits 0–15 and 16–31 (bit 31: sectors ≥ 31 too),
//   [20 + 6k ...] point k: px, py, cx, cy, dx, dy.
// Bit words are exact integers as floats (no NaN patterns through float stores).
#ifndef PPTBF_POINT_CACHE_GLSL
#define PPTBF_POINT_CACHE_GLSL

// kBorderCandidates, kPointSlotHeader and kPointSlotFloats: pptbf_interface.h.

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
// Index of the nearest point of the P set at (x, y) by the ranking distance (§4.10: rank 0,
// first minimum wins).
int nearestOfPointSet(float x, float y) {
    int m = 0;
    float dm = cellDistance(0, x, y, u.wnorm, u.larp);
    for (int k = 1; k < pN; ++k) {
        float d = cellDistance(k, x, y, u.wnorm, u.larp);
        if (dm > d) {
            dm = d;
            m = k;
        }
    }
    return m;
}

// Sector fm (§5.3) of the ray from point k towards (x, y), given its rotation α0.
int sectorOf(int k, float x, float y, float alpha0) {
    float ddx = x - pPx[k], ddy = y - pPy[k];
    float re = len2(ddx, ddy);
    if (re < 0.0001) return 0;
    float phi = polarAngle(ddx / re, ddy / re) - alpha0;
    if (phi < 0.0) phi += 2.0 * kPiF;
    return int(phi / u.dalpha);
}

// Bit of sector f in a candidate's sector mask; bit 31 stands for all sectors ≥ 31.
uint sectorBit(int f) { return f < 0 ? 0u : (1u << uint(min(f, 31))); }

// Border candidates of the current P set (pptbf_border_cache.glsl): the points that are the
// nearest one at some of 9×9 samples of the key's square (edges included), at most
// kBorderCandidates of them, each with the mask of the sectors it needs: those seen at its
// samples, or all of them when the point lies in the square (its sectors all meet there). A
// pixel whose (point, sector) is not marked goes to the fix-up pass. Marking the neighbouring
// sectors too cost more (their borders include long outward marches) than the fix-ups it saved:
// MetalRivets0059 at 256², 119 → 90 ms.
void borderCandidates(ivec4 key, out uvec2 cand, out uint sectors[kBorderCandidates]) {
    cand = uvec2(0u);
    uint seen[PPTBF_MAX_POINTS];
    for (int k = 0; k < pN; ++k) seen[k] = 0u;
    if (pN == 0) return;
    vec3 d = keyDomain(key);
    for (int j = 0; j <= 8; ++j)
        for (int i = 0; i <= 8; ++i) {
            float x = d.x + d.z * (float(i) / 8.0), y = d.y + d.z * (float(j) / 8.0);
            int k = nearestOfPointSet(x, y);
            int fm = sectorOf(k, x, y, pointSectorRotation(k));
            seen[k] |= sectorBit(fm);
        }
    int c = 0;
    for (int k = 0; k < pN; ++k) {
        if (seen[k] == 0u || c >= kBorderCandidates) continue;
        bool inside = d.x <= pPx[k] && pPx[k] <= d.x + d.z && d.y <= pPy[k] && pPy[k] <= d.y + d.z;
        sectors[c] = inside ? 0xFFFFFFFFu : seen[k];
        if (k < 32) cand.x |= 1u << uint(k);
        else cand.y |= 1u << uint(k - 32);
        ++c;
    }
    for (; c < kBorderCandidates; ++c) sectors[c] = 0u;
}

// Writes the border candidates of the current P set of `key` to `slot`'s header.
void storeCandidates(int slot, ivec4 key) {
    uint b = uint(slot) * kPointSlotFloats;
    uvec2 cand;
    uint sectors[kBorderCandidates];
    borderCandidates(key, cand, sectors);
    pptbfPointSets[b + 1u] = float(cand.x & 0xFFFFu);
    pptbfPointSets[b + 2u] = float(cand.x >> 16u);
    pptbfPointSets[b + 3u] = float(cand.y);
    for (int c = 0; c < kBorderCandidates; ++c) {
        pptbfPointSets[b + 4u + 2u * uint(c)] = float(sectors[c] & 0xFFFFu);
        pptbfPointSets[b + 5u + 2u * uint(c)] = float(sectors[c] >> 16u);
    }
}
// Writes the current P set's points (and pN) to `slot`.
void storePoints(int slot) {
    uint b = uint(slot) * kPointSlotFloats;
    pptbfPointSets[b] = float(pN);
    for (int k = 0; k < pN; ++k) {
        uint o = b + kPointSlotHeader + 6u * uint(k);
        pptbfPointSets[o] = pPx[k];
        pptbfPointSets[o + 1u] = pPy[k];
        pptbfPointSets[o + 2u] = pCx[k];
        pptbfPointSets[o + 3u] = pCy[k];
        pptbfPointSets[o + 4u] = pDx[k];
        pptbfPointSets[o + 5u] = pDy[k];
    }
}
// Writes the current P set (after distributeKey) of `key` to `slot`.
void storePointSet(int slot, ivec4 key) {
    storeCandidates(slot, key);
    storePoints(slot);
}

#else
float pointSetWord(uint i) { return uintBitsToFloat(texelFetch(pptbfPointSetsIn, int(i)).x); }

// The border candidates of `slot` (bit k: point k), as borderCandidates stored them.
uvec2 pointSetCandidates(int slot) {
    uint b = uint(slot) * kPointSlotFloats;
    return uvec2(uint(pointSetWord(b + 1u)) | (uint(pointSetWord(b + 2u)) << 16u), uint(pointSetWord(b + 3u)));
}
// Whether candidate c of `slot` has the borders of sector fm cached.
bool candidateHasSector(int slot, int c, int fm) {
    uint b = uint(slot) * kPointSlotFloats + 4u + 2u * uint(c);
    uint m = uint(pointSetWord(b)) | (uint(pointSetWord(b + 1u)) << 16u);
    return ((m >> uint(min(fm, 31))) & 1u) != 0u;
}

// Reads the P set of `slot` into the point arrays, as distributeKey would have left them.
void loadPointSet(int slot) {
    uint b = uint(slot) * kPointSlotFloats;
    pN = int(pointSetWord(b));
    for (int k = 0; k < pN; ++k) {
        uint o = b + kPointSlotHeader + 6u * uint(k);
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
