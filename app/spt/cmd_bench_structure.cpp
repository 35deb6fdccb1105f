// spt bench structure: device time of the structure stage (threshold, jump flood, guidance with
// labels and χ) per size, against the PPTBF evaluation of the same padded window, from
// timestamp queries; table on stdout, JSON with --json.
//
// Window: the reference frame (400×400 world units) at size×size output pixels, like
// `spt bench pptbf`, grown by the JFA padding on every side as StructurePipeline needs it; both
// the PPTBF and the structure stage are timed on that padded window. The statistics come from
// the reference window (400×400, scale 1). Ratio = structure stage / PPTBF; target ≤ 25 %.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/vk/buffer.h"
#include "engine/vk/timestamps.h"

namespace spt::cli {
namespace {

struct BenchStructureArgs {
  std::string sizes = "512,1024,2048";
  std::string presets = "cells/stones_seg_scrop";
  int repeat = 3;
  int clamp = 32;
  std::string json;
};

void runBenchStructure(const BenchStructureArgs& a, const Globals& g) {
  const std::vector<int> sizes = parseIntList(a.sizes, "--sizes", 16, 8192);
  const std::vector<std::string> names = parseNameList(a.presets, "--presets");
  if (a.repeat < 1 || a.repeat > 100) throw InputError("--repeat " + std::to_string(a.repeat) + ": must be in 1..100");
  if (a.clamp < 1 || a.clamp > 1024) throw InputError("--clamp " + std::to_string(a.clamp) + ": must be in 1..1024");
  const std::vector<pptbf::Params> params = loadPresets(names);
  if (!a.json.empty()) io::checkWritable(a.json);
  structure::JfaConfig config;
  config.clamp = a.clamp;
  const int pad = structure::jfaPadding(config);
  int maxPadded = 400;
  for (int s : sizes) maxPadded = std::max(maxPadded, s + 2 * pad);
  // Device: field, ℓ, binary, 2 seed buffers, distance (4 B each) + guidance (16 B).
  checkMemoryBudget(uint64_t(maxPadded) * maxPadded * 8, "--sizes up to " + std::to_string(maxPadded - 2 * pad));

  vk::Context ctx(contextOptions(g));
  const std::string device = ctx.driverDescription();
  vk::Timestamps ts(ctx, 5);
  if (!ts.supported()) throw std::runtime_error("bench structure: the device has no timestamp queries");
  pptbf::PptbfPass pass(ctx, maxPadded, maxPadded);

  std::printf("device: %s\nJFA clamp %d px (JFA+4,2,1: %d steps), padding %d px per side; median of %d runs\n\n",
              device.c_str(), config.clamp, int(structure::jfaSteps(config).size()), pad, a.repeat);
  std::printf("%-32s %6s %7s %11s %10s %9s %10s %10s %8s %10s\n", "preset", "size", "padded", "pptbf ms", "thresh ms",
              "jfa ms", "guide ms", "struct ms", "ratio", "chi-only");
  nlohmann::json records = nlohmann::json::array();
  bool allWithinTarget = true;
  for (std::size_t p = 0; p < params.size(); ++p) {
    pass.setParams(params[p]);
    // Statistics: the reference window, once per preset (host stats, then one raw threshold).
    const pptbf::Window statsWindow = structure::referenceStatisticsWindow();
    pptbf::evaluateInBands(ctx, pass, statsWindow);
    std::vector<float> statsField(std::size_t(statsWindow.width) * statsWindow.height);
    vk::download(ctx, pass.field(), statsField.data(), statsField.size() * sizeof(float));
    const structure::StructureThreshold threshold(std::move(statsField), params[p].threshold);
    const structure::StructureSettings settings = structure::makeSettings(threshold, 0.05, 1.0f, 8);
    structure::StructureSettings chiChange = settings;
    chiChange.chi = 0.5f;

    for (int size : sizes) {
      const pptbf::Window window{0.0, 0.0, 400.0 / size, size, size};
      structure::StructurePipeline pipeline(ctx, pass.field(), pass.label(), size, size, config);
      const pptbf::Window padded = pipeline.pptbfWindow(window);
      std::vector<double> pptbfMs, thrMs, jfaMs, guideMs, totalMs, chiMs;
      for (int r = 0; r < a.repeat + 1; ++r) {  // run 0 warms up (JIT, caches); not counted
        const double pm = pptbf::evaluateInBands(ctx, pass, padded);
        ctx.submit([&](vk::Sequence& cmd) {
          ts.reset(cmd);
          ts.write(cmd, 0);
          pipeline.thresholdPass().record(cmd, settings.threshold);
          ts.write(cmd, 1);
          pipeline.jumpFloodPass().record(cmd);
          ts.write(cmd, 2);
          pipeline.guidancePass().record(cmd, pipeline.guidanceParams(settings));
          ts.write(cmd, 3);
        });
        const double t01 = ts.elapsedMs(0, 1), t12 = ts.elapsedMs(1, 2), t23 = ts.elapsedMs(2, 3);
        // A change of χ: the pipeline re-records the guidance only (asserted here).
        pipeline.invalidate();
        ctx.submit([&](vk::Sequence& seq) { pipeline.record(seq, settings); });
        ctx.submit([&](vk::Sequence& cmd) {
          ts.reset(cmd);
          ts.write(cmd, 0);
          if (pipeline.record(cmd, chiChange) != structure::StructurePipeline::kGuidance)
            throw std::logic_error("bench structure: a chi change re-recorded more than the guidance");
          ts.write(cmd, 1);
        });
        const double cm = ts.elapsedMs(0, 1);
        if (r == 0) continue;
        pptbfMs.push_back(pm);
        thrMs.push_back(t01);
        jfaMs.push_back(t12);
        guideMs.push_back(t23);
        totalMs.push_back(t01 + t12 + t23);
        chiMs.push_back(cm);
      }
      const double pm = median(pptbfMs), tm = median(thrMs), jm = median(jfaMs), gm = median(guideMs),
                   sm = median(totalMs), cm = median(chiMs);
      const double ratio = pm > 0.0 ? sm / pm : 0.0;
      allWithinTarget = allWithinTarget && ratio <= 0.25;
      std::printf("%-32s %6d %7d %11.1f %10.2f %9.2f %10.2f %10.2f %7.1f%% %10.2f\n", names[p].c_str(), size,
                  padded.width, pm, tm, jm, gm, sm, 100.0 * ratio, cm);
      std::fflush(stdout);
      records.push_back({{"preset", names[p]},
                         {"size", size},
                         {"padded_size", padded.width},
                         {"padding", pad},
                         {"clamp", config.clamp},
                         {"jfa_dispatches", pipeline.jumpFloodPass().dispatchCount()},
                         {"pptbf_ms", pm},
                         {"threshold_ms", tm},
                         {"jfa_ms", jm},
                         {"guidance_ms", gm},
                         {"structure_ms", sm},
                         {"ratio_to_pptbf", ratio},
                         {"target_ratio", 0.25},
                         {"chi_change_ms", cm},
                         {"repeat", a.repeat},
                         {"device", device}});
    }
  }
  std::printf("\nstructure stage (threshold + JFA + labels/guidance) / PPTBF: %s the 25 %% target\n",
              allWithinTarget ? "within" : "NOT within");
  if (!a.json.empty()) writeJsonReport(a.json, records);
}

}  // namespace

void addBenchStructure(CLI::App& bench, Globals& g) {
  auto a = std::make_shared<BenchStructureArgs>();
  auto* cmd = bench.add_subcommand(
      "structure", "Structure stage: threshold, jump flood, guidance device times vs the PPTBF, per size");
  cmd->add_option("--sizes", a->sizes, "Comma-separated square output sizes")->capture_default_str();
  cmd->add_option("--presets", a->presets, "Comma-separated preset names")->capture_default_str();
  cmd->add_option("--repeat", a->repeat, "Timed runs per case (median; one extra warm-up run)")->capture_default_str();
  cmd->add_option("--clamp", a->clamp, "JFA clamp in pixels")->capture_default_str();
  cmd->add_option("--json", a->json, "Write the records as JSON to this file");
  cmd->callback([a, &g] { runBenchStructure(*a, g); });
}

}  // namespace spt::cli
