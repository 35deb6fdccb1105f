#include "engine/synthesis/linalg.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace spt::synthesis {

void Covariance::add(const float* v) {
  ++count_;
  for (int i = 0; i < n_; ++i) {
    const double vi = v[i];
    sum_[i] += vi;
    double* row = &outer_[size_t(i) * n_];
    for (int j = i; j < n_; ++j) row[j] += vi * v[j];
  }
}

std::vector<double> Covariance::mean() const {
  std::vector<double> m(n_, 0.0);
  if (count_ > 0)
    for (int i = 0; i < n_; ++i) m[i] = sum_[i] / double(count_);
  return m;
}

std::vector<double> Covariance::matrix() const {
  std::vector<double> c(size_t(n_) * n_, 0.0);
  if (count_ == 0) return c;
  const auto m = mean();
  for (int i = 0; i < n_; ++i)
    for (int j = i; j < n_; ++j) {
      const double v = outer_[size_t(i) * n_ + j] / double(count_) - m[i] * m[j];
      c[size_t(i) * n_ + j] = c[size_t(j) * n_ + i] = v;
    }
  return c;
}

std::vector<double> leadingEigenvectors(std::vector<double> a, int n, int k,
                                        std::vector<double>* eigenvalues) {
  std::vector<double> v(size_t(n) * n, 0.0);
  for (int i = 0; i < n; ++i) v[size_t(i) * n + i] = 1.0;
  auto A = [&](int i, int j) -> double& { return a[size_t(i) * n + j]; };
  for (int sweep = 0; sweep < 60; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int i = 0; i < n; ++i) {
      diag += A(i, i) * A(i, i);
      for (int j = i + 1; j < n; ++j) off += A(i, j) * A(i, j);
    }
    if (off <= 1e-22 * (diag + 1e-300)) break;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        const double apq = A(p, q);
        if (std::abs(apq) < 1e-300) continue;
        const double theta = (A(q, q) - A(p, p)) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int r = 0; r < n; ++r) {  // A ← A·J
          const double arp = A(r, p), arq = A(r, q);
          A(r, p) = c * arp - s * arq;
          A(r, q) = s * arp + c * arq;
        }
        for (int r = 0; r < n; ++r) {  // A ← Jᵀ·A
          const double apr = A(p, r), aqr = A(q, r);
          A(p, r) = c * apr - s * aqr;
          A(q, r) = s * apr + c * aqr;
        }
        for (int r = 0; r < n; ++r) {  // V ← V·J (columns are eigenvectors)
          double* vr = &v[size_t(r) * n];
          const double vp = vr[p], vq = vr[q];
          vr[p] = c * vp - s * vq;
          vr[q] = s * vp + c * vq;
        }
      }
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return A(x, x) > A(y, y); });
  std::vector<double> out(size_t(k) * n, 0.0);
  if (eigenvalues) eigenvalues->assign(k, 0.0);
  for (int e = 0; e < k && e < n; ++e) {
    const int col = order[e];
    double big = 0.0;
    for (int r = 0; r < n; ++r)
      if (std::abs(v[size_t(r) * n + col]) > std::abs(big)) big = v[size_t(r) * n + col];
    const double sign = big < 0 ? -1.0 : 1.0;
    for (int r = 0; r < n; ++r) out[size_t(e) * n + r] = sign * v[size_t(r) * n + col];
    if (eigenvalues) (*eigenvalues)[e] = A(col, col);
  }
  return out;
}

}  // namespace spt::synthesis
