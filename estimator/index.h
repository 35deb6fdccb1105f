#pragma once
// The FLANN index of a structure database (docs/estimator.md, "Index and query"): the
// non-degenerate records' descriptors in the design's index space (DescriptorDesign::
// toIndexSpace: byte/255, √ for run-length fractions, coverage × 4), a forest of randomized
// kd-trees (FLANN's KDTreeIndex, L2, `trees` trees, seeded), searched with a budget of `checks`
// leaves. Saved beside the database as DB.flann: a small header (magic, version, the database's
// CRC and record count, parameters) then FLANN's own serialization of the trees (the descriptors
// are not duplicated: they come from the database at load).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "estimator/database.h"

namespace spt::estimator {

inline constexpr int kDefaultTrees = 8;
inline constexpr int kDefaultChecks = 2048;

struct IndexHit {
  size_t record;   // database record
  float distance;  // L2 in the index space
};

class StructureIndex {
 public:
  StructureIndex();
  ~StructureIndex();
  StructureIndex(StructureIndex&&) noexcept;
  StructureIndex& operator=(StructureIndex&&) noexcept;

  static std::filesystem::path pathFor(const std::filesystem::path& db);
  // Builds over `db`'s records that are not degenerate (deterministic for a seed).
  static StructureIndex build(const Database& db, int trees = kDefaultTrees, unsigned seed = 1);
  // Loads DB.flann (or `indexPath`); DbError if missing, corrupt or made for another database.
  static StructureIndex load(const Database& db, const std::filesystem::path& dbPath,
                             const std::filesystem::path& indexPath = {});
  // load() from DB.flann; else from the user's cache (cachedIndexPath), else build() and save it
  // there for the next time (best effort; a note on stderr unless quiet).
  static StructureIndex loadOrBuild(const Database& db, const std::filesystem::path& dbPath, bool quiet);
  // $XDG_CACHE_HOME/spt/db/index-<database CRC>.flann (else ~/.cache/spt/...); empty without a home.
  static std::filesystem::path cachedIndexPath(const Database& db);
  void save(const std::filesystem::path& path) const;  // atomically

  // The k nearest records of an index-space vector (dim() floats), nearest first.
  std::vector<IndexHit> query(const float* vector, int k, int checks = kDefaultChecks) const;
  // Exhaustive search (for the accuracy of the approximate one).
  std::vector<IndexHit> exact(const float* vector, int k) const;

  int dim() const { return dim_; }
  size_t size() const { return records_.size(); }
  int trees() const { return trees_; }
  // The index-space vector of a descriptor of the database's design.
  std::vector<float> vectorOf(const uint8_t* descriptor) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const DescriptorDesign* design_ = nullptr;
  int dim_ = 0, trees_ = 0;
  unsigned seed_ = 0;
  uint32_t dbCrc_ = 0;
  std::vector<uint32_t> records_;  // row → record
  std::vector<float> data_;        // rows · dim
};

}  // namespace spt::estimator
