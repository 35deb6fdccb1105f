#include "engine/pptbf/point_cache.h"

#include <algorithm>
#include <cmath>

#include "engine/pptbf/tables.h"

namespace spt::pptbf {
namespace {

constexpr int kBaseCross = 3, kBaseBisquare = 4, kBaseApavement = 5;  // pptbf_point_process.glsl

// Range of block-local coordinates Xl (world units) of the pixels of each block along one axis,
// with exactly the shader's f32 ops (plane.h localCoord).
struct AxisRange {
    double lo = 1e300, hi = -1e300;
    bool empty() const { return lo > hi; }
};
std::vector<AxisRange> axisRanges(float originLocal, float scale, int first, int last, size_t blocks) {
    std::vector<AxisRange> r(blocks);
    for (int i = first; i < last; ++i) {
        const LocalCoord c = localCoord(originLocal, scale, i);
        if (c.block < 0 || size_t(c.block) >= blocks) continue;
        r[c.block].lo = std::min(r[c.block].lo, double(c.local));
        r[c.block].hi = std::max(r[c.block].hi, double(c.local));
    }
    return r;
}

double maxAbsNoise() {
    double m = 0.0;
    for (float v : kNoise) m = std::max(m, std::fabs(double(v)));
    return m;
}

struct Interval {
    double lo, hi;
};
Interval scaled(Interval a, double k) { return k >= 0 ? Interval{a.lo * k, a.hi * k} : Interval{a.hi * k, a.lo * k}; }
Interval sum(Interval a, Interval b) { return {a.lo + b.lo, a.hi + b.hi}; }

}  // namespace

int pavementSubdivision(const gpu::Uniforms& u) {
    if (u.base == kBaseCross) return 2 * u.Nx + 1;
    if (u.base == kBaseBisquare) return 5;
    if (u.base == kBaseApavement) return 4;
    return 1;
}

PointCachePlan planPointCache(const gpu::Uniforms& u, const PlaneBlocks& blocks, const Window& window,
                              int rowBegin, int rowEnd) {
    PointCachePlan plan;
    plan.subdivision = pavementSubdivision(u);
    const size_t ncols = blocks.columns.size(), nrows = blocks.rows.size();
    plan.rects.assign(ncols * nrows, CellRect{});
    const std::vector<AxisRange> xs = axisRanges(blocks.oxl, blocks.scale, 0, window.width, ncols);
    const std::vector<AxisRange> ys = axisRanges(blocks.oyl, blocks.scale, rowBegin, rowEnd, nrows);

    // pptbf_eval.glsl modelCoordinates: xx = Xl/400 + 10, pp = xx + turbulence,
    // x = 100 + ((ppx·cosA + ppy·sinA)/rescalex)·zoom + mx, y = 100 + (−ppx·sinA + ppy·cosA)·zoom + my.
    const double g = std::fabs(double(u.Gt));
    const double turbulence = std::fabs(double(u.A0)) * (1.0 + g + g * g + g * g * g) * maxAbsNoise();
    const double S2 = double(plan.subdivision) * plan.subdivision;
    for (size_t r = 0; r < nrows; ++r) {
        if (ys[r].empty()) continue;
        const Interval ppy{ys[r].lo / kRefImageSize + 10.0 - turbulence, ys[r].hi / kRefImageSize + 10.0 + turbulence};
        for (size_t c = 0; c < ncols; ++c) {
            if (xs[c].empty()) continue;
            const Interval ppx{xs[c].lo / kRefImageSize + 10.0 - turbulence,
                               xs[c].hi / kRefImageSize + 10.0 + turbulence};
            // Model offsets of the block, as the shader sums and wraps them in f32.
            float mx = blocks.columns[c].modelX + blocks.rows[r].modelX;
            if (mx >= blocks.periodX) mx -= blocks.periodX;
            float my = blocks.columns[c].modelY + blocks.rows[r].modelY;
            if (my >= blocks.periodY) my -= blocks.periodY;
            const Interval tx = scaled(sum(scaled(ppx, u.cosA), scaled(ppy, u.sinA)), double(u.zoom) / u.rescalex);
            const Interval ty = scaled(sum(scaled(ppx, -double(u.sinA)), scaled(ppy, u.cosA)), u.zoom);
            const Interval x{100.0 + tx.lo + mx, 100.0 + tx.hi + mx}, y{100.0 + ty.lo + my, 100.0 + ty.hi + my};
            // Margin for the shader's f32 rounding: far more than the few ulp it can add.
            const double mgx = 0.01 + 1e-5 * std::max(std::fabs(x.lo), std::fabs(x.hi));
            const double mgy = 0.01 + 1e-5 * std::max(std::fabs(y.lo), std::fabs(y.hi));
            const double ix0 = std::floor(x.lo - mgx), ix1 = std::floor(x.hi + mgx);
            const double iy0 = std::floor(y.lo - mgy), iy1 = std::floor(y.hi + mgy);
            if (!(ix1 - ix0 < 1e6 && iy1 - iy0 < 1e6) || std::fabs(ix0) > 1e9 || std::fabs(iy0) > 1e9) continue;
            CellRect& rect = plan.rects[c + r * ncols];
            rect.ix0 = int32_t(ix0);
            rect.iy0 = int32_t(iy0);
            rect.w = int32_t(ix1 - ix0) + 1;
            rect.h = int32_t(iy1 - iy0) + 1;
            const double keys = double(rect.w) * rect.h * S2;
            if (double(plan.slots) + keys > 2e9) {  // never overflow the i32 slot index
                rect = CellRect{};
                continue;
            }
            rect.base = int32_t(plan.slots);
            plan.slots += int64_t(keys);
        }
    }
    return plan;
}

}  // namespace spt::pptbf
