// PPTBF feature function (docs/pptbf-spec.md §6), mirroring engine/pptbf/reference.cpp.
#ifndef PPTBF_FEATURE_GLSL
#define PPTBF_FEATURE_GLSL

// §6.2 stringedGabor: returns (ff, G, dwin) of one kernel.
vec3 stringedGabor(float ddx, float ddy, float angle, float sigma) {
    precise float ca = cos(-angle), sa = sin(-angle);
    precise float xp = (ddx * ca) + (ddy * sa);
    precise float y0 = ((-ddx) * sa) + (ddy * ca);
    precise float yp = y0 / u.pow2aniso;
    precise float d2 = pnorm(xp, yp, PPTBF_FNORM);
    if (PPTBF_FNORM > 2.0) d2 = ((PPTBF_FNORM - 2.0) * max(abs(xp), abs(yp))) + ((1.0 - (PPTBF_FNORM - 2.0)) * d2);
    precise float ff = 1.0;
    if (PPTBF_FREQ_NONZERO) {
        precise float r = sqrt((((xp * xp) * u.curvature) * u.curvature) + (yp * yp));
        ff = 0.5 + 0.5 * cos((kPiF * float(u.freq)) * r);
        ff = pow(ff, u.thickExp);
    }
    precise float dist = d2 / (u.footprint / sigma);
    return vec3(ff, exp(-dist), max(0.0, 1.0 - dist));
}

// Shared accumulators of the mixtures 3 and 4 (§6.3).
float mVv, mPmax, mClosest;

// §6.1–6.3 mixture: feature of point k with J kernels (draws, kernels, mixture, phase).
float mixture(int k, int J, float x, float y) {
    float px = pPx[k], py = pPy[k], cx = pCx[k], cy = pCy[k], dx = pDx[k], dy = pDy[k];
    prngSeed(seedKey(PPTBF_SEED_X(k) * 15.0 + 2.0, u.negativeKeys), seedKey(PPTBF_SEED_Y(k) * 15.0 + 5.0, u.negativeKeys), 0u);
    if (PPTBF_MIXTURE == 0) return 1.0;
    precise float feat = PPTBF_MIXTURE >= 5 ? 1.0 : 0.0;
    for (int i = 0; i < J && PPTBF_MIXTURE < 5; ++i) {
        precise float valb = prngNext();
        precise float prior = prngNext() * 0.5 + 0.5;
        precise float lx = cx + (prngNext() * 0.99) * dx;
        precise float ly = cy + (prngNext() * 0.99) * dy;
        lx = (u.correl * px) + ((1.0 - u.correl) * lx);
        ly = (u.correl * py) + ((1.0 - u.correl) * ly);
        precise float ddx = (x - lx) / dx, ddy = (y - ly) / dy;
        precise float angle = u.orientation * prngNext();
        precise float sigma = u.sigcos * (1.0 + ((prngNext() + 1.0) / 2.0) * u.sigcosvar);
        vec3 kr = stringedGabor(ddx, ddy, angle, sigma);
        if (PPTBF_MIXTURE == 1) {
            precise float A = valb < 0.0 ? -0.25 + 0.75 * valb : 0.25 + 0.75 * valb;
            feat = feat + (kr.x * A) * kr.y;
        } else if (PPTBF_MIXTURE == 2) {
            feat = feat + kr.x * kr.y;
        } else if (PPTBF_MIXTURE == 3) {
            if (mPmax < prior && kr.z > 0.0 && kr.x > 0.5) {
                mPmax = prior;
                mVv = (2.0 * (kr.x - 0.5)) * kr.y;
            }
        } else if (PPTBF_MIXTURE == 4) {
            precise float w = kr.x * kr.y;
            if (mClosest < w) {
                mVv = w;
                mClosest = w;
            }
        }
    }
    if (PPTBF_MIXTURE == 1) feat = 0.5 * feat + 0.5;
    if (PPTBF_MIXTURE == 2) feat = feat / float(max(u.jmax / 2, 1));
    feat = ((feat * u.cosPhase) * u.cosPhase) + (((1.0 - feat) * u.sinPhase) * u.sinPhase);
    return feat;
}

#endif
