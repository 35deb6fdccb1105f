#pragma once
// The one nearest-neighbour index of the synthesis code: fixed-length vectors (a 5×5 patch, a
// projected neighbourhood) that each belong to an image position, searched for the nearest ones
// that are not near a given position. The patch-energy metric (quality.cpp, exact) and the
// k-coherence sets (kcoherence.cpp, approximate) both use it.
//
// It wraps FLANN's single kd-tree (flann::KDTreeSingleIndex), which is built without random
// numbers: the same input gives the same answer on every run and on every thread. FLANN's
// approximate KDTreeIndex would not (Debian's 1.9.2 shuffles its points with std::random_device).
#include <glm/vec2.hpp>

#include <memory>
#include <vector>

namespace spt::synthesis {

// T is the type FLANN computes squared distances in: float for the patch metric (values in
// [0, 1]), double for integer vectors whose squared distances must be exact (k-coherence).
template <class T>
class PatchIndex {
 public:
  struct Hit {
    double dist2;  // squared L2 distance, as FLANN summed it in T
    int row;
  };

  // rows: positions.size() × dims values, kept by the index (FLANN points into them).
  PatchIndex(std::vector<T> rows, int dims, std::vector<glm::ivec2> positions);
  ~PatchIndex();
  PatchIndex(const PatchIndex&) = delete;
  PatchIndex& operator=(const PatchIndex&) = delete;

  // The `count` rows nearest to `query` (dims values), ascending by distance, equal distances by
  // row, leaving out every row whose position is within Chebyshev distance `exclude` of `centre`
  // (exclude < 0: none left out). Fewer when fewer rows remain. Safe to call from several threads.
  // Two ways to make it approximate and cheaper, both still deterministic (the tree and the
  // order FLANN visits it in, depth first, nearest branch first, depend on the rows only):
  //   budget > 0  stop after the leaf in which that many rows outside the zone were measured;
  //   eps > 0     FLANN's eps: skip branches that cannot hold a row nearer than the current
  //               count-th squared distance / (1 + eps).
  void nearest(const T* query, int count, glm::ivec2 centre, int exclude, std::vector<Hit>& out, int budget = 0,
               float eps = 0.0f) const;

  glm::ivec2 position(int row) const { return positions_[size_t(row)]; }
  int size() const { return int(positions_.size()); }

 private:
  struct Flann;  // the FLANN types stay out of this header
  std::vector<T> rows_;
  std::vector<glm::ivec2> positions_;
  std::unique_ptr<Flann> flann_;
};

extern template class PatchIndex<float>;
extern template class PatchIndex<double>;

}  // namespace spt::synthesis
