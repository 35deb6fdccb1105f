// spt db bench: where a database build's device time goes — each sample rendered alone
// (PPTBF device time, timestamp queries), averaged per category (mixture, tiling, window shape,
// cellular window, kernel count), and the projection of the whole build.
#include <sys/resource.h>

#include <cinttypes>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "app/spt/cmd_db.h"
#include "engine/io/atomic_file.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "estimator/sampler.h"

namespace spt::cli {

void addDbBenchCommand(CLI::App& db, Globals& g) {
  struct Args {
    uint64_t first = 0, count = 200, seed = estimator::kDefaultSeed;
    int size = estimator::kImageSize, passes = 1;
    std::string json, variants = "always";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = db.add_subcommand("bench", "Device time per sample of the database's PPTBF renders, by category");
  cmd->add_option("--count", a->count, "Samples to render (one submission each)")->capture_default_str();
  cmd->add_option("--first", a->first, "First sample index")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Sampler seed")->capture_default_str();
  cmd->add_option("--size", a->size, "Image side (pixels)")->capture_default_str();
  cmd->add_option("--json", a->json, "Write the figures as JSON");
  cmd->add_option("--passes", a->passes,
                  "Render the samples this many times, time the last (2: steady state, pipelines compiled)")
      ->capture_default_str();
  cmd->add_option("--variants", a->variants,
                  "PPTBF shader variants: always (specialized, compiled on first use), fallback (the general shader "
                  "where a variant is not compiled yet), general")->capture_default_str();
  cmd->callback([a, &g] {
    if (a->count < 1 || a->count > 100000) throw InputError("--count: must be in 1..100000");
    if (a->size < 16 || a->size > 1024) throw InputError("--size: must be in 16..1024");
    if (!a->json.empty()) io::checkWritable(a->json);
    vk::Context ctx(contextOptions(g));
    pptbf::FieldRenderer renderer(ctx);
    const pptbf::PptbfPass::Variants variants = a->variants == "always"     ? pptbf::PptbfPass::Variants::SpecializedAlways
                                                : a->variants == "fallback" ? pptbf::PptbfPass::Variants::Specialized
                                                : a->variants == "general"  ? pptbf::PptbfPass::Variants::General
                                                                            : throw InputError("--variants '" + a->variants + "': must be always, fallback or general");
    std::map<std::string, std::map<std::string, std::pair<double, int>>> groups;
    double total = 0;
    RateProgress bar("db bench", "samples", g.quiet);
    auto cpuSeconds = [] {
      rusage u{};
      getrusage(RUSAGE_SELF, &u);
      return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    };
    double cpu0 = 0, cpu1 = 0;
    for (uint64_t pass = 0; pass < uint64_t(a->passes); ++pass) {
    total = 0;
    groups.clear();
    cpu0 = cpuSeconds();
    for (uint64_t i = 0; i < a->count; ++i) {
      estimator::Sample s = estimator::sampleAt(a->seed, a->first + i);
      s.window.width = s.window.height = a->size;
      if (i == 0) (void)renderer.render(s.params, pptbf::Window{0, 0, 1, 8, 8}, false);  // makes the pass
      renderer.pass()->setVariants(variants);
      (void)renderer.render(s.params, s.window, false);
      const double ms = renderer.lastDeviceMs();
      if (i == 0) continue;  // JIT warm-up of the first variant
      if (a->passes > 1 && pass + 1 < uint64_t(a->passes)) continue;
      total += ms;
      const auto& p = s.params;
      auto add = [&](const std::string& group, const std::string& key) {
        auto& e = groups[group][key];
        e.first += ms;
        e.second += 1;
      };
      add("mixture", std::to_string(p.featureMixture()));
      add("tiling", std::to_string(p.tilingType()));
      add("shape", std::to_string(p.windowShape()));
      add("cellular", p.windowBlend() != 0.0f ? "yes" : "no");
      add("kernels", p.featureMixture() >= 1 && p.featureMixture() <= 4 ? std::to_string(p.featureMaxKernels()) : "-");
      add("turbulence", p.turbulenceAmplitude() != 0.0f ? "yes" : "no");
      bar.update(pass * a->count + i + 1, a->count * uint64_t(a->passes));
    }
    cpu1 = cpuSeconds();
    }
    bar.finish();
    const double n = double(a->count - 1);
    const double cpuMs = (cpu1 - cpu0) * 1000.0 / double(a->count);
    std::printf("device: %s, %d x %d, %" PRIu64 " samples\nmean PPTBF device time %.2f ms per sample: 150k samples = %.1f min of PPTBF\n"
                "process CPU time %.2f ms per sample (the load-independent cost on lavapipe: /2 cores = %.1f min for 150k)\n",
                ctx.driverDescription().c_str(), a->size, a->size, a->count - 1, total / n, total / n * 150000 / 60000,
                cpuMs, cpuMs * 150000 / 2 / 60000);
    nlohmann::json j = {{"device", ctx.driverDescription()}, {"size", a->size}, {"samples", a->count - 1},
                        {"mean_ms", total / n}, {"cpu_ms", cpuMs}};
    for (const auto& [group, m] : groups) {
      std::printf("  %-10s", group.c_str());
      for (const auto& [key, e] : m) {
        std::printf(" %s:%.1f(%d)", key.c_str(), e.first / e.second, e.second);
        j["groups"][group][key] = {{"mean_ms", e.first / e.second}, {"samples", e.second}};
      }
      std::printf("\n");
    }
    if (!a->json.empty()) io::writeTextFile(a->json, j.dump(2) + "\n");
  });
}

}  // namespace spt::cli
