#pragma once
// Small dense linear algebra for the exemplar analysis and the quality metrics: covariance and
// the leading eigenvectors of a symmetric matrix (cyclic Jacobi), in double precision.
#include <cstddef>
#include <vector>

namespace spt::synthesis {

// Accumulates mean and covariance of n-dimensional samples.
class Covariance {
 public:
  explicit Covariance(int n) : n_(n), sum_(n, 0.0), outer_(std::size_t(n) * n, 0.0) {}
  void add(const float* v);
  std::vector<double> mean() const;
  std::vector<double> matrix() const;  // n×n, row-major, unbiased by count (divided by count)
  int dims() const { return n_; }
  long long count() const { return count_; }

 private:
  int n_;
  long long count_ = 0;
  std::vector<double> sum_, outer_;
};

// The k leading eigenvectors (rows of the result, k×n, unit length, sign fixed so that the
// largest-magnitude entry is positive) of the symmetric n×n matrix a; eigenvalues descending.
std::vector<double> leadingEigenvectors(std::vector<double> a, int n, int k,
                                        std::vector<double>* eigenvalues = nullptr);

}  // namespace spt::synthesis
