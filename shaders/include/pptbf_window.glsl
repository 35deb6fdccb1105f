// PPTBF window functions (docs/pptbf-spec.md §5), mirroring engine/pptbf/reference.cpp.
#ifndef PPTBF_WINDOW_GLSL
#define PPTBF_WINDOW_GLSL

// §5.3 ray∩line(o, u; A, B).
float rayLine(float ox, float oy, float ux, float uy, float ax, float ay, float bx, float by) {
    precise float l = len2(bx - ax, by - ay);
    precise float ex = (bx - ax) / l, ey = (by - ay) / l;
    precise float den = (ux * ey) - (uy * ex);
    precise float wx = -(ax - ox), wy = -(ay - oy);
    precise float r = ((ex * wy) - (ey * wx)) / den;
    return r;
}

// §5.3 Bezier2(t; P0, P1, P2).
vec2 bezier2(float t, float p0x, float p0y, float p1x, float p1y, float p2x, float p2y) {
    precise float q0x = (t * p1x) + ((1.0 - t) * p0x), q0y = (t * p1y) + ((1.0 - t) * p0y);
    precise float q1x = (t * p2x) + ((1.0 - t) * p1x), q1y = (t * p2y) + ((1.0 - t) * p1y);
    precise float rx = (t * q1x) + ((1.0 - t) * q0x);
    precise float ry = (t * q1y) + ((1.0 - t) * q0y);
    return vec2(rx, ry);
}

// §5.3 polar angle of a unit vector in [0, 2π_f).
float polarAngle(float ux, float uy) {
    precise float t = acos(clamp(ux, -1.0, 1.0));
    if (uy < 0.0) t = (2.0 * kPiF) - t;
    return t;
}

// §5.3 border point on the ray at angle beta from P0 (celldist with L2 and λ). Every input is
// `precise` so that the border cache (pptbf_borders.comp) and an in-place call give the same bits.
vec2 cellBorder(int k, float p0x, float p0y, float beta) {
    precise float cb = cos(beta), sb = sin(beta);
    precise float sx = p0x + 0.1 * cb, sy = p0y + 0.1 * sb;
    precise float rho = celldist(k, sx, sy, u.larp);
    precise float bx = p0x + rho * cb;
    precise float by = p0y + rho * sb;
    return vec2(bx, by);
}

// §5.3 the ray angles of sector fm, spelled as the reference spells them (variant −1: previous
// border, 0: start S, 1: end E, 2: next border); the four float expressions differ in rounding.
float sectorAngle(float fm, int variant, float alpha0) {
    float dalpha = u.dalpha;
    precise float a = dalpha * fm;
    precise float b;
    if (variant == 0) b = a;
    else if (variant == 1) b = a + dalpha;
    else if (variant == 2) b = a + 2.0 * dalpha;
    else b = a - dalpha;
    precise float beta = b + alpha0;
    return beta;
}

// §5.3 border point of sector fm, variant as sectorAngle, of point k of the current P set.
vec2 sectorBorder(int k, float fm, int variant, float alpha0) {
    return cellBorder(k, pPx[k], pPy[k], sectorAngle(fm, variant, alpha0));
}

#ifdef PPTBF_BORDER_CACHE_READER
// From the border cache when it holds (point set, k, fm), else sectorBorder (pptbf_border_cache.glsl).
vec2 windowBorder(int k, float fm, int variant, float alpha0);
#else
vec2 windowBorder(int k, float fm, int variant, float alpha0) { return sectorBorder(k, fm, variant, alpha0); }
#endif

// §5.3 / §6.1 / §7.1 the draws seeded by point k's position: the sector rotation α0 (returned),
// then the caller draws J from the same sequence (for the nearest point, the label ℓ is the first
// draw instead). Shared by pptbf_eval.glsl and pptbf_borders.comp.
void seedPointDraws(int k) {
    precise float sx = PPTBF_SEED_X(k) * 12.0 + 7.0, sy = PPTBF_SEED_Y(k) * 12.0 + 1.0;
    prngSeed(seedKey(sx, u.negativeKeys), seedKey(sy, u.negativeKeys), 0u);
}
float pointSectorRotation(int k) {
    seedPointDraws(k);
    precise float alpha0 = u.dalpha * (prngNext() * 0.5 + 0.5);
    return alpha0;
}

// §5.3 cellular window value cv of the nearest point k.
float cellularWindow(int k, float x, float y, float alpha0) {
    float p0x = pPx[k], p0y = pPy[k];
    precise float ddx = x - p0x, ddy = y - p0y;
    precise float re = len2(ddx, ddy);
    if (re < 0.0001) return 1.0;
    precise float ux = ddx / re, uy = ddy / re;
    precise float twoPi = 2.0 * kPiF;
    float dalpha = u.dalpha;
    precise float theta = polarAngle(ux, uy);
    precise float phi_ = theta - alpha0;
    if (phi_ < 0.0) phi_ = phi_ + twoPi;
    precise float fm = float(int(phi_ / dalpha));
    // S, E, then the border after E (theta > thetaM) or before S: one windowBorder call site,
    // so the in-place march is compiled once, not three times.
    vec2 B[3];
    precise float Mx, My, thetaM;
    for (int t = 0; t < 3; ++t) {
        int variant = t;
        if (t == 2) {
            Mx = (B[0].x + B[1].x) / 2.0;
            My = (B[0].y + B[1].y) / 2.0;
            precise float ml = len2(Mx - p0x, My - p0y);
            thetaM = polarAngle((Mx - p0x) / ml, (My - p0y) / ml);
            precise float diff = abs(theta - thetaM);
            if (diff > 2.0 * dalpha && theta < 2.0 * dalpha) thetaM = thetaM - twoPi;
            else if (diff > 2.0 * dalpha && theta > twoPi - 2.0 * dalpha) thetaM = thetaM + twoPi;
            variant = theta > thetaM ? 2 : -1;
        }
        B[t] = windowBorder(k, fm, variant, alpha0);
    }
    vec2 S = B[0], E = B[1];
    // The Bezier arc (A, control C, end Z): (M, E, N) after E, (N0, S, M) before S.
    bool after = theta > thetaM;
    precise float Nx = (B[2].x + (after ? E.x : S.x)) / 2.0, Ny = (B[2].y + (after ? E.y : S.y)) / 2.0;
    float Ax = after ? Mx : Nx, Ay = after ? My : Ny;
    float Zx = after ? Nx : Mx, Zy = after ? Ny : My;
    vec2 C = after ? E : S;
    precise float ls = rayLine(p0x, p0y, ux, uy, Ax, Ay, Zx, Zy);
    precise float Qx = (ux * ls) + p0x;
    precise float Qy = (uy * ls) + p0y;
    precise float ts = len2(Qx - Ax, Qy - Ay) / len2(Zx - Ax, Zy - Ay);
    vec2 Spl = bezier2(ts, Ax, Ay, C.x, C.y, Zx, Zy);
    precise float lpoly = rayLine(p0x, p0y, ux, uy, S.x, S.y, E.x, E.y);
    precise float ds = len2(Qx - p0x, Qy - p0y);
    precise float db = len2(Spl.x - p0x, Spl.y - p0y);
    float ws = u.wsmooth;
    precise float cv;
    if (ws < 1.0) cv = ((1.0 - ws) * (1.0 - re / lpoly)) + (ws * (1.0 - re / ds));
    else if (ws < 2.0) cv = ((2.0 - ws) * (1.0 - re / ds)) + ((ws - 1.0) * (1.0 - re / db));
    else cv = 1.0 - re / db;
    return clamp(cv, 0.0, 1.0);
}

// §5.2 the p-norm radius rp of the overlapping window (the ordered distance D_r of a transition).
float windowRadius(float ddx, float ddy) {
    precise float rp = pnorm(ddx, ddy, PPTBF_WNORM);
    if (PPTBF_WNORM > 2.0) rp = ((PPTBF_WNORM - 2.0) * max(abs(ddx), abs(ddy))) + ((1.0 - (PPTBF_WNORM - 2.0)) * rp);
    return rp;
}

// §5.2 overlapping window profile g of the radius rp.
float windowProfile(float rp) {
    float F = u.footprint;
    precise float g;
    if (PPTBF_SHAPE == 0 || PPTBF_SHAPE == 1) g = (exp(-2.0 * rp) - u.expFoot) / (1.0 - u.expFoot);
    else if (PPTBF_SHAPE == 3) g = rp <= F ? 1.0 : 0.0;
    else g = 1.0 - rp / F;
    return clamp(g, 0.0, 1.0);
}

// §5.2 overlapping window g.
float overlappingWindow(float ddx, float ddy) { return windowProfile(windowRadius(ddx, ddy)); }

#endif
