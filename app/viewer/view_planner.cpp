#include "app/viewer/view_planner.h"

#include <algorithm>
#include <cmath>

namespace spt::viewer {

glm::ivec4 tileScreenRect(const ViewCamera& cam, double wx, double wy, double tileScale, int tileSize) {
  const double ax = (cam.ox - wx) / tileScale, ay = (cam.oy - wy) / tileScale, b = cam.scale / tileScale;
  const double H1 = double(cam.height) - 1.0;
  auto clampi = [](double v) { return int(std::clamp(v, -1e9, 1e9)); };
  // Pixel x shows tile column floor(ax + x·b + 0.5): inside for ax + x·b ∈ [−½, T − ½).
  const int x0 = clampi(std::floor((-0.5 - ax) / b)) - 1;
  const int x1 = clampi(std::ceil((tileSize - 0.5 - ax) / b)) + 1;
  const int y0 = clampi(std::floor(H1 - (tileSize - 0.5 - ay) / b)) - 1;
  const int y1 = clampi(std::ceil(H1 - (-0.5 - ay) / b)) + 2;
  return {x0, y0, x1, y1};
}

}  // namespace spt::viewer
