#pragma once
// World-aligned tiles of one kind and level: where a tile lies, and which tiles the display shows
// for a world range (the planner's only geometry; header-only, tested without a window).
#include <cmath>
#include <cstdint>

namespace spt::viewer {

struct TileGeometry {
  double scale;  // world units per tile pixel
  int size;      // core pixels
  double wx(int64_t tx) const { return double(tx) * size * scale; }
  double wy(int64_t ty) const { return double(ty) * size * scale; }
};

// Tile index range [lo, hi] whose pixels the display shows for world range [a, b]: a world
// position w shows tile pixel floor(w / scale + ½) (view_resample.comp, the compositor's 1:1
// copies), so the range is that of the pixels round(a) … round(b). A slack of kRangeSlack pixel on
// both sides covers the shader's f32 rounding at exact half-pixel positions. (It was half a pixel
// on the low side: at 1:1 with the view's origin on a tile corner, the default view, that asked
// for a column and a row of tiles no pixel shows: 24 tiles for a 1280×720 view that needs 15.)
inline constexpr double kRangeSlack = 1e-3;
inline void tileRange(double a, double b, const TileGeometry& g, int64_t& lo, int64_t& hi) {
  lo = int64_t(std::floor((a / g.scale + 0.5 - kRangeSlack) / g.size));
  hi = int64_t(std::floor((b / g.scale + 0.5 + kRangeSlack) / g.size));
}

}  // namespace spt::viewer
