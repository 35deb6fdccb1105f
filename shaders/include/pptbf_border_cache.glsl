// Per-key cache of the cellular window's border points (docs/pptbf-spec.md §5.3). A border point
// depends only on the P set (hence on the tessellation key), the point k, its sector fm and the
// variant of the ray angle (sectorAngle), so pptbf_borders.comp computes the four borders of
// (key, k, fm) once and pptbf.comp fetches three of them per pixel instead of marching celldist
// three times. Same functions, same inputs: the fetched points are bit-identical to
// sectorBorder (tested: PointSetCacheNeverChangesAPixel).
// Only the key's border candidates are cached, and only the sectors they need (points that are
// the nearest one somewhere in the key's square, pptbf_point_cache.glsl): the others are never
// asked for, and an outer point's outward borders would march far (no neighbour in the P set). Candidate c (the c-th set bit, c < borderPoints) of a slot:
// entry ((slot · borderPoints + c) · borderSectors + fm), 8 floats: the borders of the variants
// −1, 0, 1, 2 as (x, y). Anything else is computed in place. Needs pptbf_window.glsl.
#ifndef PPTBF_BORDER_CACHE_GLSL
#define PPTBF_BORDER_CACHE_GLSL

int borderEntryWord(int slot, int c, int fm, int variant, int points, int sectors) {
    return ((slot * points + c) * sectors + fm) * 8 + 2 * (variant + 1);
}

// Candidate number of point k in `cand` (set bits below k), −1 when k is not a candidate.
int borderCandidateIndex(uvec2 cand, int k) {
    if (k < 32) {
        if (((cand.x >> uint(k)) & 1u) == 0u) return -1;
        return bitCount(cand.x & ((1u << uint(k)) - 1u));
    }
    if (((cand.y >> uint(k - 32)) & 1u) == 0u) return -1;
    return bitCount(cand.x) + bitCount(cand.y & ((1u << uint(k - 32)) - 1u));
}

// Point index of candidate c (the c-th set bit), −1 when there are fewer candidates.
int borderCandidatePoint(uvec2 cand, int c) {
    for (int k = 0; k < PPTBF_MAX_POINTS; ++k)
        if (borderCandidateIndex(cand, k) == c) return k;
    return -1;
}

#ifdef PPTBF_BORDER_CACHE_READER
// Needs kCacheOnly, kBorderCache, kInPlace and gMiss (pptbf.comp). Set by pptbf.comp when the border cache holds the pixel's point-set slot (else −1).
int gBorderSlot = -1;
uvec2 gBorderCandidates = uvec2(0u);

vec2 windowBorder(int k, float fm, int variant, float alpha0) {
    if (kInPlace) return sectorBorder(k, fm, variant, alpha0);
    int f = int(fm);
    if (gBorderSlot >= 0 && f < pc.borderSectors) {
        int c = borderCandidateIndex(gBorderCandidates, k);
        if (c >= 0 && c < pc.borderPoints && candidateHasSector(gBorderSlot, c, f)) {
            int w = borderEntryWord(gBorderSlot, c, f, variant, pc.borderPoints, pc.borderSectors);
            return uintBitsToFloat(uvec2(texelFetch(pptbfBordersIn, w).x, texelFetch(pptbfBordersIn, w + 1).x));
        }
    }
    if (kCacheOnly && kBorderCache) {  // the fix-up pass computes this pixel
        gMiss = true;
        return vec2(pPx[k] + 1.0, pPy[k]);
    }
    return sectorBorder(k, fm, variant, alpha0);
}
#endif

#endif
