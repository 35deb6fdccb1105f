#include "estimator/structure_distance.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace spt::estimator {
namespace {

// 32 pixels of row y starting at pixel x (any integer; outside the row: 0).
uint32_t bits32(const PackedImage& im, int y, int x) {
  const int w = x >> 5, s = x & 31;
  auto word = [&](int i) -> uint32_t { return i >= 0 && i < im.stride ? im.words[size_t(y) * im.stride + size_t(i)] : 0u; };
  const uint32_t lo = word(w);
  if (s == 0) return lo;
  return (lo >> s) | (word(w + 1) << (32 - s));
}

}  // namespace

AreaDistribution componentAreas(const PackedImage& im) {
  // Connected components (4-connected) of each phase: area-weighted log2-area distribution.
  const int W = im.width, H = im.height;
  AreaDistribution out = {};
  std::vector<uint8_t> seen(size_t(W) * H, 0);
  std::vector<int> stack;
  double total[2] = {0, 0};
  for (int y0 = 0; y0 < H; ++y0)
    for (int x0 = 0; x0 < W; ++x0) {
      if (seen[size_t(y0) * W + x0]) continue;
      const int phase = im.at(x0, y0) ? 1 : 0;
      uint64_t area = 0;
      stack.assign(1, y0 * W + x0);
      seen[size_t(y0) * W + x0] = 1;
      while (!stack.empty()) {
        const int p = stack.back();
        stack.pop_back();
        ++area;
        const int x = p % W, y = p / W;
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || nx[k] >= W || ny[k] < 0 || ny[k] >= H) continue;
          const size_t q = size_t(ny[k]) * W + size_t(nx[k]);
          if (seen[q] || (im.at(nx[k], ny[k]) ? 1 : 0) != phase) continue;
          seen[q] = 1;
          stack.push_back(int(q));
        }
      }
      const int bin = std::min(int(std::bit_width(area)) - 1, kAreaOctaves - 1);
      out[phase][size_t(bin)] += double(area);
      total[phase] += double(area);
    }
  for (int p = 0; p < 2; ++p)
    if (total[p] > 0)
      for (double& v : out[p]) v /= total[p];
  return out;
}

double granulometryDistance(const std::array<double, kAreaOctaves>& a, const std::array<double, kAreaOctaves>& b) {
  double ca = 0, cb = 0, emd = 0;
  for (int i = 0; i < kAreaOctaves; ++i) {
    ca += a[size_t(i)];
    cb += b[size_t(i)];
    emd += std::fabs(ca - cb);
  }
  return emd / double(kAreaOctaves - 1);
}

StructureStats structureStats(const PackedImage& im) {
  StructureStats st;
  const int W = im.width, H = im.height;
  uint64_t fg = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; x += 32) {
      const int n = std::min(32, W - x);
      fg += std::popcount(bits32(im, y, x) & (n == 32 ? ~0u : ((1u << n) - 1u)));
    }
  const double c = double(fg) / (double(W) * H);
  st.coverage = c;
  const int R = kDistanceRadius;
  for (int dy = 0; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      if (dx * dx + dy * dy > R * R || (dy == 0 && dx <= 0)) continue;
      const int xlo = std::max(0, -dx), xhi = std::min(W, W - dx), yhi = H - dy;
      uint64_t n11 = 0, pairs = 0;
      if (xhi > xlo && yhi > 0) {
        pairs = uint64_t(xhi - xlo) * uint64_t(yhi);
        for (int y = 0; y < yhi; ++y)
          for (int x = xlo; x < xhi; x += 32) {
            const int n = std::min(32, xhi - x);
            const uint32_t mask = n == 32 ? ~0u : ((1u << n) - 1u);
            n11 += std::popcount(bits32(im, y, x) & bits32(im, y + dy, x + dx) & mask);
          }
      }
      const double var = c * (1 - c);
      st.rho.push_back(pairs && var > 0 ? float((double(n11) / double(pairs) - c * c) / var) : 0.0f);
    }
  st.areas = componentAreas(im);
  return st;
}

StructureDistanceParts structureDistanceParts(const StructureStats& a, const StructureStats& b) {
  double s = 0;
  const size_t n = std::min(a.rho.size(), b.rho.size());
  for (size_t i = 0; i < n; ++i) s += double(a.rho[i] - b.rho[i]) * double(a.rho[i] - b.rho[i]);
  StructureDistanceParts p;
  p.rho = n ? std::sqrt(s / double(n)) : 0.0;
  p.coverage = std::fabs(a.coverage - b.coverage);
  p.granulometryBg = granulometryDistance(a.areas[0], b.areas[0]);
  p.granulometryFg = granulometryDistance(a.areas[1], b.areas[1]);
  return p;
}

double structureDistance(const StructureStats& a, const StructureStats& b) { return structureDistanceParts(a, b).total(); }

}  // namespace spt::estimator
