#include "engine/pptbf/plane.h"

#include <cmath>
#include <stdexcept>

namespace spt::pptbf {
namespace {

double positiveMod(double v, double period) {
    double r = std::fmod(v, period);
    if (r < 0.0) r += period;
    if (r >= period) r -= period;  // fmod rounding guard
    return r;
}

// f32 value of a reduced offset, kept in [0, period).
float reduced(double v, double period) {
    float f = static_cast<float>(positiveMod(v, period));
    if (f >= static_cast<float>(period)) f = 0.0f;
    return f;
}

}  // namespace

int modelPeriodY(const Params& params) { return params.tilingType() == 5 ? 3072 : 1024; }

LocalCoord localCoord(float originLocal, float scale, int i) {
    // Same f32 operations as pptbf_eval.glsl: Xr = oxl + f32(i)·f32(s); db = floor(Xr/B).
    float xr = originLocal + static_cast<float>(i) * scale;
    float db = std::floor(xr / static_cast<float>(kBlockSize));
    return {xr - db * static_cast<float>(kBlockSize), static_cast<int>(db)};
}

PlaneBlocks makePlaneBlocks(const Params& params, const Window& w) {
    if (!(w.scale > 0.0) || !std::isfinite(w.scale)) throw std::invalid_argument("window scale must be > 0");
    if (w.width < 1 || w.height < 1) throw std::invalid_argument("window size must be at least 1×1");
    if (!std::isfinite(w.ox) || !std::isfinite(w.oy) || std::fabs(w.ox) > 0x1p52 || std::fabs(w.oy) > 0x1p52)
        throw std::invalid_argument("window origin out of range (|origin| must be < 2^52 world units)");
    const double B = kBlockSize;
    PlaneBlocks pb;
    double bx0 = std::floor(w.ox / B), by0 = std::floor(w.oy / B);
    if (std::fabs(bx0) > 2147483000.0 || std::fabs(by0) > 2147483000.0)
        throw std::invalid_argument("window origin out of range");
    pb.bx0 = static_cast<int32_t>(bx0);
    pb.by0 = static_cast<int32_t>(by0);
    pb.oxl = static_cast<float>(w.ox - bx0 * B);
    pb.oyl = static_cast<float>(w.oy - by0 * B);
    if (pb.oxl >= static_cast<float>(B)) pb.oxl = 0.0f, pb.bx0 += 1;  // rounding up to B
    if (pb.oyl >= static_cast<float>(B)) pb.oyl = 0.0f, pb.by0 += 1;
    pb.scale = static_cast<float>(w.scale);
    const double Px = kModelPeriodX, Py = modelPeriodY(params);
    pb.periodX = static_cast<float>(Px);
    pb.periodY = static_cast<float>(Py);

    const int ncols = localCoord(pb.oxl, pb.scale, w.width - 1).block + 1;
    const int nrows = localCoord(pb.oyl, pb.scale, w.height - 1).block + 1;

    // Host → uniform values exactly as the shader sees them (f32), then promoted to double.
    const float zoomf = kRefImageSize / static_cast<float>(params.resolution());
    const double zoom = zoomf;
    const double ft = params.turbulenceFrequency();
    const double rescalex = params.aspectRatio();
    const float alpha = params.rotationRadians();
    const double c = std::cos(-alpha), s = std::sin(-alpha);  // f32 cos/sin, as the shader
    const double octave[4] = {0.5, 1.0, 2.0, 4.0};

    auto entry = [&](double blockIndex, bool column) {
        BlockEntry e{};
        const double world = blockIndex * (B / static_cast<double>(kRefImageSize));  // in units of xx
        for (int o = 0; o < 4; ++o) e.noise[o] = reduced(ft * zoom * octave[o] * world, 1024.0);
        if (column) {
            e.modelX = reduced((world * c) / rescalex * zoom, Px);
            e.modelY = reduced((-world * s) * zoom, Py);
        } else {
            e.modelX = reduced((world * s) / rescalex * zoom, Px);
            e.modelY = reduced((world * c) * zoom, Py);
        }
        return e;
    };
    pb.columns.reserve(ncols);
    for (int k = 0; k < ncols; ++k) pb.columns.push_back(entry(static_cast<double>(pb.bx0) + k, true));
    pb.rows.reserve(nrows);
    for (int k = 0; k < nrows; ++k) pb.rows.push_back(entry(static_cast<double>(pb.by0) + k, false));
    return pb;
}

}  // namespace spt::pptbf
