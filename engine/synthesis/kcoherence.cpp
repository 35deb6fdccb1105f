#include "engine/synthesis/kcoherence.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <queue>
#include <thread>

#include "engine/synthesis/common.h"

namespace spt::synthesis {
namespace {

constexpr int kLeaf = 12;

struct Node {
  int begin = 0, end = 0, dim = -1, left = -1, right = -1;
  int32_t split = 0;
};

class Tree {
 public:
  // pts: n × kNbhDims; ids: the point's identity (packed position), used for ties and exclusion.
  Tree(std::vector<int32_t> pts, std::vector<uint32_t> ids) : ids_(std::move(ids)) {
    const int n = int(ids_.size());
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    src_ = std::move(pts);
    nodes_.reserve(size_t(2 * n / kLeaf + 16));
    build(order, 0, n);
    // Points in leaf order, contiguous.
    pts_.resize(size_t(n) * kNbhDims);
    std::vector<uint32_t> ids2(n);
    for (int i = 0; i < n; ++i) {
      std::copy_n(&src_[size_t(order[i]) * kNbhDims], kNbhDims, &pts_[size_t(i) * kNbhDims]);
      ids2[i] = ids_[order[i]];
    }
    ids_ = std::move(ids2);
    src_.clear();
    src_.shrink_to_fit();
  }

  struct Hit {
    int64_t d;
    uint32_t id;
    bool operator<(const Hit& o) const { return d != o.d ? d < o.d : id < o.id; }
  };
  struct Branch {
    int64_t d;
    int node;
    bool operator>(const Branch& o) const { return d != o.d ? d > o.d : node > o.node; }
  };

  // Up to m best points (ascending) not within Chebyshev distance r of (qx, qy).
  void search(const int32_t* q, int qx, int qy, int r, int m, int checks, std::vector<Hit>& out,
              std::vector<Branch>& heap) const {
    out.clear();
    heap.clear();
    heap.push_back({0, 0});
    int done = 0;
    auto worst = [&] { return int(out.size()) < m ? std::numeric_limits<int64_t>::max() : out.back().d; };
    while (!heap.empty() && done < checks) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<Branch>());
      const Branch b = heap.back();
      heap.pop_back();
      if (b.d > worst()) break;
      int id = b.node;
      while (nodes_[id].dim >= 0) {
        const Node& nd = nodes_[id];
        const int64_t diff = int64_t(q[nd.dim]) - nd.split;
        const int near = diff < 0 ? nd.left : nd.right, far = diff < 0 ? nd.right : nd.left;
        heap.push_back({b.d + diff * diff, far});
        std::push_heap(heap.begin(), heap.end(), std::greater<Branch>());
        id = near;
      }
      const Node& leaf = nodes_[id];
      for (int i = leaf.begin; i < leaf.end; ++i) {
        const uint32_t pid = ids_[i];
        const int px = int(pid & 0xffffu), py = int(pid >> 16);
        if (std::abs(px - qx) <= r && std::abs(py - qy) <= r) continue;
        ++done;
        const int32_t* p = &pts_[size_t(i) * kNbhDims];
        int64_t s = 0;
        for (int k = 0; k < kNbhDims; ++k) {
          const int64_t d = int64_t(p[k]) - q[k];
          s += d * d;
        }
        const Hit h{s, pid};
        if (int(out.size()) == m && !(h < out.back())) continue;
        auto it = std::upper_bound(out.begin(), out.end(), h);
        out.insert(it, h);
        if (int(out.size()) > m) out.pop_back();
      }
    }
  }

 private:
  int build(std::vector<int>& order, int begin, int end) {
    const int id = int(nodes_.size());
    nodes_.push_back({begin, end});
    if (end - begin <= kLeaf) return id;
    int32_t lo[kNbhDims], hi[kNbhDims];
    std::fill(lo, lo + kNbhDims, std::numeric_limits<int32_t>::max());
    std::fill(hi, hi + kNbhDims, std::numeric_limits<int32_t>::min());
    for (int i = begin; i < end; ++i)
      for (int d = 0; d < kNbhDims; ++d) {
        const int32_t v = src_[size_t(order[i]) * kNbhDims + d];
        lo[d] = std::min(lo[d], v);
        hi[d] = std::max(hi[d], v);
      }
    int dim = 0;
    for (int d = 1; d < kNbhDims; ++d)
      if (int64_t(hi[d]) - lo[d] > int64_t(hi[dim]) - lo[dim]) dim = d;
    const int mid = (begin + end) / 2;
    auto key = [&](int a) { return std::pair(src_[size_t(a) * kNbhDims + dim], ids_[a]); };
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int a, int b) { return key(a) < key(b); });
    const int32_t split = src_[size_t(order[mid]) * kNbhDims + dim];
    const int l = build(order, begin, mid), r = build(order, mid, end);
    nodes_[id].dim = dim;
    nodes_[id].split = split;
    nodes_[id].left = l;
    nodes_[id].right = r;
    return id;
  }

  std::vector<int32_t> src_, pts_;
  std::vector<uint32_t> ids_;
  std::vector<Node> nodes_;
};

}  // namespace

std::vector<uint32_t> buildKCoherence(const int32_t* nbh, int w, int h, int spacing, const KCoherenceOptions& o) {
  const int K = std::max(o.k, 0);
  std::vector<uint32_t> out(size_t(w) * h * K);
  if (K == 0) return out;
  const int st = std::max(1, spacing / 2);
  const int gw = (w + st - 1) / st, gh = (h + st - 1) / st;
  auto gridX = [&](int gx) { return std::min(gx * st + st / 2, w - 1); };
  auto gridY = [&](int gy) { return std::min(gy * st + st / 2, h - 1); };
  std::vector<int32_t> pts(size_t(gw) * gh * kNbhDims);
  std::vector<uint32_t> ids(size_t(gw) * gh);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int x = gridX(gx), y = gridY(gy);
      const size_t g = size_t(gy) * gw + gx;
      std::copy_n(&nbh[(size_t(y) * w + x) * kNbhDims], kNbhDims, &pts[g * kNbhDims]);
      ids[g] = packCoord(x, y);
    }
  const Tree tree(std::move(pts), std::move(ids));
  const int r = std::max(2, std::min(o.exclude * spacing, std::min(w, h) / 8));
  const int m = std::min(4 * K + 8, 48);
  std::vector<uint32_t> grid(size_t(gw) * gh * K);
  const int threads = std::max(1, std::min(o.threads, gh));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      std::vector<Tree::Hit> hits;
      std::vector<Tree::Branch> heap;
      std::vector<uint32_t> picked;
      for (int gy = t; gy < gh; gy += threads)
        for (int gx = 0; gx < gw; ++gx) {
          const int x = gridX(gx), y = gridY(gy);
          tree.search(&nbh[(size_t(y) * w + x) * kNbhDims], x, y, r, m, o.checks, hits, heap);
          picked.clear();
          auto far = [&](uint32_t a) {
            for (uint32_t b : picked)
              if (std::abs(int(a & 0xffffu) - int(b & 0xffffu)) <= r && std::abs(int(a >> 16) - int(b >> 16)) <= r)
                return false;
            return true;
          };
          for (const auto& hit : hits)
            if (int(picked.size()) < K && far(hit.id)) picked.push_back(hit.id);
          for (const auto& hit : hits)  // not enough separated ones: the best others
            if (int(picked.size()) < K && std::find(picked.begin(), picked.end(), hit.id) == picked.end())
              picked.push_back(hit.id);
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
