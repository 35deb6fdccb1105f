#include "engine/structure/edt_reference.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace spt::structure {
namespace {

// A rational num/den with den > 0: the abscissa where two parabolas of the envelope meet.
struct Rational {
  int64_t num;
  int64_t den;
};
bool lessEqual(Rational a, Rational b) { return a.num * b.den <= b.num * a.den; }
bool lessThanInt(Rational a, int64_t q) { return a.num < q * a.den; }

// 1-D squared distance transform (Felzenszwalb–Huttenlocher): d[q] = min_p f[p] + (q − p)² over
// the p with finite f[p], kEdtInfinity if there is none. Exact in int64; f and d are distinct.
void edt1d(const int64_t* f, int n, int64_t* d, std::vector<int>& v, std::vector<Rational>& z) {
  int k = -1;  // index of the last parabola of the lower envelope
  for (int q = 0; q < n; ++q) {
    if (f[q] >= kEdtInfinity) continue;
    Rational s{0, 1};
    while (k >= 0) {
      const int p = v[k];
      s = Rational{(f[q] + int64_t(q) * q) - (f[p] + int64_t(p) * p), 2 * int64_t(q - p)};
      if (k > 0 && lessEqual(s, z[k])) {
        --k;  // parabola p is nowhere below both its neighbours: drop it
        continue;
      }
      break;
    }
    ++k;
    v[k] = q;
    z[k] = s;  // z[0] is never read: it stands for −infinity
  }
  if (k < 0) {
    std::fill(d, d + n, kEdtInfinity);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (j < k && lessThanInt(z[j + 1], q)) ++j;
    const int64_t dq = q - v[j];
    d[q] = dq * dq + f[v[j]];
  }
}

Grid<float> signedFromHalves(const Binary& structure, const Grid<int64_t>& toBackground,
                             const Grid<int64_t>& toForeground, float clamp) {
  Grid<float> out(structure.width, structure.height);
  for (std::size_t k = 0; k < out.size(); ++k)
    out.data[k] = structure.data[k] ? clampedDistance(toBackground.data[k], clamp)
                                    : -clampedDistance(toForeground.data[k], clamp);
  return out;
}

}  // namespace

Grid<int64_t> squaredEdt(const Binary& seeds) {
  const int W = seeds.width, H = seeds.height;
  Grid<int64_t> g(W, H);
  for (std::size_t k = 0; k < seeds.size(); ++k) g.data[k] = seeds.data[k] ? 0 : kEdtInfinity;
  const int n = std::max(W, H);
  std::vector<int> v(std::max(n, 1));
  std::vector<Rational> z(std::max(n, 1) + 1);
  std::vector<int64_t> in(std::max(n, 1)), out(std::max(n, 1));
  for (int i = 0; i < W; ++i) {  // along columns (j) first, then along rows (i)
    for (int j = 0; j < H; ++j) in[j] = g(i, j);
    edt1d(in.data(), H, out.data(), v, z);
    for (int j = 0; j < H; ++j) g(i, j) = out[j];
  }
  for (int j = 0; j < H; ++j) {
    for (int i = 0; i < W; ++i) in[i] = g(i, j);
    edt1d(in.data(), W, out.data(), v, z);
    for (int i = 0; i < W; ++i) g(i, j) = out[i];
  }
  return g;
}

Grid<int64_t> squaredEdtBruteForce(const Binary& seeds) {
  const int W = seeds.width, H = seeds.height;
  std::vector<std::pair<int, int>> list;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      if (seeds(i, j)) list.emplace_back(i, j);
  Grid<int64_t> g(W, H, kEdtInfinity);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      int64_t best = kEdtInfinity;
      for (auto [x, y] : list) {
        const int64_t dx = x - i, dy = y - j;
        best = std::min(best, dx * dx + dy * dy);
      }
      g(i, j) = best;
    }
  return g;
}

float clampedDistance(int64_t d2, float clamp) {
  if (d2 >= kEdtInfinity || double(d2) >= double(clamp) * double(clamp)) return clamp;
  return std::sqrt(float(d2));
}

Binary complement(const Binary& structure) {
  Binary out(structure.width, structure.height);
  for (std::size_t k = 0; k < out.size(); ++k) out.data[k] = structure.data[k] ? 0 : 1;
  return out;
}

Grid<float> signedDistance(const Binary& structure, float clamp) {
  return signedFromHalves(structure, squaredEdt(complement(structure)), squaredEdt(structure),
                          clamp);
}

Grid<float> signedDistanceBruteForce(const Binary& structure, float clamp) {
  return signedFromHalves(structure, squaredEdtBruteForce(complement(structure)),
                          squaredEdtBruteForce(structure), clamp);
}

}  // namespace spt::structure
