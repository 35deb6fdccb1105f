// PPTBF per-pixel evaluation (docs/pptbf-spec.md §2, §4.10, §5–§7.1) and the infinite-plane mapping
// (engine/pptbf/plane.h), mirroring engine/pptbf/reference.cpp.
#ifndef PPTBF_EVAL_GLSL
#define PPTBF_EVAL_GLSL

#define PPTBF_MAX_NEIGHBOURS 18

// §4.10 neighbour ranking with cd(q, k; pw, λ); returns npp, fills mink.
int mink[PPTBF_MAX_NEIGHBOURS];
int rankNeighbours(float x, float y) {
    float D[PPTBF_MAX_POINTS];
    for (int k = 0; k < pN; ++k) D[k] = cellDistance(k, x, y, PPTBF_WNORM, u.larp);
    int npp = min(pN, PPTBF_MAX_NEIGHBOURS);
    for (int i = 0; i < npp; ++i) {
        int m = 0;
        for (int k = 1; k < pN; ++k)
            if (D[m] > D[k]) m = k;
        mink[i] = m;
        D[m] = 100000.0;
    }
    return npp;
}

// §5–§6 PPTBF at model coordinates (value vv, label ℓ), given the point set P of (x, y)
// (distribute(x, y) or the same set from the per-key cache, pptbf_point_cache.glsl).
vec2 pptbfOfPointSet(float x, float y) {
    if (pN == 0) return vec2(0.0);
    int npp = rankNeighbours(x, y);
    int k0 = mink[0];
    seedPointDraws(k0);  // §7.1: ℓ is the first draw of the nearest point
    precise float label = 0.5 * prngNext() + 0.5;
    mVv = 0.0;
    mPmax = -1.0;
    mClosest = -100.0;
    precise float winsum = 0.0;
    bool selecting = PPTBF_MIXTURE == 3 || PPTBF_MIXTURE == 4;
    // §5.3 the cellular window of the nearest point, outside the loop: on SIMD CPUs (lavapipe)
    // a branch costs both sides, so inside it would run, masked, for every rank.
    precise float c1near = 0.0;
    if (PPTBF_CELLULAR && u.wblend != 0.0) {
        precise float cv = cellularWindow(k0, x, y, pointSectorRotation(k0));
        c1near = (u.wblend * (exp((cv - 1.0) * u.sigwcell) - u.expSig)) / (1.0 - u.expSig);
    }
    for (int r = 0; r < npp; ++r) {
        int k = mink[r];
        pointSectorRotation(k);  // seeds with k's position, draws α0; J is the next draw
        int J = u.jmin + int(float(u.jmax - u.jmin) * (0.5 * prngNext() + 0.5));
        precise float gw = overlappingWindow(x - pPx[k], y - pPy[k]);
        precise float c1 = r == 0 ? c1near : 0.0;
        precise float c2 = (1.0 - u.wblend) * gw;
        precise float W = c1 + c2;
        winsum = winsum + W;
        if (!selecting && W == 0.0) continue;
        precise float feat = mixture(k, J, x, y);
        if (!selecting) mVv = mVv + W * feat;
    }
    precise float vv = mVv;
    if (!selecting && PPTBF_SHAPE == 0 && winsum > 0.0) vv = vv / winsum;
    vv = max(vv, 0.0);
    return vec2(vv, max(label, 0.0));
}

// §5–§6 PPTBF at model coordinates: (value vv, label ℓ).
vec2 pptbf(float x, float y) {
    distribute(x, y);
    return pptbfOfPointSet(x, y);
}

// plane.h localCoord: Xr = oxl + f32(i)·f32(s); db = floor(Xr / B); Xl = Xr − db·B.
vec2 localCoord(float originLocal, float scale, int i) {
    precise float xr = originLocal + float(i) * scale;
    precise float db = floor(xr / float(kPlaneBlockSize));
    precise float xl = xr - db * float(kPlaneBlockSize);
    return vec2(xl, db);
}

// The window of the plane (plane.h PlaneBlocks): by default pptbf.comp's push constants; a
// shader that evaluates several windows (pptbf_batch.comp) defines these from its instance.
#ifndef PPTBF_PLANE_OXL
#define PPTBF_PLANE_OXL pc.oxl
#define PPTBF_PLANE_OYL pc.oyl
#define PPTBF_PLANE_SCALE pc.scale
#define PPTBF_PLANE_COLUMNS 0            // first column entry of the block table
#define PPTBF_PLANE_ROWS pc.rowBase      // first row entry (= number of columns)
#define PPTBF_PLANE_PERIOD_X pc.periodX
#define PPTBF_PLANE_PERIOD_Y pc.periodY
#endif

// §2 window pixel → model coordinates, with the block offsets (pptbfBlock(entry, 0 | 1):
// noise offsets for octaves 0.5, 1, 2, 4; then model x, model y offsets). `block` receives the
// index column + row · columns of the pixel's block.
vec2 modelCoordinates(int i, int j, out int block) {
    vec2 cx = localCoord(PPTBF_PLANE_OXL, PPTBF_PLANE_SCALE, i);
    vec2 cy = localCoord(PPTBF_PLANE_OYL, PPTBF_PLANE_SCALE, j);
    int col = PPTBF_PLANE_COLUMNS + int(cx.y), row = PPTBF_PLANE_ROWS + int(cy.y);
    block = int(cx.y) + int(cy.y) * (PPTBF_PLANE_ROWS - PPTBF_PLANE_COLUMNS);
    vec4 colNoise = pptbfBlock(col, 0), colModel = pptbfBlock(col, 1);
    vec4 rowNoise = pptbfBlock(row, 0), rowModel = pptbfBlock(row, 1);
    precise float uu = cx.x / 400.0, vv = cy.x / 400.0;
    precise float xx = uu + 10.0, yy = vv + 10.0;
    precise float bx = u.Ft * xx, by = u.Ft * yy;
    precise float ax0 = ((bx * u.zoom) * 0.5) + colNoise.x;
    precise float ax1 = (bx * u.zoom) + colNoise.y;
    precise float ax2 = ((bx * u.zoom) * 2.0) + colNoise.z;
    precise float ax3 = ((bx * u.zoom) * 4.0) + colNoise.w;
    precise float ay0 = ((by * u.zoom) * 0.5) + rowNoise.x;
    precise float ay1 = (by * u.zoom) + rowNoise.y;
    precise float ay2 = ((by * u.zoom) * 2.0) + rowNoise.z;
    precise float ay3 = ((by * u.zoom) * 4.0) + rowNoise.w;
    precise float a1 = u.A0 * u.Gt;
    precise float a2 = a1 * u.Gt;
    precise float a3 = a2 * u.Gt;
    precise float ppx = (((xx + u.A0 * cnoise2D(ax0 + 2.0, ay0)) + a1 * cnoise2D(ax1 + 2.0, ay1)) +
                         a2 * cnoise2D(ax2 + 2.0, ay2)) + a3 * cnoise2D(ax3 + 2.0, ay3);
    precise float ppy = (((yy + u.A0 * cnoise2D(ax0, ay0 + 5.0)) + a1 * cnoise2D(ax1, ay1 + 5.0)) +
                         a2 * cnoise2D(ax2, ay2 + 5.0)) + a3 * cnoise2D(ax3, ay3 + 5.0);
    precise float mx = colModel.x + rowModel.x;
    if (mx >= PPTBF_PLANE_PERIOD_X) mx = mx - PPTBF_PLANE_PERIOD_X;
    precise float my = colModel.y + rowModel.y;
    if (my >= PPTBF_PLANE_PERIOD_Y) my = my - PPTBF_PLANE_PERIOD_Y;
    precise float x = (100.0 + (((ppx * u.cosA) + (ppy * u.sinA)) / u.rescalex) * u.zoom) + mx;
    precise float y = (100.0 + (((-ppx) * u.sinA) + (ppy * u.cosA)) * u.zoom) + my;
    return vec2(x, y);
}

#endif
