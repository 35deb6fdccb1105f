// PPTBF point process (docs/pptbf-spec.md §4), mirroring engine/pptbf/reference.cpp function by
// function. Needs pptbf_prng.glsl, the uniform block `u` (PptbfUniforms) and the APAVEMENT tables.
#ifndef PPTBF_POINT_PROCESS_GLSL
#define PPTBF_POINT_PROCESS_GLSL

#define PPTBF_MAX_POINTS kMaxPointSetPoints  // pptbf_interface.h
#define BASE_REGULAR 0
#define BASE_IRREGULAR 1
#define BASE_IRREGULARX 2
#define BASE_CROSS 3
#define BASE_BISQUARE 4
#define BASE_APAVEMENT 5

// 9 base cells: centre, half-size.
float cCx[9], cCy[9], cDx[9], cDy[9];
// Feature points (P set, after distribute) and the scratch set G (pointset output, relaxation).
int pN;
float pPx[PPTBF_MAX_POINTS], pPy[PPTBF_MAX_POINTS], pCx[PPTBF_MAX_POINTS], pCy[PPTBF_MAX_POINTS],
    pDx[PPTBF_MAX_POINTS], pDy[PPTBF_MAX_POINTS];
#ifdef PPTBF_SEED_POSITIONS
// A transition side's seed positions: its points at its own jitter (u.seedJitter), while pP* sit
// at the interpolated one, so the draws keyed by a point's position do not change with t.
float pSx[PPTBF_MAX_POINTS], pSy[PPTBF_MAX_POINTS];
#define PPTBF_SEED_X(k) pSx[k]
#define PPTBF_SEED_Y(k) pSy[k]
#else
#define PPTBF_SEED_X(k) pPx[k]
#define PPTBF_SEED_Y(k) pPy[k]
#endif
int gN;
float gPx[PPTBF_MAX_POINTS], gPy[PPTBF_MAX_POINTS], gCx[PPTBF_MAX_POINTS], gCy[PPTBF_MAX_POINTS],
    gDx[PPTBF_MAX_POINTS], gDy[PPTBF_MAX_POINTS];

// §4.2 row shift numerator trunc(Y) mod D: mathematical mod (Periodic) or C's % (Reference).
int rowShiftMod(float Y, int D, int mode) {
    int iy = int(Y);
    int a = iy < 0 ? -iy : iy;
    int r = a % D;
    if (iy < 0) r = -r;  // C semantics (sign of the dividend), defined here for negatives
    return (mode == 0 && r < 0) ? r + D : r;
}

// §4.2 pave: REGULAR / IRREGULAR / IRREGULARX, of the cell (ix, iy).
void pave(int ix, int iy) {
    for (int jr = -1; jr <= 1; ++jr) {
        for (int ic = -1; ic <= 1; ++ic) {
            int n = 3 * (jr + 1) + (ic + 1);
            precise float X = float(ix) + float(ic);
            precise float Y = float(iy) + float(jr);
            precise float shift = float(rowShiftMod(Y, u.D, u.negativeKeys)) / float(u.D);
            precise float rxi = 0.0, ryi = 0.0, rxs = 0.0, rys = 0.0;
            if (u.randx != 0.0) {
                prngSeed(seedKey(X + 5.0, u.negativeKeys), seedKey(Y + 10.0, u.negativeKeys), 0u);
                rxi = (prngNext() * u.randx) * 0.5;
                prngSeed(seedKey((X + 1.0) + 5.0, u.negativeKeys), seedKey(Y + 10.0, u.negativeKeys), 0u);
                rxs = (prngNext() * u.randx) * 0.5;
            }
            if (u.randy != 0.0) {
                prngSeed(3u, seedKey(Y + 10.0, u.negativeKeys), 0u);
                ryi = (prngNext() * u.randy) * 0.5;
                prngSeed(3u, seedKey((Y + 1.0) + 10.0, u.negativeKeys), 0u);
                rys = (prngNext() * u.randy) * 0.5;
            }
            precise float dx = 0.5 * ((rxs + 1.0) - rxi);
            precise float dy = 0.5 * ((rys + 1.0) - ryi);
            cCx[n] = ((X + shift) + rxi) + dx;
            cCy[n] = (Y + ryi) + dy;
            cDx[n] = dx;
            cDy[n] = dy;
        }
    }
}

void putCross(int n, float fix, float fiy, float numx, float numy, float hx, float hy, float Dn) {
    precise float cx = fix + numx / Dn;
    precise float cy = fiy + numy / Dn;
    precise float dx = hx / Dn;
    precise float dy = hy / Dn;
    cCx[n] = cx;
    cCy[n] = cy;
    cDx[n] = dx;
    cDy[n] = dy;
}

// §4.3 paved: CROSS basket-weave, of the sub-square (qx, qy) of cell (ix, iy).
void paved(int ix, int iy, int qx, int qy) {
    int Nx = u.Nx;
    float Dn = float(2 * Nx);
    precise float h = float(Nx) * 0.5;
    float fix = float(ix), fiy = float(iy);
    bool first = qy <= qx && qx <= qy + Nx - 1;
    bool second = qy - 2 * Nx <= qx && qx <= qy + Nx - 1 - 2 * Nx;
    if (first || second) {
        int rx = first ? qy : qy - 2 * Nx;
        int ry = qy;
        for (int i = 0; i < 3; ++i) {
            putCross(3 * i, fix, fiy, float(rx + (i - 1)) + h, float(ry + (i - 1)) + 0.5, h, 0.5, Dn);
            putCross(3 * i + 1, fix, fiy, float(rx + (i - 2)) + 0.5, float(ry + (i - 1)) + h, 0.5, h, Dn);
            putCross(3 * i + 2, fix, fiy, float(rx + (i - 1) + Nx) + 0.5, float(ry + i) - h, 0.5, h, Dn);
        }
    } else {
        int rx = qx;
        int ry = (qx + 1 <= qy && qy <= qx + Nx) ? qx + 1 : qx + 1 - 2 * Nx;
        for (int i = 0; i < 3; ++i) {
            putCross(3 * i, fix, fiy, float(rx + (i - 1)) + 0.5, float(ry + (i - 1)) + h, 0.5, h, Dn);
            putCross(3 * i + 1, fix, fiy, float(rx + (i - 1)) + h, float(ry + (i - 2)) + 0.5, h, 0.5, Dn);
            putCross(3 * i + 2, fix, fiy, float(rx + (i - 1)) - h, float(ry + (i - 1) + (Nx - 1)) + 0.5, h, 0.5, Dn);
        }
    }
}

void putBisquare(int n, float fix, float fiy, int gx, int gy, float hh) {
    precise float cx = (fix + float(gx) / 5.0) + hh;
    precise float cy = (fiy + float(gy) / 5.0) + hh;
    cCx[n] = cx;
    cCy[n] = cy;
    cDx[n] = hh;
    cDy[n] = hh;
}

// §4.4 paveb: BISQUARE, of the fifth (qx, qy) of cell (ix, iy).
void paveb(int ix, int iy, int qx, int qy) {
    float fix = float(ix), fiy = float(iy);
    const float kBig = 1.0 / 5.0, kSmall = 0.5 / 5.0;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            int bx = -2 + 2 * i + j, by = 1 - i + 2 * j;
            if (bx <= qx && qx <= bx + 1 && by <= qy && qy <= by + 1) {
                putBisquare(0, fix, fiy, bx - 3 + 0 + 1, by - 1 + 2 - 0, kBig);  // (a,b) = (0,1)
                putBisquare(1, fix, fiy, bx - 3 + 2 + 0, by - 1 + 0 - 1, kBig);  // (1,0)
                putBisquare(2, fix, fiy, bx - 3 + 2 + 1, by - 1 + 2 - 1, kBig);  // (1,1)
                putBisquare(3, fix, fiy, bx - 3 + 2 + 2, by - 1 + 4 - 1, kBig);  // (1,2)
                putBisquare(4, fix, fiy, bx - 3 + 4 + 1, by - 1 + 2 - 2, kBig);  // (2,1)
                putBisquare(5, fix, fiy, bx - 1, by, kSmall);
                putBisquare(6, fix, fiy, bx, by + 2, kSmall);
                putBisquare(7, fix, fiy, bx + 2, by + 1, kSmall);
                putBisquare(8, fix, fiy, bx + 1, by - 1, kSmall);
                return;
            }
        }
    }
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 2; ++j) {
            if (qx == 2 * i + j && qy == 2 + 2 * j - i) {
                putBisquare(0, fix, fiy, qx, qy, kSmall);
                putBisquare(1, fix, fiy, qx - 2, qy + 1, kSmall);
                putBisquare(2, fix, fiy, qx + 1, qy + 2, kSmall);
                putBisquare(3, fix, fiy, qx - 1, qy - 2, kSmall);
                putBisquare(4, fix, fiy, qx + 2, qy - 1, kSmall);
                putBisquare(5, fix, fiy, qx - 2, qy - 1, kBig);
                putBisquare(6, fix, fiy, qx - 1, qy + 1, kBig);
                putBisquare(7, fix, fiy, qx + 1, qy, kBig);
                putBisquare(8, fix, fiy, qx, qy - 2, kBig);
                return;
            }
        }
    }
}

// §4.5 pavec: APAVEMENT (Appendix C tables, pptbfApav(t, q·9 + k)), quarter (qx, qy).
void pavec(int ix, int iy, int qx, int qy) {
    const int region[16] = int[16](7, 6, 6, 5, 7, 0, 0, 4, 8, 0, 0, 3, 1, 1, 1, 2);  // [qy·4 + qx]
    int q = region[qy * 4 + qx];
    for (int k = 0; k < 9; ++k) {
        precise float dx = pptbfApav(0, q * 9 + k) / 4.0;
        precise float dy = pptbfApav(1, q * 9 + k) / 4.0;
        precise float cx = (float(ix) + pptbfApav(2, q * 9 + k) / 4.0) + dx;
        precise float cy = (float(iy) + pptbfApav(3, q * 9 + k) / 4.0) + dy;
        cCx[k] = cx;
        cCy[k] = cy;
        cDx[k] = dx;
        cDy[k] = dy;
    }
}

// Sub-squares per cell side that the base tessellation branches on (§4.3–4.5; 1 = none).
// CROSS: qx = trunc(fx·2Nx) can reach 2Nx when fx rounds to 1, hence 2Nx + 1 slots.
int pavementSubdivision() {
    if (u.base == BASE_CROSS) return 2 * u.Nx + 1;
    if (u.base == BASE_BISQUARE) return 5;
    if (u.base == BASE_APAVEMENT) return 4;
    return 1;
}

// Tessellation key of (x, y): the cell (ix, iy) and the sub-square (qx, qy) that the base
// tessellation of §4.2–4.5 branches on. Everything distribute() computes depends on the key
// only, so a point set can be computed once per key (pptbf_cells.comp) and shared.
// BISQUARE clamps qx, qy to 4 (REF leaves the cells unset when fx·5 rounds to 5), APAVEMENT to 3.
ivec4 pavementKey(float x, float y) {
    int ix = int(floor(x)), iy = int(floor(y));
    if (u.base != BASE_CROSS && u.base != BASE_BISQUARE && u.base != BASE_APAVEMENT) return ivec4(ix, iy, 0, 0);
    precise float fx = x - float(ix);
    precise float fy = y - float(iy);
    if (u.base == BASE_CROSS) return ivec4(ix, iy, int(fx * float(2 * u.Nx)), int(fy * float(2 * u.Nx)));
    if (u.base == BASE_BISQUARE) return ivec4(ix, iy, min(int(fx * 5.0), 4), min(int(fy * 5.0), 4));
    return ivec4(ix, iy, min(int(fx * 4.0), 3), min(int(fy * 4.0), 3));
}

// The square of model coordinates whose pavementKey is `key`: (x0, y0, side).
vec3 keyDomain(ivec4 key) {
    float side = 1.0;
    if (u.base == BASE_CROSS) side = 1.0 / float(2 * u.Nx);
    else if (u.base == BASE_BISQUARE) side = 0.2;
    else if (u.base == BASE_APAVEMENT) side = 0.25;
    return vec3(float(key.x) + float(key.z) * side, float(key.y) + float(key.w) * side, side);
}

// §4.1 base tessellation of a key, into cC*/cD*.
void pavementOfKey(ivec4 key) {
    if (u.base == BASE_CROSS) paved(key.x, key.y, key.z, key.w);
    else if (u.base == BASE_BISQUARE) paveb(key.x, key.y, key.z, key.w);
    else if (u.base == BASE_APAVEMENT) pavec(key.x, key.y, key.z, key.w);
    else pave(key.x, key.y);
}

// §4.1 base tessellation around (x, y).
void pavement(float x, float y) { pavementOfKey(pavementKey(x, y)); }

void pushG(float px, float py, float cx, float cy, float dx, float dy) {
    if (gN >= PPTBF_MAX_POINTS) return;
    gPx[gN] = px; gPy[gN] = py; gCx[gN] = cx; gCy[gN] = cy; gDx[gN] = dx; gDy[gN] = dy;
    ++gN;
}

// §4.6 pointset: random subdivision and jittered points of the 9 cells, into the G set.
void pointset() {
    const float J = 0.9;
    gN = 0;
    for (int k = 0; k < 9; ++k) {
        float cx = cCx[k], cy = cCy[k], dx = cDx[k], dy = cDy[k];
        prngSeed(cellKey(cx * 15.0) + 10u, cellKey(cy * 10.0) + 3u, 0u);
        precise float sub = prngNext() * 0.5 + 0.5;
        precise float dif = abs(dx - dy);
        precise float cutx, cuty;
        int kind;  // 0 Q, 1 X, 2 Y, 3 single
        if (dif < 0.1 && sub < u.psub) {
            cutx = 0.5 + (0.2 * prngNext()) * J;
            cuty = 0.5 + (0.2 * prngNext()) * J;
            kind = 0;
        } else if (dx > dy + 0.1 && sub < u.psub) {
            cutx = 0.4 + 0.2 * (prngNext() * 0.5 + 0.5);
            cuty = 1.0;
            kind = 1;
        } else if (dy > dx + 0.1 && sub < u.psub) {
            cutx = 1.0;
            cuty = 0.4 + 0.2 * (prngNext() * 0.5 + 0.5);
            kind = 2;
        } else {
            precise float px = cx + (dx * prngNext()) * J;
            precise float py = cy + (dy * prngNext()) * J;
            pushG(px, py, cx, cy, dx, dy);
            continue;
        }
        int nsub = kind == 0 ? 4 : 2;
        for (int s = 0; s < nsub; ++s) {
            int a = kind == 0 ? (s & 1) : (kind == 1 ? s : 0);
            int b = kind == 0 ? (s >> 1) : (kind == 2 ? s : 0);
            precise float hx = a == 0 ? ((cutx * 2.0) * dx) * 0.5 : (((1.0 - cutx) * 2.0) * dx) * 0.5;
            precise float hy = b == 0 ? ((cuty * 2.0) * dy) * 0.5 : (((1.0 - cuty) * 2.0) * dy) * 0.5;
            precise float ncx = a == 0 ? (cx - dx) + hx : ((cx - dx) + ((cutx * 2.0) * dx)) + hx;
            precise float ncy = b == 0 ? (cy - dy) + hy : ((cy - dy) + ((cuty * 2.0) * dy)) + hy;
            precise float px = ncx + (hx * prngNext()) * J;
            precise float py = ncy + (hy * prngNext()) * J;
            pushG(px, py, ncx, ncy, hx, hy);
        }
    }
}

// §4.8 relax: repulsion from the 3 nearest points (Jacobi), on the G set, parent cell B.
void relax(int nrelax, float bx, float by, float bdx, float bdy) {
    float mx[PPTBF_MAX_POINTS], my[PPTBF_MAX_POINTS];
    precise float left = bx - bdx, right = bx + bdx, bottom = by - bdy, top = by + bdy;
    for (int it = 0; it < nrelax; ++it) {
        for (int k = 0; k < gN; ++k) {
            float px = gPx[k], py = gPy[k];
            mx[k] = px;
            my[k] = py;
            if (!(left <= px && px <= right && bottom <= py && py <= top)) continue;
            float d1 = 100000.0, d2 = 100000.0, d3 = 100000.0;
            int i1 = 0, i2 = 0, i3 = 0;
            for (int j = 0; j < gN; ++j) {
                if (j == k) continue;
                float d = len2(gPx[j] - px, gPy[j] - py);
                if (d < d1) {
                    d3 = d2; i3 = i2; d2 = d1; i2 = i1; d1 = d; i1 = j;
                } else if (d < d2) {
                    d3 = d2; i3 = i2; d2 = d; i2 = j;
                } else if (d < d3) {
                    d3 = d; i3 = j;
                }
            }
            int idx[3] = int[3](i1, i2, i3);
            precise float tx[3], ty[3];
            for (int s = 0; s < 3; ++s) {
                precise float vx = gPx[idx[s]] - px;
                precise float vy = gPy[idx[s]] - py;
                precise float nn = len2(vx, vy);
                if (nn == 0.0) nn = 1.0;
                tx[s] = (vx / nn) / nn;
                ty[s] = (vy / nn) / nn;
            }
            precise float dirx = (tx[0] + tx[1]) + tx[2];
            precise float diry = (ty[0] + ty[1]) + ty[2];
            precise float L = len2(dirx, diry);
            if (L == 0.0) L = 1.0;
            precise float nx = px - (dirx / L) * 0.05;
            precise float ny = py - (diry / L) * 0.05;
            nx = max(nx, (gCx[k] - gDx[k]) + 0.05);
            if (nx > (gCx[k] + gDx[k]) - 0.05) nx = (gCx[k] + gDx[k]) - 0.05;
            ny = max(ny, (gCy[k] - gDy[k]) + 0.05);
            if (ny > by + bdy) ny = (gCy[k] + gDy[k]) - 0.05;  // parent's top edge (REF)
            mx[k] = nx;
            my[k] = ny;
        }
        for (int k = 0; k < gN; ++k) {
            gPx[k] = mx[k];
            gPy[k] = my[k];
        }
    }
}

// §4.7 the jitter blend of the P set (distribute's last step): pP* hold the points at jitter 1 (a
// transition side's per-key cache stores them so, shaders/pptbf_side.comp) and leave at u.jitter;
// with PPTBF_SEED_POSITIONS, pS* get them at u.seedJitter.
void jitterPointSet() {
    float jit = u.jitter;
    for (int k = 0; k < pN; ++k) {
#ifdef PPTBF_SEED_POSITIONS
        float sj = u.seedJitter;
        precise float sx = (pPx[k] * sj) + (pCx[k] * (1.0 - sj));
        precise float sy = (pPy[k] * sj) + (pCy[k] * (1.0 - sj));
        pSx[k] = sx;
        pSy[k] = sy;
#endif
        precise float px = (pPx[k] * jit) + (pCx[k] * (1.0 - jit));
        precise float py = (pPy[k] * jit) + (pCy[k] * (1.0 - jit));
        pPx[k] = px;
        pPy[k] = py;
    }
}

// §4.7 distribute: point list (P set) of a tessellation key, optional relaxation, jitter blend.
void distributeKey(ivec4 key) {
    pavementOfKey(key);
    pN = 0;
    if (u.nrelax == 0) {
        pointset();
        for (int k = 0; k < gN; ++k) {
            pPx[k] = gPx[k]; pPy[k] = gPy[k]; pCx[k] = gCx[k]; pCy[k] = gCy[k]; pDx[k] = gDx[k]; pDy[k] = gDy[k];
        }
        pN = gN;
    } else {
        float bCx[9], bCy[9], bDx[9], bDy[9];
        for (int k = 0; k < 9; ++k) {
            bCx[k] = cCx[k]; bCy[k] = cCy[k]; bDx[k] = cDx[k]; bDy[k] = cDy[k];
        }
        for (int k = 0; k < 9; ++k) {
            pavement(bCx[k], bCy[k]);
            pointset();
            relax(u.nrelax, bCx[k], bCy[k], bDx[k], bDy[k]);
            precise float left = bCx[k] - bDx[k], right = bCx[k] + bDx[k];
            precise float bottom = bCy[k] - bDy[k], top = bCy[k] + bDy[k];
            for (int i = 0; i < gN && pN < PPTBF_MAX_POINTS; ++i) {
                if (left <= gPx[i] && gPx[i] <= right && bottom <= gPy[i] && gPy[i] <= top) {
                    pPx[pN] = gPx[i]; pPy[pN] = gPy[i]; pCx[pN] = gCx[i]; pCy[pN] = gCy[i];
                    pDx[pN] = gDx[i]; pDy[pN] = gDy[i];
                    ++pN;
                }
            }
        }
    }
    jitterPointSet();
}

// §4.7 distribute at (x, y).
void distribute(float x, float y) { distributeKey(pavementKey(x, y)); }

// §4.9 cellDistance cd(q, k; pn, λ) on the P set.
float cellDistance(int k, float qx, float qy, float pn, float larp) {
    precise float ddx = qx - pPx[k];
    precise float ddy = qy - pPy[k];
    precise float ex = ddx < 0.0 ? (-ddx) / ((pPx[k] - pCx[k]) + pDx[k]) : ddx / ((pCx[k] + pDx[k]) - pPx[k]);
    precise float ey = ddy < 0.0 ? (-ddy) / ((pPy[k] - pCy[k]) + pDy[k]) : ddy / ((pCy[k] + pDy[k]) - pPy[k]);
    precise float lp = pnorm(ddx, ddy, pn);
    precise float r = ((1.0 - larp) * lp) + (larp * (ex > ey ? ex : ey));
    return r;
}

// §4.11 cclosest: argmin of cd(q, k; 2, λ), first minimum wins.
int cclosest(float qx, float qy, float larp) {
    int best = 0;
    float bd = cellDistance(0, qx, qy, 2.0, larp);
    for (int k = 1; k < pN; ++k) {
        float d = cellDistance(k, qx, qy, 2.0, larp);
        if (bd > d) {
            bd = d;
            best = k;
        }
    }
    return best;
}

// §4.11 celldist: distance from point k to its cell border along the ray from p_k through s.
float celldist(int k, float sx, float sy, float larp) {
    precise float delta = 0.2;
    precise float qx, qy, vx, vy;
    int count;
    do {
        qx = sx;
        qy = sy;
        vx = pPx[k] - qx;
        vy = pPy[k] - qy;
        precise float L = len2(vx, vy);
        if (L < 0.001) return 0.0;
        vx = vx * (delta / L);
        vy = vy * (delta / L);
        vx = -vx;
        vy = -vy;
        count = 0;
        int n;
        do {
            qx = qx + vx;
            qy = qy + vy;
            n = cclosest(qx, qy, larp);
            count = count + 1;
        } while (n == k && count < 100);
        delta = delta / 2.0;
    } while (count == 100 && delta >= 0.01);
    precise float ax = qx - vx, ay = qy - vy;
    precise float midx = (ax + qx) / 2.0, midy = (ay + qy) / 2.0;
    for (int it = 0; it < 5; ++it) {
        if (cclosest(midx, midy, larp) == k) {
            ax = midx;
            ay = midy;
        } else {
            qx = midx;
            qy = midy;
        }
        midx = (ax + qx) / 2.0;
        midy = (ay + qy) / 2.0;
    }
    return len2(pPx[k] - midx, pPy[k] - midy);
}

#endif
