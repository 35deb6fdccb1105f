// spt db bench: where a database build's device time goes — each sample rendered alone
// (PPTBF device time, timestamp queries), averaged per category (mixture, tiling, window shape,
// cellular window, kernel count), and the projection of the whole build.

#include <cinttypes>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "app/spt/bench_common.h"
#include "app/spt/cmd_db.h"
#include "engine/io/atomic_file.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/io/image_io.h"
#include "engine/vk/sequence.h"
#include "estimator/database.h"
#include "estimator/descriptor_pass.h"
#include "estimator/index.h"
#include "estimator/query.h"
#include "estimator/sampler.h"

namespace spt::cli {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// --db DB --structure S.png: one query descriptor (device, warm pass) and one FLANN query, timed;
// --records N replicates the database's index vectors with a small jitter up to N rows (the
// search time at a size the database does not have yet).
void runQueryBench(const std::string& dbPath, const std::string& structure, uint64_t records, const Globals& g) {
  const estimator::Database db = estimator::Database::load(dbPath);
  const io::Image image = io::readImage(structure);
  const estimator::PackedImage s = estimator::binaryFromImage(image);
  vk::Context ctx(contextOptions(g));
  const estimator::DescriptorDesign& d = db.design();
  const int T = int(db.header.imageSize);
  const int tiles = int(estimator::tilesFor(s.width, s.height, T).size());
  estimator::DescriptorPass pass(ctx, d, T, 1, uint64_t(s.stride) * s.height, tiles);
  const std::vector<std::pair<int, int>> sizes = {{s.width, s.height}};
  const auto layout = pass.layout(sizes);
  vk::Buffer readback(ctx, size_t(pass.outWordsPerImage()) * 4, vk::MemoryUse::Readback);
  std::vector<double> descMs;
  std::vector<uint8_t> q;
  double cpu0 = 0;
  for (int r = 0; r < 11; ++r) {
    if (r == 1) cpu0 = processCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    ctx.submit([&](vk::Sequence& seq) {
      pass.recordUpload(seq, layout, std::span(&s, 1));
      pass.recordDescribe(seq, layout);
      vk::recordCopy(seq, pass.out(), readback, size_t(pass.outWordsPerImage()) * 4);
      vk::transferBarrier(seq);
    });
    q = estimator::DescriptorPass::decode(d, static_cast<const uint32_t*>(readback.mapped())).bytes;
    if (r > 0) descMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const double cpuMs = (processCpuMs() - cpu0) / 10.0;  // per run (10 timed runs)
  std::printf("device: %s\nquery descriptor of %s (%dx%d, %d tiles): median %.2f ms (upload, describe, readback; 10 runs), "
              "process CPU %.2f ms per run\n",
              ctx.driverDescription().c_str(), structure.c_str(), s.width, s.height, tiles, median(descMs), cpuMs);
  const auto t1 = std::chrono::steady_clock::now();
  estimator::StructureIndex ix = estimator::StructureIndex::build(db);
  double buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  std::string what = "the database's " + std::to_string(ix.size()) + " records";
  estimator::Database big;
  if (records > ix.size()) {
    // Replicate the records (descriptor bytes ± 1 by a hash) up to `records` rows.
    big.header = db.header;
    const size_t rb = db.header.recordBytes();
    big.records.resize(records * rb);
    for (uint64_t i = 0; i < records; ++i) {
      const size_t src = size_t(i % db.size());
      std::memcpy(&big.records[i * rb], &db.records[src * rb], rb);
      big.records[i * rb + 5] = 0;
      if (i >= db.size())
        for (size_t b = 6; b < rb; ++b) {
          const int v = int(big.records[i * rb + b]) + int(estimator::sampleHash(i, b, 400) % 3) - 1;
          big.records[i * rb + b] = uint8_t(std::clamp(v, 0, 255));
        }
    }
    big.header.recordCount = records;
    const auto t2 = std::chrono::steady_clock::now();
    ix = estimator::StructureIndex::build(big);
    buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
    what = std::to_string(records) + " rows (the records replicated with ±1 jitter)";
  }
  // 200 different queries: the structure's descriptor, then records spread over the database
  // (a repeated query would find its tree paths in the cache). Wall time and the calling thread's
  // CPU time (FLANN searches on it), which the machine's load does not inflate.
  std::vector<std::vector<float>> vs = {ix.vectorOf(q.data())};
  for (int r = 1; r < 200; ++r) vs.push_back(ix.vectorOf(db.descriptor(size_t(uint64_t(r) * 7919 % db.size()))));
  auto threadCpu = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
  };
  std::vector<double> queryMs, queryCpuMs;
  for (const auto& v : vs) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = threadCpu();
    (void)ix.query(v.data(), 10, estimator::kDefaultChecks);
    queryCpuMs.push_back(threadCpu() - c0);
    queryMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::printf("FLANN index over %s: built in %.0f ms; one query (k = 10, %d checks, 200 different queries): median "
              "%.3f ms wall, %.3f ms thread CPU (max %.3f ms)\n",
              what.c_str(), buildMs, estimator::kDefaultChecks, median(queryMs), median(queryCpuMs),
              *std::max_element(queryCpuMs.begin(), queryCpuMs.end()));
}

}  // namespace

void addDbBenchCommand(CLI::App& db, Globals& g) {
  struct Args {
    uint64_t first = 0, count = 200, seed = estimator::kDefaultSeed;
    int size = estimator::kImageSize, passes = 1;
    std::string json, variants = "always", db, structure, cache = "on";
    uint64_t records = 0;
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
  cmd->add_option("--cache", a->cache, "PPTBF point-set and border caches: on (the engine's choice per window) or off")
      ->capture_default_str();
  cmd->add_option("--db", a->db, "With --structure: time one query descriptor and one FLANN query on this database");
  cmd->add_option("--structure", a->structure, "The query structure for --db");
  cmd->add_option("--records", a->records, "With --db: replicate the records to this many index rows first");
  cmd->callback([a, &g] {
    if (!a->db.empty() || !a->structure.empty()) {
      if (a->db.empty() || a->structure.empty()) throw InputError("--db and --structure go together");
      return dbGuard([&] { runQueryBench(a->db, a->structure, a->records, g); });
    }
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
    double cpu0 = 0, cpu1 = 0;
    for (uint64_t pass = 0; pass < uint64_t(a->passes); ++pass) {
    total = 0;
    groups.clear();
    cpu0 = processCpuMs();
    for (uint64_t i = 0; i < a->count; ++i) {
      estimator::Sample s = estimator::sampleAt(a->seed, a->first + i);
      s.window.width = s.window.height = a->size;
      if (i == 0) (void)renderer.render(s.params, pptbf::Window{0, 0, 1, 8, 8}, false);  // makes the pass
      renderer.pass()->setVariants(variants);
      if (a->cache == "off") renderer.pass()->setPointCacheEnabled(false);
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
    cpu1 = processCpuMs();
    }
    bar.finish();
    const double n = double(a->count - 1);
    const double cpuMs = (cpu1 - cpu0) / double(a->count);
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
