#include "engine/synthesis/kcoherence.h"

#include <algorithm>
#include <thread>

#include "engine/synthesis/common.h"
#include "engine/synthesis/patch_index.h"

namespace spt::synthesis {
namespace {

// FLANN's eps for the search (patch_index.h): with the `checks` budget, it spends the budget near
// the query. Measured on the cells exemplar at 64 checks: picked candidates' mean squared
// distance 1.84e5 (2.02e5 with eps 0; the former best-bin-first tree: 1.73e5, exact: 1.57e5).
constexpr float kEps = 10.0f;

}  // namespace

std::vector<uint32_t> buildKCoherence(const int32_t* nbh, int w, int h, int spacing, const KCoherenceOptions& o) {
  const int K = std::max(o.k, 0);
  std::vector<uint32_t> out(size_t(w) * h * K);
  if (K == 0) return out;
  const int st = std::max(1, spacing / 2);
  const int gw = (w + st - 1) / st, gh = (h + st - 1) / st;
  auto gridX = [&](int gx) { return std::min(gx * st + st / 2, w - 1); };
  auto gridY = [&](int gy) { return std::min(gy * st + st / 2, h - 1); };
  // The grid points' neighbourhoods as doubles: their squared distances (up to ~10^10) are then
  // exact in FLANN's sums. Rows are in grid order, which is the order of the packed positions,
  // so the index's ties by row are the ties by position.
  std::vector<double> rows(size_t(gw) * gh * kNbhDims);
  std::vector<glm::ivec2> positions(size_t(gw) * gh);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int x = gridX(gx), y = gridY(gy);
      const size_t g = size_t(gy) * gw + gx;
      std::copy_n(&nbh[(size_t(y) * w + x) * kNbhDims], kNbhDims, &rows[g * kNbhDims]);
      positions[g] = {x, y};
    }
  const PatchIndex<double> index(std::move(rows), kNbhDims, std::move(positions));
  const int r = std::max(2, std::min(o.exclude * spacing, std::min(w, h) / 8));
  const int m = std::min(4 * K + 8, 48);
  std::vector<uint32_t> grid(size_t(gw) * gh * K);
  const int threads = std::max(1, std::min(o.threads, gh));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      std::vector<PatchIndex<double>::Hit> hits;
      std::vector<uint32_t> found, picked;
      double q[kNbhDims];
      for (int gy = t; gy < gh; gy += threads)
        for (int gx = 0; gx < gw; ++gx) {
          const int x = gridX(gx), y = gridY(gy);
          std::copy_n(&nbh[(size_t(y) * w + x) * kNbhDims], kNbhDims, q);
          index.nearest(q, m, {x, y}, r, hits, o.checks, kEps);
          found.clear();
          for (const auto& hit : hits) {
            const glm::ivec2 p = index.position(hit.row);
            found.push_back(packCoord(p.x, p.y));
          }
          picked.clear();
          auto far = [&](uint32_t a) {
            for (uint32_t b : picked)
              if (std::abs(int(a & 0xffffu) - int(b & 0xffffu)) <= r && std::abs(int(a >> 16) - int(b >> 16)) <= r)
                return false;
            return true;
          };
          for (uint32_t id : found)
            if (int(picked.size()) < K && far(id)) picked.push_back(id);
          for (uint32_t id : found)  // not enough separated ones: the best others
            if (int(picked.size()) < K && std::find(picked.begin(), picked.end(), id) == picked.end())
              picked.push_back(id);
          while (int(picked.size()) < K) picked.push_back(packCoord(x, y));
          std::copy(picked.begin(), picked.end(), &grid[(size_t(gy) * gw + gx) * K]);
        }
    });
  for (auto& th : pool) th.join();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int gx = x / st, gy = y / st;
      const int dx = x - gridX(gx), dy = y - gridY(gy);
      const uint32_t* g = &grid[(size_t(gy) * gw + gx) * K];
      uint32_t* o2 = &out[(size_t(y) * w + x) * K];
      for (int j = 0; j < K; ++j) {
        const int cx = std::clamp(int(g[j] & 0xffffu) + dx, 0, w - 1);
        const int cy = std::clamp(int(g[j] >> 16) + dy, 0, h - 1);
        o2[j] = packCoord(cx, cy);
      }
    }
  return out;
}

}  // namespace spt::synthesis
