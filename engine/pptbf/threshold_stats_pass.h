#pragma once
// ThresholdStatsPass: REF's normalization and percentile threshold (spec §7.2; host:
// normalize.h computeThresholdStats, then structure::rawThreshold) of field slices on the device
// (shaders/pptbf_stats.comp), and the binary slices they give (shaders/threshold_batch.comp), so a
// batch of windows is thresholded at its own foreground fractions with no host round trip. Equal
// to the host's values where the device's f32 division is IEEE (lavapipe; tested bit for bit).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/pptbf/normalize.h"
#include "engine/vk/buffer.h"

namespace spt::pptbf {

inline constexpr int kMaxStatsThresholds = 4;

struct StatsRequest {
  uint64_t offset = 0;  // first float of the slice in the field buffer
  uint32_t count = 0;   // floats in the slice (W·H of its window)
  std::vector<float> thresholds;  // 1..kMaxStatsThresholds foreground fractions
  PercentileMode mode = PercentileMode::Reference;
};

// One (request, threshold) result; the layout of pptbf_interface.h PPTBF_STATS_FIELDS.
struct DeviceThresholdStats {
  float fmax, min, avg, max, rangea;
  int32_t validCount;
  float raw;  // T: binary = field > T
  float pad;
  ThresholdStats stats() const;
};

class ThresholdStatsPass {
 public:
  // `field`: the buffer of the slices (e.g. PptbfBatch::field()); `binaryWords`: the size of
  // the pass's own binary buffer (0: no binaries).
  ThresholdStatsPass(vk::Context& ctx, const vk::Buffer& field, int maxRequests, size_t binaryWords = 0);
  ~ThresholdStatsPass();
  ThresholdStatsPass(const ThresholdStatsPass&) = delete;
  ThresholdStatsPass& operator=(const ThresholdStatsPass&) = delete;

  // Stats of every request: (request r, threshold t) at index r·kMaxStatsThresholds + t of
  // stats(). Ends with a compute barrier.
  void record(VkCommandBuffer cmd, std::span<const StatsRequest> requests);
  // Binary slices (u32 0/1) of the requests last recorded: request r's threshold t into binary()
  // at word binaryOffsets[r·kMaxStatsThresholds + t] (entries of unused thresholds are ignored).
  void recordBinaries(VkCommandBuffer cmd, std::span<const StatsRequest> requests,
                      std::span<const uint64_t> binaryOffsets);
  const vk::Buffer& stats() const;
  const vk::Buffer& binary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spt::pptbf
