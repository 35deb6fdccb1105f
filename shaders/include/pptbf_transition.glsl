// Interpolation of two PPTBFs A and B at t ∈ [0, 1] (paper §5.2; docs/transitions.md), mirroring
// the transition section of engine/pptbf/reference.cpp. Needs the PPTBF_BATCH form of the
// inputs (a global `u` the caller sets) and the shared math (pptbf_*.glsl); run one side at a
// time by shaders/pptbf_side.comp.
//   seeds       the draws keyed by a point's position (J, α0, ℓ, the kernels) use the point at
//               the side's own jitter (pSx), the geometry the point at the interpolated jitter:
//               otherwise every point would redraw its kernels each time its moving position
//               crosses a key boundary (seams across a linear map)
//   floats      interpolated linearly, then used by both sides (a value A and B share is kept
//               exactly); the constants derived from them (exp(−σ), 2^η, cos/sin of the phase,
//               1/(τ + 1e−4)) are the host's at t = 0 and t = 1, recomputed in between
//   tiling      each side runs its own point process at its own model coordinates; the nearest
//               ordered distance D_0 = min_r rp_r is interpolated, D_0(t) = (1 − t)·D_0^A + t·D_0^B,
//               and every radius of a side moves with it (rp_r + D_0(t) − D_0^side), so the ranks
//               keep their gaps and two ranks that swap change nothing (continuous)
//   shape       each side's own profile and cellular value
//   mixture, J  each side's features with its own kernels (J_A, J_B); the two values interpolated
//               = the kernels' amplitudes interpolated, the surplus kernels of the larger J faded
//               linearly to 0
//   label       ℓ interpolated, (1 − t)·ℓ_A + t·ℓ_B: continuous (a switch at t = 0.5 would cut
//               every cell along one line of the map); its regions follow both sides' cells
#ifndef PPTBF_TRANSITION_GLSL
#define PPTBF_TRANSITION_GLSL
#include "transition_blend.glsl"
#include "pptbf_transition_uniforms.glsl"

// Per side (0 = A, 1 = B): model coordinates, neighbour count, label, cellular value, nearest
// radius D_0, and per rank r its window radius and kernel count.
vec2 tQ[2];
int tNpp[2];
float tLabel[2], tCv[2], tD0[2];
float tRp[2][PPTBF_MAX_NEIGHBOURS];
int tJ[2][PPTBF_MAX_NEIGHBOURS];

// §4–§5.3 the geometry of side s at model coordinates q (u = that side's uniforms) from the
// side's point set the caller left in pP* (cached or distributed); ranks it into mink.
void transitionGeometry(int s, vec2 q) {
    tQ[s] = q;
    tNpp[s] = 0;
    tLabel[s] = 0.0;
    tCv[s] = 0.0;
    tD0[s] = 0.0;
    if (pN == 0) return;
    int npp = rankNeighbours(q.x, q.y);
    tNpp[s] = npp;
    int k0 = mink[0];
    seedPointDraws(k0);
    precise float label = 0.5 * prngNext() + 0.5;
    tLabel[s] = max(label, 0.0);
    if (PPTBF_CELLULAR && u.wblend != 0.0) tCv[s] = cellularWindow(k0, q.x, q.y, pointSectorRotation(k0));
    for (int r = 0; r < npp; ++r) {
        int k = mink[r];
        pointSectorRotation(k);
        tJ[s][r] = u.jmin + int(float(u.jmax - u.jmin) * (0.5 * prngNext() + 0.5));
        tRp[s][r] = windowRadius(q.x - pPx[k], q.y - pPy[k]);
        tD0[s] = r == 0 ? tRp[s][r] : min(tD0[s], tRp[s][r]);
    }
}

// Side s's window weights W_r (§5.2–5.4, u = its uniforms): its own cellular value (0 on its own
// cell borders, so the feature that changes there is unweighted: continuous), and its radii moved
// with the interpolated nearest ordered distance: rp_r + shift, shift = D_0(t) − D_0 of the side.
float tW[PPTBF_MAX_NEIGHBOURS];
void transitionWindows(int s, float shift) {
    precise float c1 = 0.0;
    if (PPTBF_CELLULAR && u.wblend != 0.0)
        c1 = (u.wblend * (exp((tCv[s] - 1.0) * u.sigwcell) - u.expSig)) / (1.0 - u.expSig);
    for (int r = 0; r < tNpp[s]; ++r) {
        precise float rp = tRp[s][r] + shift;
        precise float gw = windowProfile(rp);
        precise float cr = r == 0 ? c1 : 0.0;
        precise float c2 = (1.0 - u.wblend) * gw;
        tW[r] = cr + c2;
    }
}

// §6, §5.5 side s's value under its windows tW (u = its uniforms, its points at mink).
float transitionValue(int s) {
    int npp = tNpp[s];
    if (npp == 0) return 0.0;
    vec2 q = tQ[s];
    mVv = 0.0;
    mPmax = -1.0;
    mClosest = -100.0;
    precise float winsum = 0.0;
    bool selecting = PPTBF_MIXTURE == 3 || PPTBF_MIXTURE == 4;
    for (int r = 0; r < npp; ++r) {
        precise float W = tW[r];
        winsum = winsum + W;
        if (!selecting && W == 0.0) continue;
        precise float feat = mixture(mink[r], tJ[s][r], q.x, q.y);
        if (!selecting) mVv = mVv + W * feat;
    }
    precise float vv = mVv;
    if (!selecting && PPTBF_SHAPE == 0 && winsum > 0.0) vv = vv / winsum;
    return max(vv, 0.0);
}

#endif
