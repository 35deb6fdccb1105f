// PPTBF window functions (pptbf-spec.md §5), mirroring engine/pptbf/reference.cpp.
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

// §5.3 border point on the ray at angle beta from P0 (celldist with L2 and λ).
vec2 cellBorder(int k, float p0x, float p0y, float beta) {
    precise float cb = cos(beta), sb = sin(beta);
    precise float rho = celldist(k, p0x + 0.1 * cb, p0y + 0.1 * sb, u.larp);
    precise float bx = p0x + rho * cb;
    precise float by = p0y + rho * sb;
    return vec2(bx, by);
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
    vec2 S = cellBorder(k, p0x, p0y, (dalpha * fm) + alpha0);
    vec2 E = cellBorder(k, p0x, p0y, ((dalpha * fm) + dalpha) + alpha0);
    precise float Mx = (S.x + E.x) / 2.0, My = (S.y + E.y) / 2.0;
    precise float ml = len2(Mx - p0x, My - p0y);
    precise float thetaM = polarAngle((Mx - p0x) / ml, (My - p0y) / ml);
    precise float diff = abs(theta - thetaM);
    if (diff > 2.0 * dalpha && theta < 2.0 * dalpha) thetaM = thetaM - twoPi;
    else if (diff > 2.0 * dalpha && theta > twoPi - 2.0 * dalpha) thetaM = thetaM + twoPi;
    precise float Qx, Qy;
    vec2 Spl;
    if (theta > thetaM) {
        vec2 B2 = cellBorder(k, p0x, p0y, ((dalpha * fm) + 2.0 * dalpha) + alpha0);
        precise float Nx = (B2.x + E.x) / 2.0, Ny = (B2.y + E.y) / 2.0;
        precise float ls = rayLine(p0x, p0y, ux, uy, Mx, My, Nx, Ny);
        Qx = (ux * ls) + p0x;
        Qy = (uy * ls) + p0y;
        precise float ts = len2(Qx - Mx, Qy - My) / len2(Nx - Mx, Ny - My);
        Spl = bezier2(ts, Mx, My, E.x, E.y, Nx, Ny);
    } else {
        vec2 Bm = cellBorder(k, p0x, p0y, ((dalpha * fm) - dalpha) + alpha0);
        precise float N0x = (Bm.x + S.x) / 2.0, N0y = (Bm.y + S.y) / 2.0;
        precise float ls = rayLine(p0x, p0y, ux, uy, N0x, N0y, Mx, My);
        Qx = (ux * ls) + p0x;
        Qy = (uy * ls) + p0y;
        precise float ts = len2(Qx - N0x, Qy - N0y) / len2(Mx - N0x, My - N0y);
        Spl = bezier2(ts, N0x, N0y, S.x, S.y, Mx, My);
    }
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

// §5.2 overlapping window g.
float overlappingWindow(float ddx, float ddy) {
    precise float rp = pnorm(ddx, ddy, u.wnorm);
    if (u.wnorm > 2.0) rp = ((u.wnorm - 2.0) * max(abs(ddx), abs(ddy))) + ((1.0 - (u.wnorm - 2.0)) * rp);
    float F = u.footprint;
    precise float g;
    if (u.shape == 0 || u.shape == 1) g = (exp(-2.0 * rp) - u.expFoot) / (1.0 - u.expFoot);
    else if (u.shape == 3) g = rp <= F ? 1.0 : 0.0;
    else g = 1.0 - rp / F;
    return clamp(g, 0.0, 1.0);
}

#endif
