#include "engine/synthesis/patch_index.h"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <flann/util/result_set.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace spt::synthesis {
namespace {

constexpr int kLeafSize = 20;  // points per leaf (FLANN's default is 10; 20 measured faster for 75-D patches)

// FLANN's squared L2 distance, also counting the points it measures on the calling thread: the
// budget of an approximate search is a number of measured points, a limit FLANN's single
// kd-tree does not have (it ignores SearchParams::checks).
template <class T>
struct CountingL2 : flann::L2<T> {
  using ResultType = typename flann::L2<T>::ResultType;
  static inline thread_local long long measured = 0;

  template <class It1, class It2>
  ResultType operator()(It1 a, It2 b, size_t size, ResultType worst = -1) const {
    ++measured;
    return flann::L2<T>::operator()(a, b, size, worst);
  }
};

// Collects the `count` nearest points outside the exclusion zone while FLANN searches. FLANN
// offers every point it measures and that is nearer than worstDist() to the result set; dropping
// the zone's points here keeps the search exact with the final count-th distance as its pruning
// bound (asking FLANN for the (2·exclude + 1)² + count nearest and filtering afterwards would be
// exact too, but searches for up to hundreds of neighbours per query).
template <class D, class Hit>
class OutsideZone final : public flann::ResultSet<D> {
 public:
  OutsideZone(const std::vector<glm::ivec2>& positions, glm::ivec2 centre, int exclude, int count, int budget,
              std::vector<Hit>& hits)
      : positions_(positions), centre_(centre), exclude_(exclude), count_(size_t(count)), budget_(budget),
        start_(CountingL2<D>::measured), hits_(hits) {
    hits_.clear();
  }

  bool full() const override { return hits_.size() == count_; }

  // FLANN keeps a point only when its distance is below worstDist(); reporting the next value
  // above the current worst lets a point at exactly that distance through, so that equal
  // distances are ordered by row here and not by the order the tree visits them. Once `budget`
  // points outside the zone were measured it reports −1, below any distance: FLANN finishes the
  // leaf it is in and prunes every branch it has left.
  D worstDist() const override {
    if (budget_ > 0 && CountingL2<D>::measured - start_ - inZone_ >= budget_) return D(-1);
    return worst_;
  }

  void addPoint(D dist, size_t index) override {
    const glm::ivec2 p = positions_[index];
    if (exclude_ >= 0 && std::abs(p.x - centre_.x) <= exclude_ && std::abs(p.y - centre_.y) <= exclude_) {
      ++inZone_;
      return;
    }
    const Hit h{double(dist), int(index)};
    auto before = [](const Hit& a, const Hit& b) { return a.dist2 != b.dist2 ? a.dist2 < b.dist2 : a.row < b.row; };
    if (full() && !before(h, hits_.back())) return;
    hits_.insert(std::upper_bound(hits_.begin(), hits_.end(), h, before), h);
    if (hits_.size() > count_) hits_.pop_back();
    if (full()) worst_ = std::nextafter(D(hits_.back().dist2), std::numeric_limits<D>::max());
  }

 private:
  const std::vector<glm::ivec2>& positions_;
  glm::ivec2 centre_;
  int exclude_;
  size_t count_;
  long long budget_;  // measured points outside the zone before the search stops (0: no limit)
  long long start_;   // CountingL2::measured when the search began
  long long inZone_ = 0;  // zone points offered (the budget counts the unoffered ones too)
  std::vector<Hit>& hits_;
  D worst_ = std::numeric_limits<D>::max();
};

}  // namespace

template <class T>
struct PatchIndex<T>::Flann {
  // reorder = true: FLANN keeps a copy of the rows in leaf order, twice the memory for a search
  // ~1.5× faster on the 75-D patches than reading them from rows_ in place.
  explicit Flann(const flann::Matrix<T>& data) : index(data, flann::KDTreeSingleIndexParams(kLeafSize, true)) {}
  flann::KDTreeSingleIndex<CountingL2<T>> index;
};

template <class T>
PatchIndex<T>::PatchIndex(std::vector<T> rows, int dims, std::vector<glm::ivec2> positions)
    : rows_(std::move(rows)), positions_(std::move(positions)) {
  if (positions_.empty()) return;
  flann_ = std::make_unique<Flann>(flann::Matrix<T>(rows_.data(), positions_.size(), size_t(dims)));
  flann_->index.buildIndex();
}

template <class T>
PatchIndex<T>::~PatchIndex() = default;

template <class T>
void PatchIndex<T>::nearest(const T* query, int count, glm::ivec2 centre, int exclude, std::vector<Hit>& out,
                            int budget, float eps) const {
  out.clear();
  if (!flann_ || count <= 0) return;
  OutsideZone<T, Hit> result(positions_, centre, exclude, count, std::max(budget, 0), out);
  // The single kd-tree ignores checks (the budget is ours); eps = 0 is an exact search.
  flann_->index.findNeighbors(result, query, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED, eps, false));
}

template class PatchIndex<float>;
template class PatchIndex<double>;

}  // namespace spt::synthesis
