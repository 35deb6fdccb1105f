#include "engine/pptbf/threshold_stats_pass.h"

#include <algorithm>
#include <stdexcept>

#include "engine/pptbf/gpu_layout.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline.h"

namespace spt::pptbf {
namespace {
using namespace gpu;

struct Request {
  PPTBF_STATS_REQUEST_FIELDS(SPT_FIELD)
};
struct StatsPush {
  PPTBF_STATS_PUSH_FIELDS(SPT_FIELD)
};
struct ThresholdPush {
  PPTBF_THRESHOLD_BATCH_PUSH_FIELDS(SPT_FIELD)
};
struct State {
  PPTBF_STATS_STATE_FIELDS(SPT_FIELD)
};
static_assert(sizeof(Request) == 32 && sizeof(State) == 32);
static_assert(sizeof(DeviceThresholdStats) == 32 && kStatsThresholds == kMaxStatsThresholds);
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;

}  // namespace

ThresholdStats DeviceThresholdStats::stats() const {
  ThresholdStats s;
  s.fmax = fmax;
  s.min = min;
  s.avg = avg;
  s.max = max;
  s.rangea = rangea;
  s.validCount = validCount;
  return s;
}

struct ThresholdStatsPass::Impl {
  Impl(vk::Context& c, const vk::Buffer& f, int n, size_t words)
      : ctx(c), field(f), maxRequests(n), requests(c, size_t(n) * sizeof(Request)),
        out(c, size_t(n) * kStatsThresholds * sizeof(DeviceThresholdStats)), binary(c, std::max<size_t>(words, 1) * 4),
        state(c, size_t(n) * sizeof(State)), bins(c, size_t(n) * kStatsBins * 2 * sizeof(uint32_t)),
        statsPipe(c, "pptbf_stats",
                  vk::named({{kStatsBindingField, kSB}, {kStatsBindingRequests, kSB}, {kStatsBindingOut, kSB},
                             {kStatsBindingState, kSB}, {kStatsBindingBins, kSB}}),
                  sizeof(StatsPush)),
        thresholdPipe(c, "threshold_batch",
                      vk::named({{kThresholdBatchBindingField, kSB}, {kThresholdBatchBindingStats, kSB},
                                 {kThresholdBatchBindingBinary, kSB}}),
                      sizeof(ThresholdPush)) {
    statsSet = statsPipe.makeSet(vk::named({{kStatsBindingField, &field}, {kStatsBindingRequests, &requests},
                                            {kStatsBindingOut, &out}, {kStatsBindingState, &state},
                                            {kStatsBindingBins, &bins}}));
    thresholdSet = thresholdPipe.makeSet(vk::named({{kThresholdBatchBindingField, &field},
                                                    {kThresholdBatchBindingStats, &out},
                                                    {kThresholdBatchBindingBinary, &binary}}));
  }
  vk::Context& ctx;
  const vk::Buffer& field;
  int maxRequests;
  vk::Buffer requests, out, binary, state, bins;
  vk::ComputePipeline statsPipe, thresholdPipe;
  VkDescriptorSet statsSet, thresholdSet;
};

ThresholdStatsPass::ThresholdStatsPass(vk::Context& ctx, const vk::Buffer& field, int maxRequests, size_t binaryWords) {
  if (maxRequests < 1) throw std::invalid_argument("ThresholdStatsPass: no requests");
  impl_ = std::make_unique<Impl>(ctx, field, maxRequests, binaryWords);
}

ThresholdStatsPass::~ThresholdStatsPass() {
  vk::Context& ctx = impl_->ctx;
  ctx.retire(std::move(impl_));
}

const vk::Buffer& ThresholdStatsPass::stats() const { return impl_->out; }
const vk::Buffer& ThresholdStatsPass::binary() const { return impl_->binary; }

void ThresholdStatsPass::record(VkCommandBuffer cmd, std::span<const StatsRequest> requests) {
  Impl& m = *impl_;
  if (requests.empty()) return;
  if (int(requests.size()) > m.maxRequests) throw std::invalid_argument("ThresholdStatsPass: too many requests");
  std::vector<Request> rq(requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    const StatsRequest& r = requests[i];
    if (r.thresholds.empty() || r.thresholds.size() > size_t(kStatsThresholds) || r.count == 0 ||
        (r.offset + r.count) * sizeof(float) > m.field.size() || r.offset > UINT32_MAX)
      throw std::invalid_argument("ThresholdStatsPass: bad request");
    rq[i].offset = uint32_t(r.offset);
    rq[i].count = r.count;
    rq[i].thresholds = int(r.thresholds.size());
    rq[i].exact = r.mode == PercentileMode::Exact ? 1 : 0;
    float* t = &rq[i].t0;
    for (size_t k = 0; k < r.thresholds.size(); ++k) t[k] = r.thresholds[k];
  }
  vk::recordUpdate(cmd, m.requests, rq.data(), rq.size() * sizeof(Request));  // after a barrier
  uint32_t maxCount = 0;
  for (const Request& r : rq) maxCount = std::max(maxCount, r.count);
  const uint32_t chunks = (maxCount + kStatsChunk - 1) / kStatsChunk;
  const int R = int(rq.size());
  auto phase = [&](int which, uint32_t chunk, uint32_t groups) {
    StatsPush push{which, R, chunk, 0};
    m.statsPipe.dispatch(cmd, m.statsSet, &push, groups);
    vk::computeBarrier(cmd);
  };
  const uint32_t lanes = uint32_t(kStatsLanes);
  phase(kStatsPhaseMax, 0, uint32_t(R));
  for (uint32_t j = 0; j < chunks; ++j) phase(kStatsPhaseSum, j, vk::groupsFor(uint32_t(R), lanes));
  phase(kStatsPhaseHistogram, 0, uint32_t(R));
  for (uint32_t j = 0; j < chunks; ++j) phase(kStatsPhaseBins, j, vk::groupsFor(uint32_t(R * kStatsBins), lanes));
  phase(kStatsPhasePercentile, 0, vk::groupsFor(uint32_t(R * kStatsThresholds), lanes));
}

void ThresholdStatsPass::recordBinaries(VkCommandBuffer cmd, std::span<const StatsRequest> requests,
                                        std::span<const uint64_t> binaryOffsets) {
  Impl& m = *impl_;
  const vk::Buffer& binary = m.binary;
  VkDescriptorSet set = m.thresholdSet;
  if (binaryOffsets.size() < requests.size() * kStatsThresholds)
    throw std::invalid_argument("ThresholdStatsPass: an offset per (request, threshold) is needed");
  for (size_t r = 0; r < requests.size(); ++r)
    for (size_t t = 0; t < requests[r].thresholds.size(); ++t) {
      const uint64_t off = binaryOffsets[r * kStatsThresholds + t];
      if ((off + requests[r].count) * 4 > binary.size() || off > UINT32_MAX)
        throw std::invalid_argument("ThresholdStatsPass: binary slice outside its buffer");
      ThresholdPush push{uint32_t(requests[r].offset), requests[r].count, uint32_t(r * kStatsThresholds + t),
                         uint32_t(off)};
      m.thresholdPipe.dispatch(cmd, set, &push, vk::groupsFor(requests[r].count, 64));
    }
  vk::computeBarrier(cmd);
}

}  // namespace spt::pptbf
