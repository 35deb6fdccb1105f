// Many PPTBF windows per submission (engine/pptbf/pptbf_batch.h) and the threshold statistics on
// the device (engine/pptbf/threshold_stats_pass.h): every slice equals the window rendered alone,
// bit for bit; the device statistics, raw thresholds and binaries equal the host's.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <set>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_batch.h"
#include "engine/pptbf/threshold_stats_pass.h"
#include "engine/structure/threshold_reference.h"
#include "engine/vk/buffer.h"
#include "support/gpu_env.h"
#include "support/pptbf_fixtures.h"

using namespace spt;
using namespace spt::pptbf;

namespace {

// Published files of different tilings and shader variants (buckets: cellular window or not,
// mixture, window shape, norms, frequency), a few per bucket; kept small because every bucket is
// a JIT-compiled variant of shaders/pptbf_batch.comp on a fresh machine.
std::vector<Params> variedFiles() {
  std::map<int, std::vector<Params>> byMixture;
  std::set<int> tilings;
  for (const auto& f : test::presetFiles()) {
    const Params p = loadParams(f.params);
    auto& v = byMixture[p.featureMixture()];
    if (v.size() < 3 && tilings.insert(p.tilingType()).second) v.push_back(p);
  }
  std::vector<Params> out;
  for (const auto& [m, v] : byMixture) out.insert(out.end(), v.begin(), v.end());
  return out;
}

template <class T>
std::vector<T> downloadAll(vk::Context& ctx, const vk::Buffer& b, size_t n) {
  std::vector<T> v(n);
  vk::download(ctx, b, v.data(), n * sizeof(T));
  return v;
}

}  // namespace

TEST(PptbfBatch, EverySliceEqualsTheWindowRenderedAlone) {
  vk::Context& ctx = test::gpu();
  const std::vector<Params> files = variedFiles();
  ASSERT_GE(files.size(), 10u);
  std::vector<BatchItem> items;
  for (size_t i = 0; i < files.size(); ++i) {
    // Windows of different sizes, origins (across block borders, far away, negative) and scales.
    const double far = (i % 3 == 0) ? 7.3e5 : 0.0;
    items.push_back({files[i], Window{-500.0 + 97.0 * double(i) + far, 1000.0 - 61.0 * double(i), 0.5 + 0.25 * double(i % 4),
                                      40 + int(i % 3) * 24, 32 + int(i % 2) * 16}});
  }
  items.push_back({files[0], Window{1024.0 - 20.0, -1024.0 - 10.0, 1.0, 88, 64}});  // a second window of a bucket
  PptbfBatch batch(ctx, int(items.size()), 88, 64);
  FieldRenderer alone(ctx);
  std::vector<FieldImage> reference;
  for (const BatchItem& it : items) reference.push_back(alone.render(it.params, it.window, true));
  const size_t slice = batch.slicePixels();
  for (const PptbfBatch::Mode mode : {PptbfBatch::Mode::Grouped, PptbfBatch::Mode::PerWindow}) {
    batch.setMode(mode);
    // Grouped: the first files only (each bucket is a JIT-compiled variant of pptbf_batch.comp,
    // seconds on a fresh machine), the second window of the first bucket included.
    std::vector<BatchItem> run = items;
    if (mode == PptbfBatch::Mode::Grouped) {
      run.assign(items.begin(), items.begin() + 4);
      run.push_back(items.back());
    }
    ctx.submit([&](vk::Sequence& s) { batch.record(s, run); });
    if (mode == PptbfBatch::Mode::Grouped) {
      EXPECT_GE(batch.lastBuckets(), 2);
    }
    const std::vector<float> field = downloadAll<float>(ctx, batch.field(), run.size() * slice);
    const std::vector<float> label = downloadAll<float>(ctx, batch.label(), run.size() * slice);
    for (size_t i = 0; i < run.size(); ++i) {
      const size_t ref = i < 4 || mode == PptbfBatch::Mode::PerWindow ? i : items.size() - 1;
      const size_t n = reference[ref].value.size();
      EXPECT_EQ(0, std::memcmp(reference[ref].value.data(), &field[i * slice], n * sizeof(float)))
          << "field of item " << i << " (mode " << int(mode) << ")";
      EXPECT_EQ(0, std::memcmp(reference[ref].label.data(), &label[i * slice], n * sizeof(float)))
          << "label of item " << i << " (mode " << int(mode) << ")";
    }
  }
  test::expectNoValidationErrors();
}

TEST(ThresholdStatsPass, EqualsTheHostStatisticsRawThresholdAndBinary) {
  vk::Context& ctx = test::gpu();
  const std::vector<Params> files = variedFiles();
  // The reference statistics window of a few files (the real use) and small batch windows.
  std::vector<BatchItem> items;
  for (size_t i = 0; i < 6; ++i) items.push_back({files[i * 2], Window{0.0, 0.0, 1.0, 400, 400}});
  for (size_t i = 0; i < 6; ++i) items.push_back({files[i * 2 + 1], Window{33.0 * double(i), -17.0, 1.7, 128, 128}});
  PptbfBatch batch(ctx, int(items.size()), 400, 400);
  std::vector<StatsRequest> requests;
  std::vector<uint64_t> binaryOffsets;
  uint64_t words = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    StatsRequest r;
    r.offset = i * batch.slicePixels();
    r.count = uint32_t(items[i].window.width * items[i].window.height);
    r.thresholds = {0.2f, 0.5f, 0.8f, items[i].params.threshold};
    r.mode = i % 4 == 3 ? PercentileMode::Exact : PercentileMode::Reference;
    requests.push_back(r);
    for (int t = 0; t < kMaxStatsThresholds; ++t) {
      binaryOffsets.push_back(words);
      words += r.count;
    }
  }
  ThresholdStatsPass stats(ctx, batch.field(), int(requests.size()), words);
  ctx.submit([&](vk::Sequence& s) {
    batch.record(s, items);
    stats.record(s, requests);
    stats.recordBinaries(s, requests, binaryOffsets);
  });
  const auto dev = downloadAll<DeviceThresholdStats>(ctx, stats.stats(), requests.size() * kMaxStatsThresholds);
  const auto bin = downloadAll<uint32_t>(ctx, stats.binary(), words);
  const auto field = downloadAll<float>(ctx, batch.field(), items.size() * batch.slicePixels());
  int foregroundSlices = 0;
  for (size_t i = 0; i < requests.size(); ++i) {
    const std::span<const float> values(&field[requests[i].offset], requests[i].count);
    for (int t = 0; t < kMaxStatsThresholds; ++t) {
      const ThresholdStats host = computeThresholdStats(values, requests[i].thresholds[size_t(t)], requests[i].mode);
      const DeviceThresholdStats& d = dev[i * kMaxStatsThresholds + size_t(t)];
      EXPECT_EQ(d.fmax, host.fmax) << i << "/" << t;
      EXPECT_EQ(d.min, host.min) << i << "/" << t;
      EXPECT_EQ(d.avg, host.avg) << i << "/" << t;
      EXPECT_EQ(d.max, host.max) << i << "/" << t;
      EXPECT_EQ(d.rangea, host.rangea) << i << "/" << t;
      EXPECT_EQ(int64_t(d.validCount), host.validCount) << i << "/" << t;
      const float raw = structure::rawThreshold(host);
      EXPECT_EQ(std::memcmp(&d.raw, &raw, 4), 0) << i << "/" << t << ": " << d.raw << " vs " << raw;
      size_t mismatches = 0, fg = 0;
      for (uint32_t k = 0; k < requests[i].count; ++k) {
        const uint32_t want = binaryAt(values[k], host) ? 1u : 0u;
        mismatches += bin[binaryOffsets[i * kMaxStatsThresholds + size_t(t)] + k] != want;
        fg += want;
      }
      EXPECT_EQ(mismatches, 0u) << i << "/" << t;
      foregroundSlices += fg > 0 && fg < requests[i].count;
    }
  }
  EXPECT_GT(foregroundSlices, 30);  // thresholds that really split the windows
  test::expectNoValidationErrors();
}
