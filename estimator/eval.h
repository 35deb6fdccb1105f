#pragma once
// `spt db eval`: retrieval accuracy on held-out samples (docs/estimator.md, "Retrieval accuracy").
// Query q is sample 2^40 + q (never in a database: counts are ≤ 2^32) at a hashed level, rendered
// at another place of the plane than any database window; its device descriptor is queried; the
// top k records are rendered at yet another place, at their level, and compared with the query by
// the structure distance (structure_distance.h). A hit: distance ≤ τ, where τ is the 90th
// percentile of the distances between each query and its own parameters rendered elsewhere (what
// "the same structure" looks like to the distance). Also: the distance to a random record of the
// query's level (what "unrelated" looks like), and how often the approximate FLANN top-1 is the
// exact nearest neighbour.
#include <cstdint>
#include <functional>
#include <vector>

#include "estimator/database.h"
#include "estimator/index.h"

namespace spt::vk {
class Context;
}

namespace spt::estimator {

inline constexpr uint64_t kHeldOutBase = uint64_t(1) << 40;

struct EvalOptions {
  int queries = 200;
  int k = 10;
  int checks = kDefaultChecks;
  int batch = 32;
};

struct EvalQuery {
  uint64_t sample = 0;
  int level = 0;
  std::vector<size_t> records;    // top k, nearest first
  std::vector<float> descriptorDistance;
  std::vector<double> distance;   // structure distance of each to the query
  double self = 0;                // the query's parameters elsewhere
  double random = 0;              // a random record of the same level
  bool exactTop1 = false;         // FLANN's top-1 is the exhaustive search's
};

struct EvalReport {
  int queries = 0, k = 0;
  double tau = 0;                 // hit threshold (90th percentile of the self distances)
  double top1 = 0, top10 = 0;     // hit rates (top10: any of the first min(10, k))
  double tauStrict = 0;           // the median self distance, and the hit rates under it
  double top1Strict = 0, top10Strict = 0;
  double medianTop1 = 0;
  double meanTop1 = 0, meanBestOfK = 0, meanSelf = 0, meanRandom = 0;
  double exactTop1Rate = 0;
  double queryMs = 0;             // mean FLANN query time
  std::vector<EvalQuery> perQuery;
};

EvalReport evaluate(vk::Context& ctx, const Database& db, const StructureIndex& index, const EvalOptions& options,
                    const std::function<void(uint64_t done, uint64_t total)>& progress = {});

}  // namespace spt::estimator
