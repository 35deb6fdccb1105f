// spt bench pptbf: PPTBF evaluation speed per preset and size (device time from timestamp
// queries, wall time with readback, re-threshold time on the cached field), table + JSON.
#include <cstdio>
#include <memory>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_pass.h"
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
};

void runBench(const BenchArgs& a, const Globals& g) {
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
  cmd->callback([a, &g] { runBench(*a, g); });
}

}  // namespace spt::cli
