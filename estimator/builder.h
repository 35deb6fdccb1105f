#pragma once
// `spt db build`: renders samples [first, end) of an N-sample database (a shard's range, or all
// of it) on the device, batch after batch with two batches in flight, and appends each finished
// batch as a checksummed chunk to OUT.partial (fsync'd). Killed at any moment (kill -9) and
// started again with the same arguments, it keeps the valid chunks, drops a torn tail and
// continues; at the end it writes OUT atomically from the chunks and removes OUT.partial. A record
// depends only on its sample index (never on the batch it was rendered in), so the result is
// byte-identical to an uninterrupted build and to any merge of shards (on one device).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "estimator/database.h"
#include "estimator/descriptor.h"
#include "estimator/sampler.h"

namespace spt::vk {
class Context;
}

namespace spt::estimator {

struct BuildOptions {
  uint64_t count = 0;  // N
  uint64_t seed = kDefaultSeed;
  uint32_t shard = 0, shards = 1;  // --shard I/K
  DescriptorId descriptor = kDefaultDescriptor;
  int imageSize = kImageSize;
  int batch = 64;  // samples per submission
  std::filesystem::path out;
  // PPTBF shader variants (the records are the same either way): Auto = the general shader on a
  // CPU device (lavapipe JIT-compiles each of the few hundred variants for seconds, single-threaded:
  // 150k samples would spend more on compiles than the variants save; docs/performance.md), and the
  // specialized variants on a GPU for builds of at least kSpecializeFrom samples.
  enum class Variants { Auto, General, Specialized } variants = Variants::Auto;
};

// Samples of shard I of K: [I·N/K, (I+1)·N/K).
inline constexpr uint64_t kSpecializeFrom = 100000;

std::pair<uint64_t, uint64_t> shardRange(uint64_t count, uint32_t shard, uint32_t shards);
std::filesystem::path partialPath(const std::filesystem::path& out);
// The header a build with these options writes (device left empty).
DbHeader expectedHeader(const BuildOptions& o);

struct BuildReport {
  uint64_t first = 0, end = 0;  // the range built
  uint64_t resumedAt = 0;       // samples found done in OUT.partial (0: fresh)
  bool upToDate = false;        // OUT already held this database: nothing done
  uint64_t rendered = 0;        // samples rendered by this run
  uint64_t records = 0, degenerate = 0;
  double seconds = 0;           // of this run's rendering
  double pptbfMs = 0, statsMs = 0, descriptorMs = 0;  // device time of the stages (this run)
};

// progress(done, total) after every batch (done counts resumed samples too).
BuildReport buildDatabase(vk::Context& ctx, const BuildOptions& options,
                          const std::function<void(uint64_t done, uint64_t total)>& progress = {});

}  // namespace spt::estimator
