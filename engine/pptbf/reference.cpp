// C++ reference of the per-pixel PPTBF. Every expression keeps the spec's parenthesization and
// is evaluated in f32 (the library is built with -ffp-contract=off: no fused multiply-add).
// Comments cite docs/pptbf-spec.md sections. The GLSL port (shaders/include/pptbf_*.glsl) mirrors
// these functions one by one, with the same names.
#include "engine/pptbf/reference.h"
#include "engine/pptbf/transition.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/tables.h"

namespace spt::pptbf {
namespace {

constexpr float kPiF = 3.14159265358979323846f;  // π_f, the shader's M_PI float literal (§0)
constexpr int kMaxPoints = 40;                   // 9 cells × 4 sub-cells, + margin for relaxation
constexpr int kMaxNeighbours = 18;               // §4.10

// ---------------------------------------------------------------------------------------------
// Per-file constants: the host → uniform conversions of §1.2 and §4.1.

enum class Base { Regular, Irregular, IrregularX, Cross, Bisquare, Apavement };

struct Model {
    int tiling;
    Base base;
    float psub;      // §4.1 subdivision probability
    int D;           // §4.2 row-shift divisor
    int Nx;          // §4.3 CROSS brick length
    int nrelax;      // §4.8 iterations
    float randx, randy;  // §4.2 boundary randomness
    float jitter;
    float seedJitter;    // the jitter of the positions that key the draws (a transition side's own)
    float zoom;          // §2.1 f32(400)/f32(R)
    float cosA, sinA;    // §2.5 cos(−α), sin(−α)
    float rescalex;
    float A0, Gt, Ft;
    int shape;
    float footprint;     // §5.2 F, ×0.4 for id ≥ 10
    float expFoot;       // exp(−2·F)
    float dalpha;        // §5.1 Δα = 2π_f / pow(2, nexp)
    float larp, wnorm, wsmooth, wblend, sigwcell;
    float expSig;        // exp(−1·σ)
    int mixture;
    float fnorm, correl, pow2aniso;
    int jmin, jmax;
    float sigcos, sigcosvar;
    int freq;
    float cosPhase, sinPhase;
    float thickExp;      // 1/(0.0001 + τ)
    float curvature;
    float orientation;   // θ = orientation·π
    NegativeKeys negativeKeys;
};

Model makeModel(const Params& p, const ReferenceOptions& opt) {
    Model m{};
    m.tiling = p.tilingType();
    struct Row { Base base; float psub; int D; int Nx; int nrelax; };
    static constexpr Row kTilings[18] = {
        {Base::Regular, 0.0f, 1, 0, 0},     {Base::Regular, 0.5f, 1, 0, 0},  {Base::Regular, 1.0f, 1, 0, 5},
        {Base::Regular, 0.5f, 1, 0, 5},     {Base::Regular, 0.0f, 2, 0, 0},  {Base::Regular, 0.0f, 3, 0, 0},
        {Base::Irregular, 0.0f, 1, 0, 0},   {Base::Irregular, 0.5f, 1, 0, 0},
        {Base::IrregularX, 0.0f, 1, 0, 0},  {Base::IrregularX, 0.5f, 1, 0, 0},
        {Base::Cross, 0.0f, 1, 2, 0},       {Base::Cross, 0.5f, 1, 2, 0},    {Base::Cross, 0.0f, 1, 3, 0},
        {Base::Cross, 0.5f, 1, 3, 0},       {Base::Bisquare, 0.0f, 1, 0, 0}, {Base::Bisquare, 0.5f, 1, 0, 0},
        {Base::Apavement, 0.0f, 1, 0, 0},   {Base::Apavement, 0.5f, 1, 0, 0},
    };
    const Row& r = kTilings[(m.tiling >= 0 && m.tiling < 18) ? m.tiling : 0];  // other → id 0
    m.base = r.base;
    m.psub = r.psub;
    m.D = r.D;
    m.Nx = r.Nx;
    m.nrelax = r.nrelax;
    m.randx = (m.base == Base::Irregular || m.base == Base::IrregularX) ? 0.8f : 0.0f;
    m.randy = m.base == Base::Irregular ? 0.8f : 0.0f;
    m.jitter = p.jitter();
    m.seedJitter = m.jitter;
    m.zoom = kRefImageSize / static_cast<float>(p.resolution());
    const float alpha = p.rotationRadians();
    m.cosA = std::cos(-alpha);
    m.sinA = std::sin(-alpha);
    m.rescalex = p.aspectRatio();
    m.A0 = p.turbulenceAmplitude();
    m.Gt = p.turbulenceGain();
    m.Ft = p.turbulenceFrequency();
    m.shape = p.windowShape();
    static constexpr float kFootprint[4] = {1.5f, 1.0f, 1.0f, 1.0f};
    m.footprint = kFootprint[std::clamp(m.shape, 0, 3)];
    if (m.tiling >= 10) m.footprint = m.footprint * 0.4f;
    m.expFoot = std::exp(-2.0f * m.footprint);
    const uint32_t nexp = static_cast<uint32_t>(static_cast<int>(p.windowArity() + 0.5f));
    m.dalpha = (2.0f * kPiF) / std::pow(2.0f, static_cast<float>(nexp));
    m.larp = p.windowLarp();
    m.wnorm = p.windowNorm();
    m.wsmooth = p.windowSmoothness();
    m.wblend = p.windowBlend();
    m.sigwcell = p.windowSigwcell();
    m.expSig = std::exp(-1.0f * m.sigwcell);
    m.mixture = p.featureMixture();
    m.fnorm = p.featureNorm();
    m.correl = p.featureWinfeatcorrel();
    m.pow2aniso = std::pow(2.0f, p.featureAniso());
    m.jmin = p.featureMinKernels();
    m.jmax = p.featureMaxKernels();
    m.sigcos = p.featureSigcos();
    m.sigcosvar = p.featureSigcosvar();
    m.freq = p.featureFrequency();
    const float phase = p.featurePhaseRadians();
    m.cosPhase = std::cos(phase);
    m.sinPhase = std::sin(phase);
    m.thickExp = 1.0f / (0.0001f + p.featureThickness());
    m.curvature = p.featureCurvature();
    m.orientation = p.featureOrientationRadians();
    m.negativeKeys = opt.negativeKeys;
    return m;
}

// ---------------------------------------------------------------------------------------------
// §3: PRNG and noise.

// §3.6: u32(v) of a float seed key (REF converts the f32 expression directly; UB for v < 0).
// Non-negative values truncate as in REF; negative ones follow NegativeKeys (see reference.h).
uint32_t seedKey(float v, NegativeKeys mode) {
    if (v >= 0.0f) return v < 4294967040.0f ? static_cast<uint32_t>(v) : 0xFFFFFFFFu;
    if (mode == NegativeKeys::Reference || !(v > -2147483520.0f))  // also NaN
        return v > -1.0f ? 0u : 0xFFFFFFFFu;
    return static_cast<uint32_t>(static_cast<int32_t>(std::floor(v)));
}

// §4.2 row shift numerator trunc(Y) mod D: mathematical mod (Periodic) or C's % (Reference).
int rowShiftMod(float Y, int D, NegativeKeys mode) {
    const int iy = static_cast<int>(Y);
    const int r = iy % D;
    return (mode == NegativeKeys::Periodic && r < 0) ? r + D : r;
}

// §4.6: u32(trunc(floor(v))): through a signed integer, so negative values wrap (defined).
uint32_t cellKey(float v) {
    const float f = std::floor(v);
    if (!(std::fabs(f) < 2147483520.0f)) return 0u;
    return static_cast<uint32_t>(static_cast<int32_t>(f));
}

// GLSL mix (§0): a·(1−t) + b·t.
float mixf(float a, float b, float t) { return (a * (1.0f - t)) + (b * t); }

// Euclidean length sqrt((x·x) + (y·y)).
float len2(float x, float y) { return std::sqrt((x * x) + (y * y)); }

// pow(pow(|a|, n) + pow(|b|, n), 1/n); n = 1 and n = 2 by exact shortcuts (powf is correctly
// rounded there: pow(a, 2) = a·a, pow(s, 0.5) = sqrt(s)).
float pnorm(float a, float b, float n) {
    a = std::fabs(a);
    b = std::fabs(b);
    if (n == 2.0f) return std::sqrt((a * a) + (b * b));
    if (n == 1.0f) return a + b;
    return std::pow(std::pow(a, n) + std::pow(b, n), 1.0f / n);
}

// ---------------------------------------------------------------------------------------------
// §4: point process.

struct Cells {  // 9 rectangles: centre (cx, cy), half-size (dx, dy)
    float cx[9], cy[9], dx[9], dy[9];
};

struct Points {  // feature points: position p, sub-cell centre c, sub-cell half-size d
    int n = 0;
    float px[kMaxPoints], py[kMaxPoints], cx[kMaxPoints], cy[kMaxPoints], dx[kMaxPoints], dy[kMaxPoints];
    float sx[kMaxPoints], sy[kMaxPoints];  // seed positions: the points at Model::seedJitter (= px, py when plain)
};

// §4.2 pave: REGULAR / IRREGULAR / IRREGULARX (rows shifted by (trunc(Y) mod D)/D).
void pave(const Model& m, float x, float y, Cells& out) {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    Prng g;
    for (int jr = -1; jr <= 1; ++jr) {
        for (int ic = -1; ic <= 1; ++ic) {
            const int n = 3 * (jr + 1) + (ic + 1);
            const float X = static_cast<float>(ix) + static_cast<float>(ic);
            const float Y = static_cast<float>(iy) + static_cast<float>(jr);
            const float shift = static_cast<float>(rowShiftMod(Y, m.D, m.negativeKeys)) / static_cast<float>(m.D);
            float rxi = 0.0f, ryi = 0.0f, rxs = 0.0f, rys = 0.0f;
            if (m.randx != 0.0f) {  // with rand = 0 each term is (next()·0)·0.5 = ±0: same sums
                g.seed(seedKey(X + 5.0f, m.negativeKeys), seedKey(Y + 10.0f, m.negativeKeys), 0);
                rxi = (g.next() * m.randx) * 0.5f;
                g.seed(seedKey((X + 1.0f) + 5.0f, m.negativeKeys), seedKey(Y + 10.0f, m.negativeKeys), 0);
                rxs = (g.next() * m.randx) * 0.5f;
            }
            if (m.randy != 0.0f) {
                g.seed(3, seedKey(Y + 10.0f, m.negativeKeys), 0);
                ryi = (g.next() * m.randy) * 0.5f;
                g.seed(3, seedKey((Y + 1.0f) + 10.0f, m.negativeKeys), 0);
                rys = (g.next() * m.randy) * 0.5f;
            }
            const float dx = 0.5f * ((rxs + 1.0f) - rxi);
            const float dy = 0.5f * ((rys + 1.0f) - ryi);
            out.cx[n] = ((X + shift) + rxi) + dx;
            out.cy[n] = (Y + ryi) + dy;
            out.dx[n] = dx;
            out.dy[n] = dy;
        }
    }
}

// §4.3 paved: CROSS, basket-weave of 1×Nx bricks in a 2Nx×2Nx sub-grid.
void paved(const Model& m, float x, float y, Cells& out) {
    const int Nx = m.Nx;
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    const int qx = static_cast<int>(fx * static_cast<float>(2 * Nx));
    const int qy = static_cast<int>(fy * static_cast<float>(2 * Nx));
    const float Dn = static_cast<float>(2 * Nx);
    const float h = static_cast<float>(Nx) * 0.5f;
    const float fix = static_cast<float>(ix), fiy = static_cast<float>(iy);
    auto put = [&](int n, float numx, float numy, float hx, float hy) {
        out.cx[n] = fix + numx / Dn;
        out.cy[n] = fiy + numy / Dn;
        out.dx[n] = hx / Dn;
        out.dy[n] = hy / Dn;
    };
    const bool first = qy <= qx && qx <= qy + Nx - 1;
    const bool second = qy - 2 * Nx <= qx && qx <= qy + Nx - 1 - 2 * Nx;
    if (first || second) {  // horizontal case
        const int rx = first ? qy : qy - 2 * Nx;
        const int ry = qy;
        for (int i = 0; i < 3; ++i) {
            put(3 * i, static_cast<float>(rx + (i - 1)) + h, static_cast<float>(ry + (i - 1)) + 0.5f, h, 0.5f);
            put(3 * i + 1, static_cast<float>(rx + (i - 2)) + 0.5f, static_cast<float>(ry + (i - 1)) + h, 0.5f, h);
            put(3 * i + 2, static_cast<float>(rx + (i - 1) + Nx) + 0.5f, static_cast<float>(ry + i) - h, 0.5f, h);
        }
    } else {  // vertical case
        const int rx = qx;
        const int ry = (qx + 1 <= qy && qy <= qx + Nx) ? qx + 1 : qx + 1 - 2 * Nx;
        for (int i = 0; i < 3; ++i) {
            put(3 * i, static_cast<float>(rx + (i - 1)) + 0.5f, static_cast<float>(ry + (i - 1)) + h, 0.5f, h);
            put(3 * i + 1, static_cast<float>(rx + (i - 1)) + h, static_cast<float>(ry + (i - 2)) + 0.5f, h, 0.5f);
            put(3 * i + 2, static_cast<float>(rx + (i - 1)) - h, static_cast<float>(ry + (i - 1) + (Nx - 1)) + 0.5f, h,
                0.5f);
        }
    }
}

// §4.4 paveb: BISQUARE, 5×5 grid of fifths, squares of side 2/5 and 1/5.
void paveb(float x, float y, Cells& out) {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    // fx·5 can round up to 5.0 (REF leaves the cells uninitialised): clamp to the last column.
    const int qx = std::min(static_cast<int>(fx * 5.0f), 4), qy = std::min(static_cast<int>(fy * 5.0f), 4);
    const float fix = static_cast<float>(ix), fiy = static_cast<float>(iy);
    constexpr float kBig = 1.0f / 5.0f, kSmall = 0.5f / 5.0f;
    int n = 0;
    auto put = [&](int gx, int gy, float hh) {
        out.cx[n] = (fix + static_cast<float>(gx) / 5.0f) + hh;
        out.cy[n] = (fiy + static_cast<float>(gy) / 5.0f) + hh;
        out.dx[n] = hh;
        out.dy[n] = hh;
        ++n;
    };
    for (int i = 0; i < 3; ++i) {  // branch A: inside a big square
        for (int j = 0; j < 3; ++j) {
            const int bx = -2 + 2 * i + j, by = 1 - i + 2 * j;
            if (bx <= qx && qx <= bx + 1 && by <= qy && qy <= by + 1) {
                static constexpr int ab[5][2] = {{0, 1}, {1, 0}, {1, 1}, {1, 2}, {2, 1}};
                for (const auto& e : ab) put(bx - 3 + 2 * e[0] + e[1], by - 1 + 2 * e[1] - e[0], kBig);
                put(bx - 1, by, kSmall);
                put(bx, by + 2, kSmall);
                put(bx + 2, by + 1, kSmall);
                put(bx + 1, by - 1, kSmall);
                return;
            }
        }
    }
    for (int i = 0; i < 3; ++i) {  // branch B: a small square
        for (int j = 0; j < 2; ++j) {
            if (qx == 2 * i + j && qy == 2 + 2 * j - i) {
                put(qx, qy, kSmall);
                put(qx - 2, qy + 1, kSmall);
                put(qx + 1, qy + 2, kSmall);
                put(qx - 1, qy - 2, kSmall);
                put(qx + 2, qy - 1, kSmall);
                put(qx - 2, qy - 1, kBig);
                put(qx - 1, qy + 1, kBig);
                put(qx + 1, qy, kBig);
                put(qx, qy - 2, kBig);
                return;
            }
        }
    }
}

// §4.5 pavec: APAVEMENT, fixed pattern in a 4×4 grid of quarters (Appendix C).
void pavec(float x, float y, Cells& out) {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    const int qx = std::min(static_cast<int>(fx * 4.0f), 3), qy = std::min(static_cast<int>(fy * 4.0f), 3);
    const int q = kApavRegion[qy][qx];
    for (int k = 0; k < 9; ++k) {
        const float dx = kApavSX[q][k] / 4.0f, dy = kApavSY[q][k] / 4.0f;
        out.cx[k] = (static_cast<float>(ix) + kApavDX0[q][k] / 4.0f) + dx;
        out.cy[k] = (static_cast<float>(iy) + kApavDY0[q][k] / 4.0f) + dy;
        out.dx[k] = dx;
        out.dy[k] = dy;
    }
}

// §4.1: base tessellation of the tiling id.
void pavement(const Model& m, float x, float y, Cells& out) {
    switch (m.base) {
        case Base::Cross: paved(m, x, y, out); break;
        case Base::Bisquare: paveb(x, y, out); break;
        case Base::Apavement: pavec(x, y, out); break;
        default: pave(m, x, y, out); break;
    }
}

// §4.6 pointset: random subdivision and jittered points, appended to `pts`.
void pointset(const Model& m, const Cells& cells, Points& pts) {
    constexpr float J = 0.9f;
    Prng g;
    for (int k = 0; k < 9; ++k) {
        const float cx = cells.cx[k], cy = cells.cy[k], dx = cells.dx[k], dy = cells.dy[k];
        const uint32_t kx = cellKey(cx * 15.0f) + 10u;
        const uint32_t ky = cellKey(cy * 10.0f) + 3u;
        g.seed(kx, ky, 0);
        const float sub = g.next() * 0.5f + 0.5f;
        const float dif = std::fabs(dx - dy);
        float cutx, cuty;
        int nsub;
        static constexpr int kQ[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
        static constexpr int kX[2][2] = {{0, 0}, {1, 0}};
        static constexpr int kY[2][2] = {{0, 0}, {0, 1}};
        const int(*order)[2];
        if (dif < 0.1f && sub < m.psub) {  // Q
            cutx = 0.5f + (0.2f * g.next()) * J;
            cuty = 0.5f + (0.2f * g.next()) * J;
            order = kQ;
            nsub = 4;
        } else if (dx > dy + 0.1f && sub < m.psub) {  // X
            cutx = 0.4f + 0.2f * (g.next() * 0.5f + 0.5f);
            cuty = 1.0f;
            order = kX;
            nsub = 2;
        } else if (dy > dx + 0.1f && sub < m.psub) {  // Y
            cutx = 1.0f;
            cuty = 0.4f + 0.2f * (g.next() * 0.5f + 0.5f);
            order = kY;
            nsub = 2;
        } else {  // single point, the cell is its sub-cell
            if (pts.n >= kMaxPoints) continue;
            const int n = pts.n++;
            pts.px[n] = cx + (dx * g.next()) * J;
            pts.py[n] = cy + (dy * g.next()) * J;
            pts.cx[n] = cx;
            pts.cy[n] = cy;
            pts.dx[n] = dx;
            pts.dy[n] = dy;
            continue;
        }
        for (int s = 0; s < nsub; ++s) {
            const int a = order[s][0], b = order[s][1];
            const float hx = a == 0 ? ((cutx * 2.0f) * dx) * 0.5f : (((1.0f - cutx) * 2.0f) * dx) * 0.5f;
            const float hy = b == 0 ? ((cuty * 2.0f) * dy) * 0.5f : (((1.0f - cuty) * 2.0f) * dy) * 0.5f;
            const float ncx = a == 0 ? (cx - dx) + hx : ((cx - dx) + ((cutx * 2.0f) * dx)) + hx;
            const float ncy = b == 0 ? (cy - dy) + hy : ((cy - dy) + ((cuty * 2.0f) * dy)) + hy;
            const float px = ncx + (hx * g.next()) * J;
            const float py = ncy + (hy * g.next()) * J;
            if (pts.n >= kMaxPoints) continue;
            const int n = pts.n++;
            pts.px[n] = px;
            pts.py[n] = py;
            pts.cx[n] = ncx;
            pts.cy[n] = ncy;
            pts.dx[n] = hx;
            pts.dy[n] = hy;
        }
    }
}

// §4.8 relax: repulsion from the 3 nearest points, Jacobi update, clamped to the sub-cell.
void relax(Points& g, int nrelax, float bx, float by, float bdx, float bdy) {
    float mx[kMaxPoints], my[kMaxPoints];
    const float left = bx - bdx, right = bx + bdx, bottom = by - bdy, top = by + bdy;
    for (int it = 0; it < nrelax; ++it) {
        for (int k = 0; k < g.n; ++k) {
            const float px = g.px[k], py = g.py[k];
            mx[k] = px;
            my[k] = py;
            if (!(left <= px && px <= right && bottom <= py && py <= top)) continue;
            float d1 = 100000.0f, d2 = 100000.0f, d3 = 100000.0f;
            int i1 = 0, i2 = 0, i3 = 0;
            for (int j = 0; j < g.n; ++j) {
                if (j == k) continue;
                const float d = len2(g.px[j] - px, g.py[j] - py);
                if (d < d1) {
                    d3 = d2, i3 = i2;
                    d2 = d1, i2 = i1;
                    d1 = d, i1 = j;
                } else if (d < d2) {
                    d3 = d2, i3 = i2;
                    d2 = d, i2 = j;
                } else if (d < d3) {
                    d3 = d, i3 = j;
                }
            }
            const int idx[3] = {i1, i2, i3};
            float tx[3], ty[3];
            for (int s = 0; s < 3; ++s) {
                const float vx = g.px[idx[s]] - px, vy = g.py[idx[s]] - py;
                float nn = len2(vx, vy);
                if (nn == 0.0f) nn = 1.0f;
                tx[s] = (vx / nn) / nn;
                ty[s] = (vy / nn) / nn;
            }
            const float dirx = (tx[0] + tx[1]) + tx[2], diry = (ty[0] + ty[1]) + ty[2];
            float L = len2(dirx, diry);
            if (L == 0.0f) L = 1.0f;
            float nx = px - (dirx / L) * 0.05f;
            float ny = py - (diry / L) * 0.05f;
            nx = std::max(nx, (g.cx[k] - g.dx[k]) + 0.05f);
            if (nx > (g.cx[k] + g.dx[k]) - 0.05f) nx = (g.cx[k] + g.dx[k]) - 0.05f;
            ny = std::max(ny, (g.cy[k] - g.dy[k]) + 0.05f);
            if (ny > by + bdy) ny = (g.cy[k] + g.dy[k]) - 0.05f;  // parent's top edge (REF)
            mx[k] = nx;
            my[k] = ny;
        }
        for (int k = 0; k < g.n; ++k) {
            g.px[k] = mx[k];
            g.py[k] = my[k];
        }
    }
}

// §4.7 distribute: point list, optional relaxation, jitter blend.
void distribute(const Model& m, float x, float y, Points& pts) {
    Cells cells;
    pavement(m, x, y, cells);
    pts.n = 0;
    if (m.nrelax == 0) {
        pointset(m, cells, pts);
    } else {
        for (int k = 0; k < 9; ++k) {
            Cells sub;
            pavement(m, cells.cx[k], cells.cy[k], sub);
            Points g;
            pointset(m, sub, g);
            relax(g, m.nrelax, cells.cx[k], cells.cy[k], cells.dx[k], cells.dy[k]);
            const float left = cells.cx[k] - cells.dx[k], right = cells.cx[k] + cells.dx[k];
            const float bottom = cells.cy[k] - cells.dy[k], top = cells.cy[k] + cells.dy[k];
            for (int i = 0; i < g.n && pts.n < kMaxPoints; ++i) {
                if (left <= g.px[i] && g.px[i] <= right && bottom <= g.py[i] && g.py[i] <= top) {
                    const int n = pts.n++;
                    pts.px[n] = g.px[i];
                    pts.py[n] = g.py[i];
                    pts.cx[n] = g.cx[i];
                    pts.cy[n] = g.cy[i];
                    pts.dx[n] = g.dx[i];
                    pts.dy[n] = g.dy[i];
                }
            }
        }
    }
    const float jit = m.jitter, sj = m.seedJitter;
    for (int k = 0; k < pts.n; ++k) {
        pts.sx[k] = (pts.px[k] * sj) + (pts.cx[k] * (1.0f - sj));
        pts.sy[k] = (pts.py[k] * sj) + (pts.cy[k] * (1.0f - sj));
        pts.px[k] = (pts.px[k] * jit) + (pts.cx[k] * (1.0f - jit));
        pts.py[k] = (pts.py[k] * jit) + (pts.cy[k] * (1.0f - jit));
    }
}

// §4.9 cellDistance cd(q, k; pn, λ): p-norm blended with the sub-cell-normalized L∞.
float cellDistance(const Points& pts, int k, float qx, float qy, float pn, float larp) {
    const float ddx = qx - pts.px[k], ddy = qy - pts.py[k];
    const float ex = ddx < 0.0f ? (-ddx) / ((pts.px[k] - pts.cx[k]) + pts.dx[k])
                                : ddx / ((pts.cx[k] + pts.dx[k]) - pts.px[k]);
    const float ey = ddy < 0.0f ? (-ddy) / ((pts.py[k] - pts.cy[k]) + pts.dy[k])
                                : ddy / ((pts.cy[k] + pts.dy[k]) - pts.py[k]);
    const float lp = pnorm(ddx, ddy, pn);
    return ((1.0f - larp) * lp) + (larp * (ex > ey ? ex : ey));
}

// §4.11 cclosest: argmin over all points of cd(q, k; 2, λ), first minimum wins.
int cclosest(const Points& pts, float qx, float qy, float larp) {
    int best = 0;
    float bd = cellDistance(pts, 0, qx, qy, 2.0f, larp);
    for (int k = 1; k < pts.n; ++k) {
        const float d = cellDistance(pts, k, qx, qy, 2.0f, larp);
        if (bd > d) {
            bd = d;
            best = k;
        }
    }
    return best;
}

// §4.11 celldist: distance from point k to its cell border along the ray from p_k through s.
float celldist(const Points& pts, int k, float sx, float sy, float larp) {
    float delta = 0.2f;
    float qx, qy, vx, vy;
    int count;
    do {
        qx = sx;
        qy = sy;
        vx = pts.px[k] - qx;
        vy = pts.py[k] - qy;
        const float L = len2(vx, vy);
        if (L < 0.001f) return 0.0f;
        vx = vx * (delta / L);
        vy = vy * (delta / L);
        vx = -vx;
        vy = -vy;
        count = 0;
        int n;
        do {
            qx = qx + vx;
            qy = qy + vy;
            n = cclosest(pts, qx, qy, larp);
            count = count + 1;
        } while (n == k && count < 100);
        delta = delta / 2.0f;
    } while (count == 100 && delta >= 0.01f);
    float ax = qx - vx, ay = qy - vy;
    float midx = (ax + qx) / 2.0f, midy = (ay + qy) / 2.0f;
    for (int it = 0; it < 5; ++it) {
        if (cclosest(pts, midx, midy, larp) == k) {
            ax = midx;
            ay = midy;
        } else {
            qx = midx;
            qy = midy;
        }
        midx = (ax + qx) / 2.0f;
        midy = (ay + qy) / 2.0f;
    }
    return len2(pts.px[k] - midx, pts.py[k] - midy);
}

// §5.3 helper ray∩line(o, u; A, B): parameter λ where o + λ·u meets the line through A, B.
float rayLine(float ox, float oy, float ux, float uy, float ax, float ay, float bx, float by) {
    const float l = len2(bx - ax, by - ay);
    const float ex = (bx - ax) / l, ey = (by - ay) / l;
    const float den = (ux * ey) - (uy * ex);
    const float wx = -(ax - ox), wy = -(ay - oy);
    return ((ex * wy) - (ey * wx)) / den;
}

// §5.3 helper Bezier2(t; P0, P1, P2), quadratic de Casteljau, each term t·b + (1−t)·a.
void bezier2(float t, float p0x, float p0y, float p1x, float p1y, float p2x, float p2y, float& rx, float& ry) {
    const float q0x = (t * p1x) + ((1.0f - t) * p0x), q0y = (t * p1y) + ((1.0f - t) * p0y);
    const float q1x = (t * p2x) + ((1.0f - t) * p1x), q1y = (t * p2y) + ((1.0f - t) * p1y);
    rx = (t * q1x) + ((1.0f - t) * q0x);
    ry = (t * q1y) + ((1.0f - t) * q0y);
}

// §5.3 polar angle of a unit vector in [0, 2π_f).
float polarAngle(float ux, float uy) {
    float t = std::acos(std::clamp(ux, -1.0f, 1.0f));
    if (uy < 0.0f) t = (2.0f * kPiF) - t;
    return t;
}

// §5.3 cellular window value cv of the nearest point k (polygon → chamfer → Bézier).
float cellularWindow(const Model& m, const Points& pts, int k, float x, float y, float alpha0) {
    const float p0x = pts.px[k], p0y = pts.py[k];
    const float ddx = x - p0x, ddy = y - p0y;
    const float re = len2(ddx, ddy);
    if (re < 0.0001f) return 1.0f;
    const float ux = ddx / re, uy = ddy / re;
    const float twoPi = 2.0f * kPiF;
    const float dalpha = m.dalpha;
    const float theta = polarAngle(ux, uy);
    float phi = theta - alpha0;
    if (phi < 0.0f) phi = phi + twoPi;
    const float fm = static_cast<float>(static_cast<int>(phi / dalpha));
    // Border point B_t on the ray at angle β: P0 + celldist(P0 + 0.1·(cos β, sin β))·(cos β, sin β).
    auto border = [&](float beta, float& bxo, float& byo) {
        const float cb = std::cos(beta), sb = std::sin(beta);
        const float rho = celldist(pts, k, p0x + 0.1f * cb, p0y + 0.1f * sb, m.larp);
        bxo = p0x + rho * cb;
        byo = p0y + rho * sb;
    };
    float Sx, Sy, Ex, Ey;
    border((dalpha * fm) + alpha0, Sx, Sy);
    border(((dalpha * fm) + dalpha) + alpha0, Ex, Ey);
    const float Mx = (Sx + Ex) / 2.0f, My = (Sy + Ey) / 2.0f;
    const float ml = len2(Mx - p0x, My - p0y);
    float thetaM = polarAngle((Mx - p0x) / ml, (My - p0y) / ml);
    const float diff = std::fabs(theta - thetaM);
    if (diff > 2.0f * dalpha && theta < 2.0f * dalpha)
        thetaM = thetaM - twoPi;
    else if (diff > 2.0f * dalpha && theta > twoPi - 2.0f * dalpha)
        thetaM = thetaM + twoPi;
    float Qx, Qy, Splx, Sply;
    if (theta > thetaM) {
        float B2x, B2y;
        border(((dalpha * fm) + 2.0f * dalpha) + alpha0, B2x, B2y);
        const float Nx = (B2x + Ex) / 2.0f, Ny = (B2y + Ey) / 2.0f;
        const float ls = rayLine(p0x, p0y, ux, uy, Mx, My, Nx, Ny);
        Qx = (ux * ls) + p0x;
        Qy = (uy * ls) + p0y;
        const float ts = len2(Qx - Mx, Qy - My) / len2(Nx - Mx, Ny - My);
        bezier2(ts, Mx, My, Ex, Ey, Nx, Ny, Splx, Sply);
    } else {
        float Bmx, Bmy;
        border(((dalpha * fm) - dalpha) + alpha0, Bmx, Bmy);
        const float N0x = (Bmx + Sx) / 2.0f, N0y = (Bmy + Sy) / 2.0f;
        const float ls = rayLine(p0x, p0y, ux, uy, N0x, N0y, Mx, My);
        Qx = (ux * ls) + p0x;
        Qy = (uy * ls) + p0y;
        const float ts = len2(Qx - N0x, Qy - N0y) / len2(Mx - N0x, My - N0y);
        bezier2(ts, N0x, N0y, Sx, Sy, Mx, My, Splx, Sply);
    }
    const float lpoly = rayLine(p0x, p0y, ux, uy, Sx, Sy, Ex, Ey);
    const float ds = len2(Qx - p0x, Qy - p0y);
    const float db = len2(Splx - p0x, Sply - p0y);
    const float ws = m.wsmooth;
    float cv;
    if (ws < 1.0f)
        cv = ((1.0f - ws) * (1.0f - re / lpoly)) + (ws * (1.0f - re / ds));
    else if (ws < 2.0f)
        cv = ((2.0f - ws) * (1.0f - re / ds)) + ((ws - 1.0f) * (1.0f - re / db));
    else
        cv = 1.0f - re / db;
    return std::clamp(cv, 0.0f, 1.0f);
}

// §5.2 the p-norm radius rp of the overlapping window (the ordered distance D_r of a transition).
float windowRadius(const Model& m, float ddx, float ddy) {
    float rp = pnorm(ddx, ddy, m.wnorm);
    if (m.wnorm > 2.0f) rp = ((m.wnorm - 2.0f) * std::max(std::fabs(ddx), std::fabs(ddy))) + ((1.0f - (m.wnorm - 2.0f)) * rp);
    return rp;
}

// §5.2 overlapping window profile g: clamped exponential / triangle / rectangle of the radius rp.
float windowProfile(const Model& m, float rp) {
    const float F = m.footprint;
    float g;
    if (m.shape == 0 || m.shape == 1)
        g = (std::exp(-2.0f * rp) - m.expFoot) / (1.0f - m.expFoot);
    else if (m.shape == 3)
        g = rp <= F ? 1.0f : 0.0f;
    else
        g = 1.0f - rp / F;
    return std::clamp(g, 0.0f, 1.0f);
}

// §5.2 overlapping window g.
float overlappingWindow(const Model& m, float ddx, float ddy) { return windowProfile(m, windowRadius(m, ddx, ddy)); }

// §6.2 stringedGabor: one kernel at offset (δx, δy) in cell units, angle a, decay σ.
// Returns ff (stripe profile) and G = exp(−dist), dwin = max(0, 1 − dist).
struct Kernel {
    float ff, G, dwin;
};
Kernel stringedGabor(const Model& m, float ddx, float ddy, float angle, float sigma) {
    const float ca = std::cos(-angle), sa = std::sin(-angle);
    const float xp = (ddx * ca) + (ddy * sa);
    const float y0 = ((-ddx) * sa) + (ddy * ca);
    const float yp = y0 / m.pow2aniso;
    float d2 = pnorm(xp, yp, m.fnorm);
    if (m.fnorm > 2.0f) d2 = ((m.fnorm - 2.0f) * std::max(std::fabs(xp), std::fabs(yp))) + ((1.0f - (m.fnorm - 2.0f)) * d2);
    float ff = 1.0f;  // freq = 0: 0.5 + 0.5·cos(0) = 1 and pow(1, e) = 1 exactly
    if (m.freq != 0) {
        const float r = std::sqrt((((xp * xp) * m.curvature) * m.curvature) + (yp * yp));
        ff = 0.5f + 0.5f * std::cos((kPiF * static_cast<float>(m.freq)) * r);
        ff = std::pow(ff, m.thickExp);
    }
    const float dist = d2 / (m.footprint / sigma);
    return {ff, std::exp(-dist), std::max(0.0f, 1.0f - dist)};
}

// Shared accumulators of the mixtures 3 and 4 over all neighbours (§6.3).
struct MixtureState {
    float vv = 0.0f, pmax = -1.0f, closest = -100.0f;
};

// §6.1–6.3 feature of neighbour k with J kernels: draws, stringed Gabor kernels, mixture, phase.
float mixture(const Model& m, const Points& pts, int k, int J, float x, float y, MixtureState& st) {
    const float px = pts.px[k], py = pts.py[k], cx = pts.cx[k], cy = pts.cy[k], dx = pts.dx[k], dy = pts.dy[k];
    Prng g;
    g.seed(seedKey(pts.sx[k] * 15.0f + 2.0f, m.negativeKeys), seedKey(pts.sy[k] * 15.0f + 5.0f, m.negativeKeys), 0);
    if (m.mixture == 0) return 1.0f;  // constant feature, no phase (the draws affect nothing else)
    float feat = m.mixture >= 5 ? 1.0f : 0.0f;
    for (int i = 0; i < J && m.mixture < 5; ++i) {
        const float valb = g.next();
        const float prior = g.next() * 0.5f + 0.5f;
        float lx = cx + (g.next() * 0.99f) * dx;
        float ly = cy + (g.next() * 0.99f) * dy;
        lx = (m.correl * px) + ((1.0f - m.correl) * lx);
        ly = (m.correl * py) + ((1.0f - m.correl) * ly);
        const float ddx = (x - lx) / dx, ddy = (y - ly) / dy;
        const float angle = m.orientation * g.next();
        const float sigma = m.sigcos * (1.0f + ((g.next() + 1.0f) / 2.0f) * m.sigcosvar);
        const Kernel kr = stringedGabor(m, ddx, ddy, angle, sigma);
        switch (m.mixture) {
            case 1: {
                const float A = valb < 0.0f ? -0.25f + 0.75f * valb : 0.25f + 0.75f * valb;
                feat = feat + (kr.ff * A) * kr.G;
                break;
            }
            case 2: feat = feat + kr.ff * kr.G; break;
            case 3:
                if (st.pmax < prior && kr.dwin > 0.0f && kr.ff > 0.5f) {
                    st.pmax = prior;
                    st.vv = (2.0f * (kr.ff - 0.5f)) * kr.G;
                }
                break;
            case 4: {
                const float w = kr.ff * kr.G;
                if (st.closest < w) {
                    st.vv = w;
                    st.closest = w;
                }
                break;
            }
            default: break;
        }
    }
    if (m.mixture == 1) feat = 0.5f * feat + 0.5f;
    if (m.mixture == 2) feat = feat / static_cast<float>(std::max(m.jmax / 2, 1));
    if (m.mixture != 0)
        feat = ((feat * m.cosPhase) * m.cosPhase) + (((1.0f - feat) * m.sinPhase) * m.sinPhase);
    return feat;
}

// §4.10 neighbour ranking: npp = min(nc, 18) smallest cd(q, k; pw, λ), ties to the lowest index.
int rankNeighbours(const Model& m, const Points& pts, float x, float y, int* mink) {
    float D[kMaxPoints];
    for (int k = 0; k < pts.n; ++k) D[k] = cellDistance(pts, k, x, y, m.wnorm, m.larp);
    const int npp = std::min(pts.n, kMaxNeighbours);
    for (int i = 0; i < npp; ++i) {
        int mm = 0;
        for (int k = 1; k < pts.n; ++k)
            if (D[mm] > D[k]) mm = k;
        mink[i] = mm;
        D[mm] = 100000.0f;
    }
    return npp;
}

// Cache of the point process: the point list depends only on (ix, iy) and the sub-grid cell
// (qx, qy) of the query (§4.2–4.5), so neighbouring pixels share it. A pure speed-up.
struct PointCache {
    bool valid = false;
    int key[4] = {0, 0, 0, 0};
    Points pts;
};

void tessellationKey(const Model& m, float x, float y, int key[4]) {
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    key[0] = ix;
    key[1] = iy;
    key[2] = key[3] = 0;
    int q = 0;
    if (m.base == Base::Cross) q = 2 * m.Nx;
    if (m.base == Base::Bisquare) q = 5;
    if (m.base == Base::Apavement) q = 4;
    if (q) {
        key[2] = static_cast<int>((x - static_cast<float>(ix)) * static_cast<float>(q));
        key[3] = static_cast<int>((y - static_cast<float>(iy)) * static_cast<float>(q));
    }
}

const Points& cachedDistribute(const Model& m, float x, float y, PointCache& cache) {
    int key[4];
    tessellationKey(m, x, y, key);
    if (!cache.valid || !std::equal(key, key + 4, cache.key)) {
        distribute(m, x, y, cache.pts);
        std::copy(key, key + 4, cache.key);
        cache.valid = true;
    }
    return cache.pts;
}

// §5–§6 PPTBF at model coordinates (x, y).
PixelValue pptbf(const Model& m, float x, float y, PointCache& cache) {
    const Points& pts = cachedDistribute(m, x, y, cache);
    if (pts.n == 0) return {0.0f, 0.0f};
    int mink[kMaxNeighbours];
    const int npp = rankNeighbours(m, pts, x, y, mink);
    Prng g;
    // §7.1 label: first draw after the window seed of the nearest point.
    const int k0 = mink[0];
    g.seed(seedKey(pts.sx[k0] * 12.0f + 7.0f, m.negativeKeys), seedKey(pts.sy[k0] * 12.0f + 1.0f, m.negativeKeys), 0);
    const float label = 0.5f * g.next() + 0.5f;

    MixtureState st;
    float winsum = 0.0f;
    const bool selecting = m.mixture == 3 || m.mixture == 4;
    for (int r = 0; r < npp; ++r) {
        const int k = mink[r];
        // §5.1 window seed: α0, then the kernel count J.
        g.seed(seedKey(pts.sx[k] * 12.0f + 7.0f, m.negativeKeys), seedKey(pts.sy[k] * 12.0f + 1.0f, m.negativeKeys), 0);
        const float alpha0 = m.dalpha * (g.next() * 0.5f + 0.5f);
        const int J = m.jmin + static_cast<int>(static_cast<float>(m.jmax - m.jmin) * (0.5f * g.next() + 0.5f));
        // §5.2 overlapping window.
        const float gw = overlappingWindow(m, x - pts.px[k], y - pts.py[k]);
        // §5.3–5.4 cellular window (rank 0 only; c1 = 0 exactly for cv = 0 and for ω = 0).
        float c1 = 0.0f;
        if (r == 0 && m.wblend != 0.0f) {
            const float cv = cellularWindow(m, pts, k, x, y, alpha0);
            c1 = (m.wblend * (std::exp((cv - 1.0f) * m.sigwcell) - m.expSig)) / (1.0f - m.expSig);
        }
        const float c2 = (1.0f - m.wblend) * gw;
        const float W = c1 + c2;
        winsum = winsum + W;
        // §6: the feature only matters where it is weighted (W = 0 adds exactly 0), except for
        // the selecting mixtures 3 and 4 that look at every kernel.
        if (!selecting && W == 0.0f) continue;
        const float feat = mixture(m, pts, k, J, x, y, st);
        if (!selecting) st.vv = st.vv + W * feat;  // §6.4
    }
    float vv = st.vv;
    if (!selecting && m.shape == 0 && winsum > 0.0f) vv = vv / winsum;  // §5.5
    vv = std::max(vv, 0.0f);
    return {vv, std::max(label, 0.0f)};
}

// §2: window pixel → model coordinates (with the per-block offsets of plane.h).
void modelCoordinates(const Model& m, const PlaneBlocks& pb, int i, int j, float& x, float& y) {
    const LocalCoord cx = localCoord(pb.oxl, pb.scale, i);
    const LocalCoord cy = localCoord(pb.oyl, pb.scale, j);
    const BlockEntry& col = pb.columns[static_cast<size_t>(cx.block)];
    const BlockEntry& row = pb.rows[static_cast<size_t>(cy.block)];
    const float u = cx.local / kRefImageSize, v = cy.local / kRefImageSize;
    const float xx = u + 10.0f, yy = v + 10.0f;
    // §2.4 Brownian turbulence, 4 octaves s = 0.5, 1, 2, 4 (+ the block's noise offsets).
    const float bx = m.Ft * xx, by = m.Ft * yy;
    float ax[4], ay[4];
    ax[0] = ((bx * m.zoom) * 0.5f) + col.noise[0];
    ax[1] = (bx * m.zoom) + col.noise[1];
    ax[2] = ((bx * m.zoom) * 2.0f) + col.noise[2];
    ax[3] = ((bx * m.zoom) * 4.0f) + col.noise[3];
    ay[0] = ((by * m.zoom) * 0.5f) + row.noise[0];
    ay[1] = (by * m.zoom) + row.noise[1];
    ay[2] = ((by * m.zoom) * 2.0f) + row.noise[2];
    ay[3] = ((by * m.zoom) * 4.0f) + row.noise[3];
    const float a1 = m.A0 * m.Gt, a2 = a1 * m.Gt, a3 = a2 * m.Gt;
    const float ppx = (((xx + m.A0 * cnoise2D(ax[0] + 2.0f, ay[0])) + a1 * cnoise2D(ax[1] + 2.0f, ay[1])) +
                       a2 * cnoise2D(ax[2] + 2.0f, ay[2])) +
                      a3 * cnoise2D(ax[3] + 2.0f, ay[3]);
    const float ppy = (((yy + m.A0 * cnoise2D(ax[0], ay[0] + 5.0f)) + a1 * cnoise2D(ax[1], ay[1] + 5.0f)) +
                       a2 * cnoise2D(ax[2], ay[2] + 5.0f)) +
                      a3 * cnoise2D(ax[3], ay[3] + 5.0f);
    // §2.5 model transform (+ the block's model offsets, their sum reduced to [0, P)).
    float mx = col.modelX + row.modelX;
    if (mx >= pb.periodX) mx = mx - pb.periodX;
    float my = col.modelY + row.modelY;
    if (my >= pb.periodY) my = my - pb.periodY;
    x = (100.0f + (((ppx * m.cosA) + (ppy * m.sinA)) / m.rescalex) * m.zoom) + mx;
    y = (100.0f + (((-ppx) * m.sinA) + (ppy * m.cosA)) * m.zoom) + my;
}

}  // namespace

// §3.2 φ(n) = P[n mod 1024] (equals REF for n ≥ −10240, defined everywhere).
int32_t phi(int32_t n) { return kPerm[static_cast<uint32_t>(n) & 1023u]; }

// §3.3 seed(x, y, z): two hash chains through φ, S = h1 + 32768·h2.
void Prng::seed(uint32_t x, uint32_t y, uint32_t z) {
    const uint32_t pz = static_cast<uint32_t>(phi(static_cast<int32_t>(z)));
    const uint32_t h1 = static_cast<uint32_t>(phi(static_cast<int32_t>(x + static_cast<uint32_t>(phi(static_cast<int32_t>(y + pz))))));
    const uint32_t h2 = static_cast<uint32_t>(
        phi(static_cast<int32_t>(3u * x + static_cast<uint32_t>(phi(static_cast<int32_t>(4u * y + pz))))));
    state = (h1 % 32768u) + (h2 % 32768u) * 32768u;
}

// §3.4 next(): multiplicative LCG, f32 result in [−1, 1].
float Prng::next() {
    state = state * 3039177861u;
    const float r = static_cast<float>(state);
    return (r / 4294967296.0f) * 2.0f - 1.0f;
}

// §3.5 inoise: RND[(φ(ix) + 3·φ(iy) + 5·φ(0)) mod 1024].
float inoise(int32_t ix, int32_t iy) {
    const int32_t idx = phi(ix) + 3 * phi(iy) + 5 * phi(0);
    return kNoise[static_cast<uint32_t>(idx) & 1023u];
}

// §3.5 cnoise2D: C¹ value noise, y interpolation first, then x.
float cnoise2D(float x, float y) {
    const float flx = std::floor(x), fly = std::floor(y);
    if (!(std::fabs(flx) < 2147483520.0f) || !(std::fabs(fly) < 2147483520.0f)) return 0.0f;  // NaN / huge
    const int32_t ix = static_cast<int32_t>(flx), iy = static_cast<int32_t>(fly);
    const float fx = x - static_cast<float>(ix), fy = y - static_cast<float>(iy);
    const float sx = (fx * fx) * (3.0f - 2.0f * fx);
    const float sy = (fy * fy) * (3.0f - 2.0f * fy);
    const float v0 = mixf(inoise(ix, iy), inoise(ix, iy + 1), sy);
    const float v1 = mixf(inoise(ix + 1, iy), inoise(ix + 1, iy + 1), sy);
    return mixf(v0, v1, sx);
}

ModelPoint modelCoordinatesAt(const Params& params, const PlaneBlocks& blocks, int i, int j) {
    const Model m = makeModel(params, {});
    ModelPoint q;
    modelCoordinates(m, blocks, i, j, q.x, q.y);
    return q;
}

ModelPoint nearestFeaturePoint(const Params& params, float x, float y, const ReferenceOptions& options) {
    const Model m = makeModel(params, options);
    Points pts;
    distribute(m, x, y, pts);
    if (pts.n == 0) return {NAN, NAN};
    int mink[kMaxNeighbours];
    rankNeighbours(m, pts, x, y, mink);
    return {pts.px[mink[0]], pts.py[mink[0]]};
}

PixelValue evaluateModel(const Params& params, float x, float y, const ReferenceOptions& options) {
    const Model m = makeModel(params, options);
    PointCache cache;
    return pptbf(m, x, y, cache);
}

PixelValue evaluatePixel(const Params& params, const PlaneBlocks& blocks, const Window& window, int i, int j,
                         const ReferenceOptions& options) {
    (void)window;
    const Model m = makeModel(params, options);
    float x, y;
    modelCoordinates(m, blocks, i, j, x, y);
    PointCache cache;
    return pptbf(m, x, y, cache);
}

std::vector<float> renderField(const Params& params, const Window& window, std::vector<float>* labels,
                               const RenderOptions& options) {
    const PlaneBlocks blocks = makePlaneBlocks(params, window);
    const Model m = makeModel(params, options.reference);
    const int W = window.width, H = window.height;
    std::vector<float> field(static_cast<size_t>(W) * static_cast<size_t>(H));
    if (labels) labels->assign(field.size(), 0.0f);
    int nthreads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    nthreads = std::clamp(nthreads, 1, std::max(1, H));
    auto work = [&](int t) {
        PointCache cache;
        for (int j = t; j < H; j += nthreads) {  // interleaved rows: balanced load
            for (int i = 0; i < W; ++i) {
                float x, y;
                modelCoordinates(m, blocks, i, j, x, y);
                const PixelValue pv = pptbf(m, x, y, cache);
                const size_t idx = static_cast<size_t>(i) + static_cast<size_t>(j) * static_cast<size_t>(W);
                field[idx] = pv.value;
                if (labels) (*labels)[idx] = pv.label;
            }
        }
    };
    if (nthreads == 1) {
        work(0);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < nthreads; ++t) pool.emplace_back(work, t);
        for (auto& th : pool) th.join();
    }
    return field;
}

// ---------------------------------------------------------------------------------------------
// Transitions (transition.h; docs/transitions.md): the interpolated PPTBF of (A, B) at t.
// shaders/include/pptbf_transition.glsl mirrors this section function by function.
namespace {

float transitionMix(float a, float b, float t) { return (a * (1.0f - t)) + (b * t); }
float lerpKept(float a, float b, float t) { return a == b ? a : transitionMix(a, b, t); }
float derivedKept(float pa, float pb, float da, float db, float t, float computed) {
    if (pa == pb || t == 0.0f) return da;
    if (t == 1.0f) return db;
    return computed;
}

struct RawParams {  // the parameters behind derived constants
    float aniso, phase, thickness;
};
RawParams rawParams(const Params& p) { return {p.featureAniso(), p.featurePhaseRadians(), p.featureThickness()}; }

// Side s's model at t: its integer switches and coordinate constants, the floats interpolated.
Model transitionModel(const Model& s, const Model& a, const Model& b, RawParams ra, RawParams rb, float t) {
    Model r = s;
    r.jitter = lerpKept(a.jitter, b.jitter, t);
    r.seedJitter = s.jitter;  // the draws stay keyed by the side's own points
    r.larp = lerpKept(a.larp, b.larp, t);
    r.wnorm = lerpKept(a.wnorm, b.wnorm, t);
    r.wsmooth = lerpKept(a.wsmooth, b.wsmooth, t);
    r.wblend = lerpKept(a.wblend, b.wblend, t);
    r.sigwcell = lerpKept(a.sigwcell, b.sigwcell, t);
    r.expSig = derivedKept(a.sigwcell, b.sigwcell, a.expSig, b.expSig, t, std::exp(-1.0f * r.sigwcell));
    r.fnorm = lerpKept(a.fnorm, b.fnorm, t);
    r.correl = lerpKept(a.correl, b.correl, t);
    r.sigcos = lerpKept(a.sigcos, b.sigcos, t);
    r.sigcosvar = lerpKept(a.sigcosvar, b.sigcosvar, t);
    r.curvature = lerpKept(a.curvature, b.curvature, t);
    r.orientation = lerpKept(a.orientation, b.orientation, t);
    const float aniso = lerpKept(ra.aniso, rb.aniso, t);
    r.pow2aniso = derivedKept(ra.aniso, rb.aniso, a.pow2aniso, b.pow2aniso, t, std::exp2(aniso));
    const float phase = lerpKept(ra.phase, rb.phase, t);
    r.cosPhase = derivedKept(ra.phase, rb.phase, a.cosPhase, b.cosPhase, t, std::cos(phase));
    r.sinPhase = derivedKept(ra.phase, rb.phase, a.sinPhase, b.sinPhase, t, std::sin(phase));
    const float thick = lerpKept(ra.thickness, rb.thickness, t);
    r.thickExp = derivedKept(ra.thickness, rb.thickness, a.thickExp, b.thickExp, t, 1.0f / (0.0001f + thick));
    return r;
}

// One side's geometry: its ranked points (in rank order), label, cellular value, radii, J.
struct SideGeometry {
    float x = 0, y = 0;
    int npp = 0;
    float label = 0.0f, cv = 0.0f, d0 = 0.0f;  // d0 = D_0, the nearest radius
    float rp[kMaxNeighbours];
    int J[kMaxNeighbours];
    Points ranked;
};

void sideGeometry(const Model& m, float x, float y, SideGeometry& g) {
    g.x = x;
    g.y = y;
    Points pts;
    distribute(m, x, y, pts);
    if (pts.n == 0) return;
    int mink[kMaxNeighbours];
    g.npp = rankNeighbours(m, pts, x, y, mink);
    Prng pr;
    const int k0 = mink[0];
    pr.seed(seedKey(pts.sx[k0] * 12.0f + 7.0f, m.negativeKeys), seedKey(pts.sy[k0] * 12.0f + 1.0f, m.negativeKeys), 0);
    g.label = std::max(0.5f * pr.next() + 0.5f, 0.0f);
    g.ranked.n = g.npp;
    for (int r = 0; r < g.npp; ++r) {
        const int k = mink[r];
        pr.seed(seedKey(pts.sx[k] * 12.0f + 7.0f, m.negativeKeys), seedKey(pts.sy[k] * 12.0f + 1.0f, m.negativeKeys), 0);
        const float alpha0 = m.dalpha * (pr.next() * 0.5f + 0.5f);
        g.J[r] = m.jmin + static_cast<int>(static_cast<float>(m.jmax - m.jmin) * (0.5f * pr.next() + 0.5f));
        if (r == 0 && m.wblend != 0.0f) g.cv = cellularWindow(m, pts, k, x, y, alpha0);
        g.rp[r] = windowRadius(m, x - pts.px[k], y - pts.py[k]);
        g.d0 = r == 0 ? g.rp[r] : std::min(g.d0, g.rp[r]);
        g.ranked.px[r] = pts.px[k];
        g.ranked.py[r] = pts.py[k];
        g.ranked.cx[r] = pts.cx[k];
        g.ranked.cy[r] = pts.cy[k];
        g.ranked.dx[r] = pts.dx[k];
        g.ranked.dy[r] = pts.dy[k];
        g.ranked.sx[r] = pts.sx[k];
        g.ranked.sy[r] = pts.sy[k];
    }
}

// Side s's window weights W_r: its own cellular value (0 on its own cell borders: continuous), its
// radii moved with the interpolated nearest ordered distance (rp_r + shift).
void sideWindows(const Model& m, const SideGeometry& g, float shift, float* W) {
    float c1 = 0.0f;
    if (m.wblend != 0.0f) c1 = (m.wblend * (std::exp((g.cv - 1.0f) * m.sigwcell) - m.expSig)) / (1.0f - m.expSig);
    for (int r = 0; r < g.npp; ++r) {
        const float gw = windowProfile(m, g.rp[r] + shift);
        W[r] = (r == 0 ? c1 : 0.0f) + (1.0f - m.wblend) * gw;
    }
}

// §6, §5.5 one side's value under its windows W.
float sideValue(const Model& m, const SideGeometry& g, const float* W) {
    if (g.npp == 0) return 0.0f;
    MixtureState st;
    float winsum = 0.0f;
    const bool selecting = m.mixture == 3 || m.mixture == 4;
    for (int r = 0; r < g.npp; ++r) {
        winsum = winsum + W[r];
        if (!selecting && W[r] == 0.0f) continue;
        const float feat = mixture(m, g.ranked, r, g.J[r], g.x, g.y, st);
        if (!selecting) st.vv = st.vv + W[r] * feat;
    }
    float vv = st.vv;
    if (!selecting && m.shape == 0 && winsum > 0.0f) vv = vv / winsum;
    return std::max(vv, 0.0f);
}

struct TransitionModels {
    Model a, b;
    RawParams ra, rb;
};

PixelValue transitionPixel(const TransitionModels& tm, const PlaneBlocks& pa, const PlaneBlocks& pb, int i, int j, float t,
                           const BlendSide& sa, const BlendSide& sb) {
    const Model ma = transitionModel(tm.a, tm.a, tm.b, tm.ra, tm.rb, t);
    const Model mb = transitionModel(tm.b, tm.a, tm.b, tm.ra, tm.rb, t);
    float xa, ya, xb, yb;
    modelCoordinates(ma, pa, i, j, xa, ya);
    modelCoordinates(mb, pb, i, j, xb, yb);
    SideGeometry A, B;
    sideGeometry(ma, xa, ya, A);
    sideGeometry(mb, xb, yb, B);
    const float d0 = lerpKept(A.d0, B.d0, t);
    float WA[kMaxNeighbours], WB[kMaxNeighbours];
    sideWindows(ma, A, d0 - A.d0, WA);
    sideWindows(mb, B, d0 - B.d0, WB);
    const float va = sideValue(ma, A, WA);
    const float vb = sideValue(mb, B, WB);
    return {transitionBlend(va, vb, t, sa, sb), lerpKept(A.label, B.label, t)};
}

}  // namespace

PixelValue evaluateTransitionPixel(const Params& a, const PlaneBlocks& blocksA, const Params& b,
                                   const PlaneBlocks& blocksB, int i, int j, float t, const BlendSide& scaleA,
                                   const BlendSide& scaleB, const ReferenceOptions& options) {
    const TransitionModels tm{makeModel(a, options), makeModel(b, options), rawParams(a), rawParams(b)};
    return transitionPixel(tm, blocksA, blocksB, i, j, t, scaleA, scaleB);
}

std::vector<float> renderTransitionField(const Params& a, const Params& b, const Window& window,
                                         const std::vector<float>& t, std::vector<float>* labels,
                                         const BlendSide& scaleA, const BlendSide& scaleB, const RenderOptions& options) {
    const PlaneBlocks pa = makePlaneBlocks(a, window), pb = makePlaneBlocks(b, window);
    const TransitionModels tm{makeModel(a, options.reference), makeModel(b, options.reference), rawParams(a), rawParams(b)};
    const int W = window.width, H = window.height;
    if (t.size() != size_t(W) * size_t(H)) throw std::invalid_argument("renderTransitionField: t has the wrong size");
    std::vector<float> field(size_t(W) * size_t(H));
    if (labels) labels->assign(field.size(), 0.0f);
    int nthreads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    nthreads = std::clamp(nthreads, 1, std::max(1, H));
    auto work = [&](int th) {
        for (int j = th; j < H; j += nthreads)
            for (int i = 0; i < W; ++i) {
                const size_t idx = size_t(i) + size_t(j) * size_t(W);
                const PixelValue pv = transitionPixel(tm, pa, pb, i, j, t[idx], scaleA, scaleB);
                field[idx] = pv.value;
                if (labels) (*labels)[idx] = pv.label;
            }
    };
    std::vector<std::thread> pool;
    for (int th = 1; th < nthreads; ++th) pool.emplace_back(work, th);
    work(0);
    for (auto& p : pool) p.join();
    return field;
}

namespace gpu {

Uniforms makeUniforms(const Params& params, NegativeKeys negativeKeys) {
    ReferenceOptions opt;
    opt.negativeKeys = negativeKeys;
    const Model m = makeModel(params, opt);
    Uniforms u{};
    u.tiling = m.tiling;
    u.base = static_cast<int32_t>(m.base);
    u.psub = m.psub;
    u.D = m.D;
    u.Nx = m.Nx;
    u.nrelax = m.nrelax;
    u.randx = m.randx;
    u.randy = m.randy;
    u.jitter = m.jitter;
    u.zoom = m.zoom;
    u.cosA = m.cosA;
    u.sinA = m.sinA;
    u.rescalex = m.rescalex;
    u.A0 = m.A0;
    u.Gt = m.Gt;
    u.Ft = m.Ft;
    u.shape = m.shape;
    u.footprint = m.footprint;
    u.expFoot = m.expFoot;
    u.dalpha = m.dalpha;
    u.larp = m.larp;
    u.wnorm = m.wnorm;
    u.wsmooth = m.wsmooth;
    u.wblend = m.wblend;
    u.sigwcell = m.sigwcell;
    u.expSig = m.expSig;
    u.mixture = m.mixture;
    u.fnorm = m.fnorm;
    u.correl = m.correl;
    u.pow2aniso = m.pow2aniso;
    u.jmin = m.jmin;
    u.jmax = m.jmax;
    u.sigcos = m.sigcos;
    u.sigcosvar = m.sigcosvar;
    u.freq = m.freq;
    u.cosPhase = m.cosPhase;
    u.sinPhase = m.sinPhase;
    u.thickExp = m.thickExp;
    u.curvature = m.curvature;
    u.orientation = m.orientation;
    u.negativeKeys = negativeKeys == NegativeKeys::Reference ? 1 : 0;
    u.seedJitter = m.seedJitter;
    return u;
}

Tables makeTables() {
    Tables t{};
    for (int k = 0; k < 1024; ++k) {
        t.perm[k] = kPerm[k];
        t.noise[k] = kNoise[k];
    }
    for (int q = 0; q < 9; ++q)
        for (int k = 0; k < 9; ++k) {
            t.apavSX[q * 9 + k] = kApavSX[q][k];
            t.apavSY[q * 9 + k] = kApavSY[q][k];
            t.apavDX0[q * 9 + k] = kApavDX0[q][k];
            t.apavDY0[q * 9 + k] = kApavDY0[q][k];
        }
    return t;
}

Push makePush(const PlaneBlocks& blocks, const Window& window, int tileX, int tileY, int tileW, int tileH) {
    Push p{};
    p.width = window.width;
    p.height = window.height;
    p.tileX = tileX;
    p.tileY = tileY;
    p.tileW = tileW;
    p.tileH = tileH;
    p.oxl = blocks.oxl;
    p.oyl = blocks.oyl;
    p.scale = blocks.scale;
    p.rowBase = static_cast<int32_t>(blocks.columns.size());
    p.periodX = blocks.periodX;
    p.periodY = blocks.periodY;
    return p;
}

}  // namespace gpu
}  // namespace spt::pptbf
