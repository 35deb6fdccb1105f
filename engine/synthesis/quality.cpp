#include "engine/synthesis/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/linalg.h"

namespace spt::synthesis {
namespace {

constexpr int kPatchDims = 75;  // 5×5 RGB
constexpr int kTreeDims = 12;   // PCA dims the kd-tree splits on (exact search in full dims)

void patchAt(const std::vector<glm::vec4>& img, int w, int x, int y, float* out) {
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const glm::vec4& v = img[size_t(y + dy) * w + (x + dx)];
      *out++ = v.x; *out++ = v.y; *out++ = v.z;
    }
}

// Exact nearest-neighbour search over all 5×5 patches of an image: a kd-tree on a 12-D PCA
// projection (a lower bound of the full distance) pruned against the best full distance.
class PatchIndex {
 public:
  PatchIndex(const std::vector<glm::vec4>& img, int w, int h) : w_(w) {
    for (int y = 2; y < h - 2; ++y)
      for (int x = 2; x < w - 2; ++x) pos_.push_back({x, y});
    const size_t n = pos_.size();
    full_.resize(n * kPatchDims);
    for (size_t i = 0; i < n; ++i) patchAt(img, w, pos_[i].x, pos_[i].y, &full_[i * kPatchDims]);
    Covariance cov(kPatchDims);
    for (size_t i = 0; i < n; i += 7) cov.add(&full_[i * kPatchDims]);
    mean_ = cov.mean();
    const auto ev = leadingEigenvectors(cov.matrix(), kPatchDims, kTreeDims);
    basis_.assign(ev.begin(), ev.end());
    proj_.resize(n * kTreeDims);
    for (size_t i = 0; i < n; ++i) project(&full_[i * kPatchDims], &proj_[i * kTreeDims]);
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.reserve(2 * n / 8 + 16);
    build(0, int(n));
  }

  void project(const float* v, float* out) const {
    for (int e = 0; e < kTreeDims; ++e) {
      double s = 0.0;
      for (int d = 0; d < kPatchDims; ++d) s += basis_[size_t(e) * kPatchDims + d] * (v[d] - mean_[d]);
      out[e] = float(s);
    }
  }

  // Squared distance to the nearest patch not within Chebyshev distance `exclude` of `skip`.
  double nearest(const float* q, glm::ivec2 skip = {-1000, -1000}, int exclude = -1) const {
    float pq[kTreeDims];
    project(q, pq);
    double best = std::numeric_limits<double>::max();
    search(0, q, pq, skip, exclude, best);
    return best;
  }

 private:
  struct Node {
    int begin, end, dim = -1, left = -1, right = -1;
    float split = 0.0f;
  };

  int build(int begin, int end) {
    const int id = int(nodes_.size());
    nodes_.push_back({begin, end});
    if (end - begin <= 8) return id;
    float lo[kTreeDims], hi[kTreeDims];
    std::fill(lo, lo + kTreeDims, std::numeric_limits<float>::max());
    std::fill(hi, hi + kTreeDims, -std::numeric_limits<float>::max());
    for (int i = begin; i < end; ++i)
      for (int d = 0; d < kTreeDims; ++d) {
        const float v = proj_[size_t(order_[i]) * kTreeDims + d];
        lo[d] = std::min(lo[d], v);
        hi[d] = std::max(hi[d], v);
      }
    int dim = 0;
    for (int d = 1; d < kTreeDims; ++d)
      if (hi[d] - lo[d] > hi[dim] - lo[dim]) dim = d;
    const int mid = (begin + end) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end, [&](int a, int b) {
      return proj_[size_t(a) * kTreeDims + dim] < proj_[size_t(b) * kTreeDims + dim];
    });
    const float split = proj_[size_t(order_[mid]) * kTreeDims + dim];
    const int l = build(begin, mid), r = build(mid, end);
    nodes_[id].dim = dim;
    nodes_[id].split = split;
    nodes_[id].left = l;
    nodes_[id].right = r;
    return id;
  }

  void search(int id, const float* q, const float* pq, glm::ivec2 skip, int exclude, double& best) const {
    const Node& nd = nodes_[id];
    if (nd.dim < 0) {
      for (int i = nd.begin; i < nd.end; ++i) {
        const int k = order_[i];
        if (exclude >= 0 && std::abs(pos_[k].x - skip.x) <= exclude && std::abs(pos_[k].y - skip.y) <= exclude)
          continue;
        double lb = 0.0;
        const float* p = &proj_[size_t(k) * kTreeDims];
        for (int d = 0; d < kTreeDims; ++d) lb += double(p[d] - pq[d]) * (p[d] - pq[d]);
        if (lb >= best) continue;
        double s = 0.0;
        const float* f = &full_[size_t(k) * kPatchDims];
        for (int d = 0; d < kPatchDims && s < best; ++d) s += double(f[d] - q[d]) * (f[d] - q[d]);
        best = std::min(best, s);
      }
      return;
    }
    const double diff = double(pq[nd.dim]) - nd.split;
    const int first = diff < 0 ? nd.left : nd.right, second = diff < 0 ? nd.right : nd.left;
    search(first, q, pq, skip, exclude, best);
    if (diff * diff < best) search(second, q, pq, skip, exclude, best);
  }

  int w_;
  std::vector<glm::ivec2> pos_;
  std::vector<float> full_, proj_;
  std::vector<double> mean_, basis_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

double structureAdherence(const std::vector<glm::ivec2>& coords, const std::vector<glm::vec4>& tg,
                          const ExemplarAnalysis& ex) {
  size_t n = 0, ok = 0;
  for (size_t i = 0; i < coords.size(); ++i) {
    if (tg[i].z <= 0.0f) continue;
    ++n;
    const bool target = tg[i].x > 0.0f;
    const bool got = ex.foreground[size_t(coords[i].y) * ex.width + coords[i].x] != 0;
    ok += target == got;
  }
  return n ? double(ok) / double(n) : 1.0;
}

double largestVerbatim(const std::vector<glm::ivec2>& c, int w, int h) {
  std::vector<int> parent(size_t(w) * h);
  std::iota(parent.begin(), parent.end(), 0);
  auto unite = [&](int a, int b) { parent[find(parent, a)] = find(parent, b); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      if (x + 1 < w && c[i + 1] - c[i] == glm::ivec2(1, 0)) unite(i, i + 1);
      if (y + 1 < h && c[i + w] - c[i] == glm::ivec2(0, 1)) unite(i, i + w);
    }
  std::vector<int> count(parent.size(), 0);
  int best = 0;
  for (size_t i = 0; i < parent.size(); ++i) best = std::max(best, ++count[find(parent, int(i))]);
  return parent.empty() ? 0.0 : double(best) / double(parent.size());
}

double colourEmd(const std::vector<glm::vec4>& out, const std::vector<glm::vec4>& ex, int channels) {
  double total = 0.0;
  for (int c = 0; c < channels; ++c) {
    std::vector<double> ho(256, 0.0), he(256, 0.0);
    auto bin = [](float v) { return std::clamp(int(v * 256.0f), 0, 255); };
    for (const auto& v : out) ho[bin(v[c])] += 1.0 / double(out.size());
    for (const auto& v : ex) he[bin(v[c])] += 1.0 / double(ex.size());
    double co = 0.0, ce = 0.0, emd = 0.0;
    for (int b = 0; b < 256; ++b) {
      co += ho[b];
      ce += he[b];
      emd += std::abs(co - ce);
    }
    total += emd / 256.0;
  }
  return total / channels;
}

void patchEnergy(const std::vector<glm::vec4>& out, int w, int h, const std::vector<glm::vec4>& ex, int ew,
                 int eh, int samples, double& outputEnergy, double& exemplarEnergy, int threads) {
  PatchIndex index(ex, ew, eh);
  auto grid = [&](int W, int H) {
    std::vector<glm::ivec2> pts;
    const int step = std::max(1, int(std::sqrt(double(W - 4) * (H - 4) / samples)));
    for (int y = 2; y < H - 2; y += step)
      for (int x = 2; x < W - 2; x += step) pts.push_back({x, y});
    return pts;
  };
  auto run = [&](const std::vector<glm::vec4>& img, int W, const std::vector<glm::ivec2>& pts, bool self) {
    std::vector<double> sum(threads, 0.0);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        float q[kPatchDims];
        for (size_t i = t; i < pts.size(); i += threads) {
          patchAt(img, W, pts[i].x, pts[i].y, q);
          const double d2 = self ? index.nearest(q, pts[i], 4) : index.nearest(q);
          sum[t] += std::sqrt(d2 / kPatchDims);
        }
      });
    for (auto& th : pool) th.join();
    return std::accumulate(sum.begin(), sum.end(), 0.0) / double(std::max<size_t>(1, pts.size()));
  };
  outputEnergy = run(out, w, grid(w, h), false);
  exemplarEnergy = run(ex, ew, grid(ew, eh), true);
}

QualityReport measureQuality(const std::vector<glm::ivec2>& coords, const std::vector<glm::vec4>& albedo, int w,
                             int h, const std::vector<glm::vec4>& tg, const ExemplarAnalysis& ex, int patchSamples) {
  QualityReport q;
  q.structureAdherence = ex.hasGuidance ? structureAdherence(coords, tg, ex) : 1.0;
  q.largestVerbatim = largestVerbatim(coords, w, h);
  std::vector<glm::vec4> exAlbedo(ex.pixels());
  for (size_t i = 0; i < exAlbedo.size(); ++i)
    exAlbedo[i] = {ex.maps[0].rgba[4 * i], ex.maps[0].rgba[4 * i + 1], ex.maps[0].rgba[4 * i + 2], 1.0f};
  q.colourEmd = colourEmd(albedo, exAlbedo, std::min(3, std::max(1, ex.maps[0].channels)));
  patchEnergy(albedo, w, h, exAlbedo, ex.width, ex.height, patchSamples, q.patchEnergy, q.exemplarPatchEnergy);
  q.patchEnergyRatio = q.exemplarPatchEnergy > 0 ? q.patchEnergy / q.exemplarPatchEnergy : 0.0;
  return q;
}

}  // namespace spt::synthesis
