// spt bench pptbf: PPTBF evaluation speed per preset and size (device time from timestamp
// queries, wall time with readback, re-threshold time on the cached field), table + JSON.
// With --batch N: windows per second of N small windows (--size, the 147 published files in
// turn, each at its own offset) with their threshold statistics, one window per submission
// (PptbfPass, readback, host statistics) against one submission for all (PptbfBatch and
// ThresholdStatsPass on the device, only the statistics read back).
#include <cstdio>
#include <cstring>
#include <memory>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"
#include "engine/vk/sequence.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_batch.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/threshold_stats_pass.h"
#include "engine/structure/threshold_pass.h"
#include "engine/structure/threshold_reference.h"
#include "engine/vk/buffer.h"
#include "engine/vk/timestamps.h"

namespace spt::cli {

namespace {

struct BenchArgs {
  std::string sizes = "256,512,1024,2048";
  std::string presets = "cells/stones_seg_scrop,grains/whiteash_seg_scrop,lines/phasor_seg_scrop,"
                        "dots/TexturesCom_MetalRivets0059_1_S_seg_scrop";
  int repeat = 3;
  std::string json;
  int batch = 0, size = 128;
};

// --batch: windows per second, one per submission against one submission for all.
void runBatchBench(const BenchArgs& a, const Globals& g) {
  if (a.batch < 1 || a.batch > 65536) throw InputError("--batch " + std::to_string(a.batch) + ": must be in 1..65536");
  if (a.size < 8 || a.size > 1024) throw InputError("--size " + std::to_string(a.size) + ": must be in 8..1024");
  if (!a.json.empty()) io::checkWritable(a.json);
  checkMemoryBudget(uint64_t(a.batch) * a.size * a.size * 12, "--batch " + std::to_string(a.batch));
  const auto presets = io::presets();
  std::vector<pptbf::BatchItem> items;
  for (int i = 0; i < a.batch; ++i) {
    const io::PresetEntry& e = presets[size_t(i) % presets.size()];
    // The reference frame squeezed to size² pixels, shifted by a whole number of frames.
    const double s = 400.0 / a.size;
    items.push_back({pptbf::parseParams(e.text, e.name), pptbf::Window{400.0 * (i % 7) - 1200.0, 400.0 * (i % 5), s, a.size, a.size}});
  }
  const size_t n = size_t(a.size) * a.size;
  vk::Context ctx(contextOptions(g));
  const std::string device = ctx.driverDescription();
  std::printf("device: %s\n%d windows of %dx%d (the 147 published files in turn), median of %d runs after a warm-up\n\n",
              device.c_str(), a.batch, a.size, a.size, a.repeat);
  // One window per submission: the field read back, the statistics on the host (3 thresholds).
  pptbf::PptbfPass pass(ctx, a.size, a.size);
  vk::Buffer readback(ctx, n * sizeof(float), vk::MemoryUse::Readback);
  std::vector<float> host(n);
  double singleDevice = 0;
  vk::Timestamps ts1(ctx, 2);
  auto oneByOne = [&] {
    singleDevice = 0;
    for (const pptbf::BatchItem& it : items) {
      pass.setParams(it.params);
      ctx.submit([&](vk::Sequence& seq) {
        ts1.reset(seq);
        ts1.write(seq, 0);
        pass.record(seq, it.window);
        ts1.write(seq, 1);
        vk::recordCopy(seq, pass.field(), readback, n * sizeof(float));
        vk::transferBarrier(seq);
      });
      singleDevice += ts1.elapsedMs(0, 1);
      std::memcpy(host.data(), readback.mapped(), n * sizeof(float));
      for (float t : {0.2f, 0.5f, 0.8f}) (void)pptbf::computeThresholdStats(host, t);
    }
  };
  // All in one submission: the statistics on the device, only they come back.
  pptbf::PptbfBatch batch(ctx, a.batch, a.size, a.size);
  pptbf::ThresholdStatsPass stats(ctx, batch.field(), a.batch);
  std::vector<pptbf::StatsRequest> requests(items.size());
  for (size_t i = 0; i < items.size(); ++i) requests[i] = {i * batch.slicePixels(), uint32_t(n), {0.2f, 0.5f, 0.8f}};
  vk::Buffer statsBack(ctx, stats.stats().size(), vk::MemoryUse::Readback);
  vk::Timestamps ts(ctx, 3);
  double batchDevice = 0, statsDevice = 0;
  auto together = [&](pptbf::PptbfBatch::Mode mode) {
    batch.setMode(mode);
    ctx.submit([&](vk::Sequence& seq) {
      ts.reset(seq);
      ts.write(seq, 0);
      batch.record(seq, items);
      ts.write(seq, 1);
      stats.record(seq, requests);
      ts.write(seq, 2);
      vk::recordCopy(seq, stats.stats(), statsBack, stats.stats().size());
      vk::transferBarrier(seq);
    });
    batchDevice = ts.elapsedMs(0, 1);
    statsDevice = ts.elapsedMs(1, 2);
  };
  const pptbf::PptbfBatch::Mode defaultMode = batch.mode();
  struct Row {
    const char* name;
    std::vector<double> wall, pptbf, stats;
  };
  Row rows[3] = {{"one window per submission (host statistics)"},
                 {"one submission, per-window dispatches"},
                 {"one submission, grouped dispatches (z = window)"}};
  for (int r = 0; r < a.repeat + 1; ++r) {  // run 0: JIT and caches, not counted
    for (int k = 0; k < 3; ++k) {
      const double t = nowMs();
      if (k == 0) oneByOne();
      else together(k == 1 ? pptbf::PptbfBatch::Mode::PerWindow : pptbf::PptbfBatch::Mode::Grouped);
      const double wall = nowMs() - t;
      if (r == 0) continue;
      rows[k].wall.push_back(wall);
      rows[k].pptbf.push_back(k == 0 ? singleDevice : batchDevice);
      rows[k].stats.push_back(k == 0 ? 0.0 : statsDevice);
    }
  }
  const int buckets = batch.lastBuckets();
  std::printf("%-50s %10s %11s %12s %14s %8s\n", "", "wall ms", "windows/s", "PPTBF dev ms", "stats dev ms", "vs one");
  nlohmann::json modes = nlohmann::json::array();
  const double base = median(rows[0].wall);
  for (int k = 0; k < 3; ++k) {
    const double w = median(rows[k].wall);
    std::printf("%-50s %10.1f %11.1f %12.1f %14.1f %7.2fx\n", rows[k].name, w, a.batch / (w / 1000.0),
                median(rows[k].pptbf), median(rows[k].stats), base / w);
    modes.push_back({{"mode", rows[k].name}, {"wall_ms", w}, {"windows_per_s", a.batch / (w / 1000.0)},
                     {"pptbf_device_ms", median(rows[k].pptbf)}, {"stats_device_ms", median(rows[k].stats)},
                     {"speedup_vs_one_per_submission", base / w}, {"wall_ms_runs", rows[k].wall}});
  }
  std::printf("grouped: %d buckets of shader variants; PptbfBatch's default on this device: %s\n", buckets,
              defaultMode == pptbf::PptbfBatch::Mode::PerWindow ? "per-window" : "grouped");
  if (!a.json.empty())
    writeJsonReport(a.json, nlohmann::json{{"device", device}, {"batch", a.batch}, {"size", a.size}, {"repeat", a.repeat},
                                           {"buckets", buckets}, {"modes", modes},
                                           {"default_mode", defaultMode == pptbf::PptbfBatch::Mode::PerWindow ? "per-window" : "grouped"}});
}

void runBench(const BenchArgs& a, const Globals& g) {
  if (a.batch > 0) return runBatchBench(a, g);
  const std::vector<int> sizes = parseIntList(a.sizes, "--sizes", 16, 8192);
  const std::vector<std::string> names = parseNameList(a.presets, "--presets");
  if (a.repeat < 1 || a.repeat > 100) throw InputError("--repeat " + std::to_string(a.repeat) + ": must be in 1..100");
  const std::vector<pptbf::Params> params = loadPresets(names);
  if (!a.json.empty()) io::checkWritable(a.json);
  int maxSize = 0;
  for (int s : sizes) maxSize = std::max(maxSize, s);
  checkMemoryBudget(uint64_t(maxSize) * maxSize * 16, "--sizes " + std::to_string(maxSize));

  vk::Context ctx(contextOptions(g));
  const std::string device = ctx.driverDescription();
  const double t0 = nowMs();
  pptbf::PptbfPass pass(ctx, maxSize, maxSize);
  const double startupMs = nowMs() - t0;  // pass + pipeline creation
  vk::Buffer readback(ctx, size_t(maxSize) * maxSize * sizeof(float), vk::MemoryUse::Readback);
  vk::Timestamps ts(ctx, 4);
  // lavapipe compiles the shader lazily, at the first dispatch: time a 16x16 one on its own.
  pass.setParams(params.front());
  const double f0 = nowMs();
  ctx.submit([&](vk::Sequence& cmd) { pass.record(cmd, pptbf::Window{0.0, 0.0, 1.0, 16, 16}); });
  const double firstDispatchMs = nowMs() - f0;

  std::printf("device: %s\npipeline start-up: %.0f ms (vkCreateComputePipelines %.0f ms), first dispatch: %.0f ms\n\n",
              device.c_str(), startupMs, pass.pipelineCreateMs(), firstDispatchMs);
  std::printf("%-48s %6s %11s %11s %10s %14s\n", "preset", "size", "device ms", "wall ms", "Mpix/s",
              "rethreshold ms");
  nlohmann::json records = nlohmann::json::array();
  for (size_t p = 0; p < params.size(); ++p) {
    pass.setParams(params[p]);
    for (int size : sizes) {
      // The reference frame (400x400 world units) at size x size pixels, as REF's W x W run.
      const pptbf::Window w{0.0, 0.0, 400.0 / size, size, size};
      structure::ThresholdPass threshold(ctx, pass.field(), size, size);
      // The threshold value comes from the field's statistics; its cost is not the GPU's.
      std::vector<double> deviceRuns, wall, rethreshold;
      for (int r = 0; r < a.repeat + 1; ++r) {  // the first run warms caches, not counted
        const double w0 = nowMs();
        ctx.submit([&](vk::Sequence& cmd) {
          ts.reset(cmd);
          ts.write(cmd, 0);
          pass.record(cmd, w);
          ts.write(cmd, 1);
          vk::recordCopy(cmd, pass.field(), readback, size_t(size) * size * sizeof(float));
          vk::transferBarrier(cmd);
        });
        const double w1 = nowMs();
        const double dev = ts.elapsedMs(0, 1);
        ctx.submit([&](vk::Sequence& cmd) {
          ts.reset(cmd);
          ts.write(cmd, 2);
          threshold.record(cmd, 0.5f);
          ts.write(cmd, 3);
        });
        const double re = ts.elapsedMs(2, 3);
        if (r == 0) continue;
        deviceRuns.push_back(dev);
        wall.push_back(w1 - w0);
        rethreshold.push_back(re);
      }
      const double dm = median(deviceRuns), wm = median(wall), rm = median(rethreshold);
      const double mpix = double(size) * size / (dm * 1e3);
      std::printf("%-48s %6d %11.1f %11.1f %10.2f %14.2f\n", names[p].c_str(), size, dm, wm, mpix, rm);
      std::fflush(stdout);
      records.push_back({{"preset", names[p]}, {"size", size}, {"device_ms", dm}, {"wall_ms", wm},
                         {"rethreshold_ms", rm}, {"mpix_per_s", mpix}, {"repeat", a.repeat},
                         {"device", device}, {"device_ms_runs", deviceRuns}, {"pipeline_startup_ms", startupMs},
                         {"pipeline_create_ms", pass.pipelineCreateMs()}, {"first_dispatch_ms", firstDispatchMs}});
    }
  }
  if (!a.json.empty()) writeJsonReport(a.json, records);
}

}  // namespace

void addBenchPptbf(CLI::App& bench, Globals& g) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = bench.add_subcommand("pptbf", "PPTBF evaluation: device/wall time per preset and size, re-threshold time");
  cmd->add_option("--sizes", a->sizes, "Comma-separated square sizes")->capture_default_str();
  cmd->add_option("--presets", a->presets, "Comma-separated preset names")->capture_default_str();
  cmd->add_option("--repeat", a->repeat, "Timed runs per case (median reported; one extra warm-up run)")->capture_default_str();
  cmd->add_option("--json", a->json, "Write the records as JSON to this file");
  cmd->add_option("--batch", a->batch,
                  "Windows per second of N small windows: one per submission against one submission for all");
  cmd->add_option("--size", a->size, "With --batch: the windows' size (square)")->capture_default_str();
  cmd->callback([a, &g] { runBench(*a, g); });
}

}  // namespace spt::cli
