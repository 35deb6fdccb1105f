#include "engine/synthesis/quality.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <thread>

#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/linalg.h"
#include "engine/synthesis/patch_index.h"

namespace spt::synthesis {
namespace {

constexpr int kPatchDims = 75;   // 5×5 RGB
constexpr int kSelfExclude = 4;  // exemplar self-energy: the patches overlapping its own are not "other"

void patchAt(const std::vector<glm::vec4>& img, int w, int x, int y, float* out) {
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const glm::vec4& v = img[size_t(y + dy) * w + (x + dx)];
      *out++ = v.x; *out++ = v.y; *out++ = v.z;
    }
}

// Exact nearest 5×5 patch of an image (all positions 2 px from the border), by FLANN's kd-tree
// (patch_index.h). The tree holds the patches rotated into their principal axes: a rotation
// keeps every distance, and FLANN splits on the widest dimension, which then is a leading
// component, where patches differ most (in the plain RGB dims the search was ~8× slower). The
// squared distance of the hit is summed again in double from the image, so the metric does not
// depend on the rotation's or FLANN's float rounding.
class NearestPatch {
 public:
  NearestPatch(const std::vector<glm::vec4>& img, int w, int h)
      : img_(img), w_(w), index_(rotatedPatches(img, w, h), kPatchDims, positions(w, h)) {}

  // Squared distance to the nearest patch not within Chebyshev distance `exclude` of `skip`
  // (exclude < 0: any patch).
  double dist2(const float* q, glm::ivec2 skip, int exclude, std::vector<PatchIndex<float>::Hit>& hits) const {
    float rq[kPatchDims];
    rotate(q, rq);
    index_.nearest(rq, 1, skip, exclude, hits);
    if (hits.empty()) return 0.0;
    const glm::ivec2 p = index_.position(hits[0].row);
    float f[kPatchDims];
    patchAt(img_, w_, p.x, p.y, f);
    double s = 0.0;
    for (int d = 0; d < kPatchDims; ++d) s += double(f[d] - q[d]) * (f[d] - q[d]);
    return s;
  }

 private:
  static std::vector<glm::ivec2> positions(int w, int h) {
    std::vector<glm::ivec2> pos;
    for (int y = 2; y < h - 2; ++y)
      for (int x = 2; x < w - 2; ++x) pos.push_back({x, y});
    return pos;
  }

  std::vector<float> rotatedPatches(const std::vector<glm::vec4>& img, int w, int h) {
    const std::vector<glm::ivec2> pos = positions(w, h);
    std::vector<float> rows(pos.size() * kPatchDims);
    for (size_t i = 0; i < pos.size(); ++i) patchAt(img, w, pos[i].x, pos[i].y, &rows[i * kPatchDims]);
    Covariance cov(kPatchDims);
    for (size_t i = 0; i < pos.size(); i += 7) cov.add(&rows[i * kPatchDims]);
    const std::vector<double> mean = cov.mean();
    const std::vector<double> axes = leadingEigenvectors(cov.matrix(), kPatchDims, kPatchDims);
    for (int d = 0; d < kPatchDims; ++d) {
      mean_[d] = float(mean[d]);
      for (int e = 0; e < kPatchDims; ++e) axesT_[d * kPatchDims + e] = float(axes[size_t(e) * kPatchDims + d]);
    }
    float r[kPatchDims];
    for (size_t i = 0; i < pos.size(); ++i) {
      rotate(&rows[i * kPatchDims], r);
      std::copy_n(r, kPatchDims, &rows[i * kPatchDims]);
    }
    return rows;
  }

  // out = axes · (v − mean), as a sum of columns (the loop the compiler vectorizes).
  void rotate(const float* v, float* out) const {
    std::fill_n(out, kPatchDims, 0.0f);
    for (int d = 0; d < kPatchDims; ++d) {
      const float c = v[d] - mean_[d];
      const float* col = &axesT_[d * kPatchDims];
      for (int e = 0; e < kPatchDims; ++e) out[e] += col[e] * c;
    }
  }

  const std::vector<glm::vec4>& img_;
  int w_;
  // Declared before index_: rotatedPatches() sets them while index_ is being built.
  float mean_[kPatchDims];
  float axesT_[kPatchDims * kPatchDims];  // [d][e]: component d of principal axis e
  PatchIndex<float> index_;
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
  const NearestPatch index(ex, ew, eh);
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
        std::vector<PatchIndex<float>::Hit> hits;
        for (size_t i = t; i < pts.size(); i += threads) {
          patchAt(img, W, pts[i].x, pts[i].y, q);
          const double d2 = index.dist2(q, pts[i], self ? kSelfExclude : -1, hits);
          sum[t] += std::sqrt(d2 / kPatchDims);
        }
      });
    for (auto& th : pool) th.join();
    return std::accumulate(sum.begin(), sum.end(), 0.0) / double(std::max<size_t>(1, pts.size()));
  };
  outputEnergy = run(out, w, grid(w, h), false);
  exemplarEnergy = run(ex, ew, grid(ew, eh), true);
}

double borderShare(const std::vector<glm::ivec2>& coords, int exWidth, int exHeight) {
  if (coords.empty()) return 0.0;
  size_t n = 0;
  for (const glm::ivec2& u : coords) n += u.x <= 1 || u.y <= 1 || u.x >= exWidth - 2 || u.y >= exHeight - 2;
  return double(n) / double(coords.size());
}

double duplicateShare(const std::vector<glm::ivec2>& coords, int w, int h) {
  size_t pairs = 0, same = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::ivec2 u = coords[size_t(y) * w + x];
      if (x + 1 < w) {
        ++pairs;
        same += u == coords[size_t(y) * w + x + 1];
      }
      if (y + 1 < h) {
        ++pairs;
        same += u == coords[size_t(y + 1) * w + x];
      }
    }
  return pairs ? double(same) / double(pairs) : 0.0;
}

QualityReport measureQuality(const std::vector<glm::ivec2>& coords, const std::vector<glm::vec4>& albedo, int w,
                             int h, const std::vector<glm::vec4>& tg, const ExemplarAnalysis& ex, int patchSamples) {
  QualityReport q;
  q.structureAdherence = ex.hasGuidance ? structureAdherence(coords, tg, ex) : 1.0;
  q.largestVerbatim = largestVerbatim(coords, w, h);
  q.borderShare = borderShare(coords, ex.width, ex.height);
  q.duplicateShare = duplicateShare(coords, w, h);
  std::vector<glm::vec4> exAlbedo(ex.pixels());
  for (size_t i = 0; i < exAlbedo.size(); ++i)
    exAlbedo[i] = {ex.maps[0].rgba[4 * i], ex.maps[0].rgba[4 * i + 1], ex.maps[0].rgba[4 * i + 2], 1.0f};
  q.colourEmd = colourEmd(albedo, exAlbedo, std::min(3, std::max(1, ex.maps[0].channels)));
  patchEnergy(albedo, w, h, exAlbedo, ex.width, ex.height, patchSamples, q.patchEnergy, q.exemplarPatchEnergy);
  q.patchEnergyRatio = q.exemplarPatchEnergy > 0 ? q.patchEnergy / q.exemplarPatchEnergy : 0.0;
  return q;
}

}  // namespace spt::synthesis
