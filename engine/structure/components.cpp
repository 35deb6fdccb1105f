#include "engine/structure/components.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "engine/structure/guidance_reference.h"

namespace spt::structure {
namespace {

Binary erodeSquare3(const Binary& b) {  // pixels outside the grid do not count
  Binary out(b.width, b.height);
  for (int j = 0; j < b.height; ++j)
    for (int i = 0; i < b.width; ++i) {
      uint8_t v = b(i, j) ? 1 : 0;
      for (int dy = -1; dy <= 1 && v; ++dy)
        for (int dx = -1; dx <= 1 && v; ++dx)
          if (b.inside(i + dx, j + dy) && !b(i + dx, j + dy)) v = 0;
      out(i, j) = v;
    }
  return out;
}

uint32_t mix32(uint32_t x) {  // integer finalizer: xor-shift / odd-multiply rounds
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

}  // namespace

Components connectedComponents(const Binary& s) {
  Components out;
  out.id = Grid<int32_t>(s.width, s.height, 0);
  std::vector<std::pair<int, int>> stack;
  for (int j = 0; j < s.height; ++j)
    for (int i = 0; i < s.width; ++i) {
      if (!s(i, j) || out.id(i, j)) continue;
      const int32_t k = int32_t(out.list.size()) + 1;
      Component c{i, j, 0, i, j, i, j};
      stack.assign(1, {i, j});
      out.id(i, j) = k;
      while (!stack.empty()) {
        auto [x, y] = stack.back();
        stack.pop_back();
        ++c.size;
        c.minX = std::min(c.minX, x), c.maxX = std::max(c.maxX, x);
        c.minY = std::min(c.minY, y), c.maxY = std::max(c.maxY, y);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = x + dx, v = y + dy;
            if (s.inside(u, v) && s(u, v) && !out.id(u, v)) {
              out.id(u, v) = k;
              stack.emplace_back(u, v);
            }
          }
      }
      out.list.push_back(c);
    }
  return out;
}

bool keptBySizeFilter(const Component& c, int W, int H, const ComponentFilter& f) {
  const int ex = c.maxX - c.minX + 1, ey = c.maxY - c.minY + 1;
  if (ex > f.bigBox || ey > f.bigBox) return true;
  const int m = f.borderMargin;
  const bool away = c.minX >= m && c.minY >= m && c.maxX <= W - 1 - m && c.maxY <= H - 1 - m;
  return ex > f.minBox && ey > f.minBox && away;
}

uint32_t hash3(uint32_t seed, uint32_t x, uint32_t y) {
  return mix32(mix32(mix32(seed ^ 0x9e3779b9u) ^ x) ^ (y * 0x85ebca6bu + 0x68e31da4u));
}

float componentValue(uint32_t seed, const Component& c) {
  return float(hash3(seed, uint32_t(c.firstX), uint32_t(c.firstY)) >> 8) * 0x1p-24f;
}

ExemplarLabels exemplarLabels(const Binary& structure, const LabelOptions& o) {
  if (o.nLabels < 0) throw std::invalid_argument("exemplarLabels: nLabels < 0");
  ExemplarLabels out;
  const int W = structure.width, H = structure.height;
  out.components = connectedComponents(o.erode ? erodeSquare3(structure) : structure);
  const auto& list = out.components.list;
  out.kept.resize(list.size());
  std::vector<int> keptIdx;
  for (std::size_t k = 0; k < list.size(); ++k)
    if ((out.kept[k] = keptBySizeFilter(list[k], W, H, o.filter))) keptIdx.push_back(int(k));
  out.keptCount = int(keptIdx.size());

  std::vector<uint32_t> labelOf(list.size(), 0);
  if (o.nLabels > 0) {
    out.nLabels = o.nLabels;
    for (int k : keptIdx) labelOf[k] = labelFromValue(componentValue(o.seed, list[k]), o.nLabels);
  } else {
    out.nLabels = out.keptCount;
    std::vector<int> order = keptIdx;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return componentValue(o.seed, list[a]) < componentValue(o.seed, list[b]);
    });
    for (std::size_t r = 0; r < order.size(); ++r) labelOf[order[r]] = uint32_t(r + 1);
  }

  // Each kept component writes its label on its 3×3 dilation ∩ foreground; scan order, so the
  // later one wins. Done per pixel: the largest kept id in the 3×3 neighbourhood.
  out.label = Grid<uint32_t>(W, H, 0);
  const Grid<int32_t>& id = out.components.id;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      if (!structure(i, j)) continue;
      int32_t best = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!id.inside(i + dx, j + dy)) continue;
          const int32_t k = id(i + dx, j + dy);
          if (k > best && out.kept[k - 1]) best = k;
        }
      out.label(i, j) = best ? labelOf[best - 1] : 0;
    }
  return out;
}

}  // namespace spt::structure
