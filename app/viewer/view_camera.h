#pragma once
// ViewCamera: the window on the infinite plane. World units are those of `spt render` (a pixel of
// REF's 400×400 frame), y up; the view's bottom-left screen pixel sits at world (ox, oy) and
// every screen pixel is `scale` world units. Screen coordinates are pixels from the top-left
// (y down), as the mouse reports them. Pans move by whole screen pixels and zooms snap the origin
// to the new pixel lattice, so at a power-of-two scale the view is exactly the window
// `spt render --origin ox,oy --scale scale --size W x H` (tiles are on the same lattice).
#include <algorithm>
#include <cmath>

#include "engine/pptbf/plane.h"

namespace spt::viewer {

struct ViewCamera {
  static constexpr double kMinScale = 1.0 / 8.0;
  static constexpr double kMaxScale = 64.0;
  double ox = 0.0, oy = 0.0;
  double scale = 1.0;
  int width = 1280, height = 720;

  double worldX(double sx) const { return ox + sx * scale; }
  double worldY(double sy) const { return oy + (double(height) - 1.0 - sy) * scale; }
  // Content follows the mouse: a drag by (dx, dy) screen pixels (right, down) moves the origin the
  // other way in x and the same way in y (y up in the world).
  void pan(double dx, double dy) {
    ox -= std::round(dx) * scale;
    oy += std::round(dy) * scale;
  }
  // factor > 1 zooms in; the world point under screen (sx, sy) stays under it (within a pixel).
  void zoomAbout(double factor, double sx, double sy, double minScale = kMinScale, double maxScale = kMaxScale) {
    if (!(factor > 0) || !std::isfinite(factor)) return;
    const double wx = worldX(sx), wy = worldY(sy);
    double s = std::clamp(scale / factor, minScale, maxScale);
    // Close to a power of two: exactly it (wheel steps of 2^(1/4) land there every 4 notches).
    const double l = std::log2(s);
    if (std::abs(l - std::round(l)) < 1e-6) s = std::ldexp(1.0, int(std::round(l)));
    scale = s;
    ox = std::round((wx - sx * scale) / scale) * scale;
    oy = std::round((wy - (double(height) - 1.0 - sy) * scale) / scale) * scale;
  }
  // Keeps the top-left world point when the window changes size.
  void resize(int w, int h) {
    oy += double(height - h) * scale;
    width = w;
    height = h;
  }
  // Places the view's origin on its pixel lattice (after a scale set from outside).
  void snap() {
    ox = std::round(ox / scale) * scale;
    oy = std::round(oy / scale) * scale;
  }
  pptbf::Window window() const { return pptbf::Window{ox, oy, scale, width, height}; }
  // The tile level whose pixels are at least as fine as the screen's: floor(log2(scale)).
  int level() const { return int(std::floor(std::log2(scale) + 1e-9)); }
  bool operator==(const ViewCamera&) const = default;
};

}  // namespace spt::viewer
