// spt db build | merge | info (and index | query | eval, cmd_db_query.cpp): the estimator's
// structure database (docs/estimator.md).
#include "app/spt/cmd_db.h"

#include <unistd.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "estimator/builder.h"
#include "estimator/database.h"
#include "estimator/default_db.h"
#include "estimator/sampler.h"

namespace spt::cli {

void dbGuard(const std::function<void()>& body) {
  try {
    body();
  } catch (const estimator::DbError& e) {
    throw InputError(e.what());
  }
}

std::string databaseOrDefault(const std::string& path) {
  if (!path.empty()) return path;
  const std::filesystem::path def = estimator::defaultDatabasePath();
  std::error_code ec;
  if (!std::filesystem::exists(def, ec))
    throw InputError(def.string() + ": the default structure database is missing: build it with `spt db build --count " +
                     std::to_string(estimator::kDefaultDbCount) + " --out " + def.string() + "` (or set SPT_DB)");
  return def.string();
}

RateProgress::RateProgress(std::string label, std::string unit, bool quiet, double lineSeconds)
    : label_(std::move(label)), unit_(std::move(unit)), quiet_(quiet), tty_(isatty(2) != 0), lineSeconds_(lineSeconds) {}

RateProgress::~RateProgress() { finish(); }

void RateProgress::update(uint64_t done, uint64_t total) {
  const auto now = std::chrono::steady_clock::now();
  if (!started_) {
    started_ = true;
    startDone_ = done;
    t0_ = lastDraw_ = now;
  }
  lastDone_ = done;
  lastTotal_ = total;
  draw(done == total);
}

namespace {
std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = long(s + 0.5);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}
}  // namespace

void RateProgress::draw(bool force) {
  if (quiet_ || !started_) return;
  const auto now = std::chrono::steady_clock::now();
  const double sinceDraw = std::chrono::duration<double>(now - lastDraw_).count();
  if (!force && sinceDraw < (tty_ ? 0.2 : lineSeconds_)) return;
  lastDraw_ = now;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  const double rate = elapsed > 0 ? double(lastDone_ - startDone_) / elapsed : 0.0;
  const double eta = rate > 0 ? double(lastTotal_ - lastDone_) / rate : NAN;
  const int percent = lastTotal_ ? int(100 * lastDone_ / lastTotal_) : 100;
  const int width = 24, filled = percent * width / 100;
  char line[256];
  std::snprintf(line, sizeof line, "%s [%.*s%*s] %3d%% %" PRIu64 "/%" PRIu64 " %s, %.1f %s/s, ETA %s, elapsed %s",
                label_.c_str(), filled, "########################", width - filled, "", percent, lastDone_,
                lastTotal_, unit_.c_str(), rate, unit_.c_str(), lastDone_ == lastTotal_ ? "0m00s" : duration(eta).c_str(),
                duration(elapsed).c_str());
  std::fprintf(stderr, tty_ ? "\r%s\033[K" : "%s\n", line);
  std::fflush(stderr);
  drawn_ = true;
}

void RateProgress::finish() {
  if (quiet_ || !started_) return;
  if (lastDone_ != lastTotal_) draw(true);
  if (tty_ && drawn_) std::fprintf(stderr, "\n");
  started_ = false;
}

namespace {

struct BuildArgs {
  uint64_t count = 0, seed = estimator::kDefaultSeed;
  std::string out, shard = "0/1", descriptor = estimator::descriptorDesign(estimator::kDefaultDescriptor).name;
  int batch = 64, imageSize = estimator::kImageSize;
  std::string variants = "auto";
};

estimator::DescriptorId parseDescriptor(const std::string& name) {
  if (auto id = estimator::descriptorByName(name)) return *id;
  std::string all;
  for (auto id : estimator::allDescriptors()) all += (all.empty() ? "" : ", ") + estimator::descriptorDesign(id).name;
  throw InputError("--descriptor '" + name + "': must be one of " + all);
}

void parseShard(const std::string& text, uint32_t& shard, uint32_t& shards) {
  unsigned long i = 0, k = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lu/%lu%c", &i, &k, &tail) != 2 || k < 1 || k > 100000 || i >= k)
    throw InputError("--shard '" + text + "': must be I/K with K in 1..100000 and I in 0..K-1");
  shard = uint32_t(i);
  shards = uint32_t(k);
}

void runBuild(const BuildArgs& a, const Globals& g) {
  estimator::BuildOptions o;
  if (a.count < 1 || a.count > (uint64_t(1) << 32)) throw InputError("--count " + std::to_string(a.count) + ": must be in 1..4294967296");
  if (a.batch < 1 || a.batch > 4096) throw InputError("--batch " + std::to_string(a.batch) + ": must be in 1..4096");
  if (a.imageSize < 32 || a.imageSize > 176)
    throw InputError("--image-size " + std::to_string(a.imageSize) + ": must be in 32..176");
  o.count = a.count;
  o.seed = a.seed;
  parseShard(a.shard, o.shard, o.shards);
  o.descriptor = parseDescriptor(a.descriptor);
  o.batch = a.batch;
  o.imageSize = a.imageSize;
  o.out = a.out;
  if (a.variants == "auto") o.variants = estimator::BuildOptions::Variants::Auto;
  else if (a.variants == "general") o.variants = estimator::BuildOptions::Variants::General;
  else if (a.variants == "specialized") o.variants = estimator::BuildOptions::Variants::Specialized;
  else throw InputError("--variants '" + a.variants + "': must be auto, general or specialized");
  io::checkWritable(o.out);
  vk::Context ctx(contextOptions(g));
  const auto [first, end] = estimator::shardRange(o.count, o.shard, o.shards);
  if (!g.quiet)
    std::fprintf(stderr, "spt db build: samples %" PRIu64 "..%" PRIu64 " of %" PRIu64 " (shard %u/%u), descriptor %s, %s\n",
                 first, end, o.count, o.shard, o.shards, a.descriptor.c_str(), ctx.driverDescription().c_str());
  RateProgress bar("db build", "samples", g.quiet);
  const estimator::BuildReport r = estimator::buildDatabase(ctx, o, [&](uint64_t d, uint64_t t) { bar.update(d, t); });
  bar.finish();
  if (!g.quiet) {
    if (r.upToDate)
      std::fprintf(stderr, "%s is up to date (%" PRIu64 " records)\n", o.out.string().c_str(), r.records);
    else
      std::fprintf(stderr, "%s: %" PRIu64 " records (%" PRIu64 " degenerate), %" PRIu64 " samples rendered in %.1f s%s\n",
                   o.out.string().c_str(), r.records, r.degenerate, r.rendered, r.seconds,
                   r.resumedAt ? (", resumed after " + std::to_string(r.resumedAt) + " samples").c_str() : "");
    if (r.rendered)
      std::fprintf(stderr, "device time: PPTBF %.1f s, thresholds %.1f s, descriptors %.1f s\n", r.pptbfMs / 1000,
                   r.statsMs / 1000, r.descriptorMs / 1000);
  }
}

std::string designName(uint32_t id) {
  for (auto d : estimator::allDescriptors())
    if (uint32_t(d) == id) return estimator::descriptorDesign(d).name;
  return "?";
}

void runInfo(const std::string& path, bool json, bool categories) {
  const estimator::Database db = estimator::Database::load(path);
  const estimator::DbHeader& h = db.header;
  size_t degenerate = 0;
  std::vector<size_t> perLevel(h.levels, 0);
  for (size_t i = 0; i < db.size(); ++i) {
    degenerate += (db.flags(i) & estimator::kFlagDegenerate) ? 1 : 0;
    perLevel[size_t(db.level(i))]++;
  }
  std::map<std::string, std::map<int, size_t>> shares;
  if (categories)
    for (uint64_t s = h.firstSample; s < h.endSample; ++s) {
      const estimator::Sample smp = estimator::sampleAt(h.seed, s);
      shares["tiling"][smp.params.tilingType()]++;
      shares["window_shape"][smp.params.windowShape()]++;
      shares["mixture"][smp.params.featureMixture()]++;
    }
  const uint64_t bytes = std::filesystem::file_size(path);
  if (json) {
    nlohmann::json j = {{"file", path},
                        {"format_version", h.formatVersion},
                        {"sampler_version", h.samplerVersion},
                        {"descriptor", designName(h.descriptorId)},
                        {"descriptor_id", h.descriptorId},
                        {"descriptor_bytes", h.descriptorBytes},
                        {"image_size", h.imageSize},
                        {"levels", std::vector<float>(h.levelFractions, h.levelFractions + h.levels)},
                        {"seed", h.seed},
                        {"sample_count", h.sampleCount},
                        {"first_sample", h.firstSample},
                        {"end_sample", h.endSample},
                        {"whole", h.whole()},
                        {"records", h.recordCount},
                        {"records_per_level", perLevel},
                        {"degenerate_records", degenerate},
                        {"record_bytes", h.recordBytes()},
                        {"file_bytes", bytes},
                        {"device", h.device}};
    if (categories) {
      nlohmann::json c;
      for (const auto& [name, m] : shares) {
        nlohmann::json e;
        for (const auto& [k, n] : m) e[std::to_string(k)] = double(n) / double(h.endSample - h.firstSample);
        c[name] = e;
      }
      j["category_shares"] = c;
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s: spt structure database, format %u, sampler %u, seed %" PRIu64 "\n", path.c_str(), h.formatVersion,
              h.samplerVersion, h.seed);
  std::printf("  samples %" PRIu64 "..%" PRIu64 " of %" PRIu64 "%s\n", h.firstSample, h.endSample, h.sampleCount,
              h.whole() ? " (whole database)" : " (a shard: merge with spt db merge)");
  std::printf("  records %" PRIu64 " (%zu degenerate, left out of the index), levels", h.recordCount, degenerate);
  for (uint32_t l = 0; l < h.levels; ++l) std::printf(" %g", double(h.levelFractions[l]));
  std::printf("\n  descriptor %s (id %u, %u bytes), images %u x %u, %u bytes per record, file %" PRIu64 " bytes\n",
              designName(h.descriptorId).c_str(), h.descriptorId, h.descriptorBytes, h.imageSize, h.imageSize,
              h.recordBytes(), bytes);
  std::printf("  rendered on: %s\n", h.device.c_str());
  for (const auto& [name, m] : shares) {
    std::printf("  %s shares:", name.c_str());
    for (const auto& [k, n] : m) std::printf(" %d:%.1f%%", k, 100.0 * double(n) / double(h.endSample - h.firstSample));
    std::printf("\n");
  }
}

}  // namespace

void addDbCommand(CLI::App& app, Globals& g) {
  auto* db = app.add_subcommand("db", "The estimator's structure database: build (resumable, in shards), merge, info, index, query, eval");
  db->require_subcommand(1);

  auto a = std::make_shared<BuildArgs>();
  auto* build = db->add_subcommand("build", "Render N sampled PPTBF structures at 20/50/80 % and store their descriptors");
  build->add_option("--count", a->count, "Samples N in the database (3 records each)")->required();
  build->add_option("--out", a->out, "Output database file (a shard's file with --shard)")->required();
  build->add_option("--shard", a->shard, "Build only shard I of K: samples [I*N/K, (I+1)*N/K)")->capture_default_str();
  build->add_option("--seed", a->seed, "Sampler seed")->capture_default_str();
  build->add_option("--descriptor", a->descriptor, "Descriptor design: s2, chords, mixed")->capture_default_str();
  build->add_option("--batch", a->batch, "Samples per device submission")->capture_default_str();
  build->add_option("--variants", a->variants,
                    "PPTBF shader variants (same records): general, specialized (faster per pixel once compiled; on "
                    "a CPU device each variant's compile takes seconds), auto (general on a CPU device, specialized "
                    "on a GPU from 100000 samples)")
      ->capture_default_str();
  build->add_option("--image-size", a->imageSize, "Side of each sample's image in pixels (one world unit each)")
      ->capture_default_str();
  build->callback([a, &g] { dbGuard([&] { runBuild(*a, g); }); });

  auto mergeOut = std::make_shared<std::string>();
  auto mergeIn = std::make_shared<std::vector<std::string>>();
  auto* merge = db->add_subcommand("merge", "Merge shard files into one database (byte-identical to a single build)");
  merge->add_option("--out", *mergeOut, "Output database file")->required();
  merge->add_option("SHARD", *mergeIn, "Shard files (any order)")->required();
  merge->callback([mergeOut, mergeIn, &g] {
    dbGuard([&] {
      std::vector<std::filesystem::path> in(mergeIn->begin(), mergeIn->end());
      std::vector<std::filesystem::path> inputs(in);
      io::checkWritable(*mergeOut, inputs);
      for (const std::string& w : estimator::mergeShards(in, *mergeOut)) std::fprintf(stderr, "spt: warning: %s\n", w.c_str());
      if (!g.quiet) std::fprintf(stderr, "%s: merged %zu shards\n", mergeOut->c_str(), in.size());
    });
  });

  struct HeadArgs {
    std::string in, out;
    uint64_t count = 0;
  };
  auto ha = std::make_shared<HeadArgs>();
  auto* head = db->add_subcommand("head", "The database of the first N samples of a larger one (the bytes of `spt db build --count N`, "
                                          "nothing rendered)");
  head->add_option("DB", ha->in, "Whole database file")->required();
  head->add_option("--count", ha->count, "Samples N to keep")->required();
  head->add_option("--out", ha->out, "Output database file")->required();
  head->callback([ha, &g] {
    dbGuard([&] {
      std::vector<std::filesystem::path> inputs = {ha->in};
      io::checkWritable(ha->out, inputs);
      estimator::headDatabase(ha->in, ha->count, ha->out);
      if (!g.quiet) std::fprintf(stderr, "%s: the first %" PRIu64 " samples of %s\n", ha->out.c_str(), ha->count, ha->in.c_str());
    });
  });

  auto infoPath = std::make_shared<std::string>();
  auto infoJson = std::make_shared<bool>(false);
  auto infoCat = std::make_shared<bool>(false);
  auto* info = db->add_subcommand("info", "Describe a database file (checks it completely)");
  info->add_option("DB", *infoPath, "Database file (default: the default database)");
  info->add_flag("--json", *infoJson, "JSON on stdout");
  info->add_flag("--categories", *infoCat, "Also the share of each tiling, window shape and mixture (regenerates the samples)");
  info->callback([infoPath, infoJson, infoCat] {
    dbGuard([&] { runInfo(databaseOrDefault(*infoPath), *infoJson, *infoCat); });
  });

  struct SampleArgs {
    uint64_t index = 0, seed = estimator::kDefaultSeed;
    float threshold = 0.5f;
  };
  auto sa = std::make_shared<SampleArgs>();
  auto* sample = db->add_subcommand("sample", "Print the parameter file of a database sample (regenerated by the sampler)");
  sample->add_option("INDEX", sa->index, "Sample index")->required();
  sample->add_option("--seed", sa->seed, "Sampler seed")->capture_default_str();
  sample->add_option("--threshold", sa->threshold, "Line 1 (the foreground fraction: 0.2, 0.5, 0.8 in the database)")
      ->capture_default_str();
  sample->callback([sa] {
    if (!(sa->threshold >= 0.0f && sa->threshold <= 1.0f)) throw InputError("--threshold: must be in [0, 1]");
    estimator::Sample s = estimator::sampleAt(sa->seed, sa->index);
    s.params.threshold = sa->threshold;
    std::cout << s.params.toText();
    std::fprintf(stderr, "sample %" PRIu64 ": database window origin %.0f,%.0f, scale 1, %dx%d (spt render --params FILE "
                 "--origin %.0f,%.0f --size %dx%d --scale 1)\n",
                 sa->index, s.window.ox, s.window.oy, estimator::kImageSize, estimator::kImageSize, s.window.ox,
                 s.window.oy, estimator::kImageSize, estimator::kImageSize);
  });

  addDbQueryCommands(*db, g);
  addDbBenchCommand(*db, g);
  addDbSheetCommand(*db, g);
}

}  // namespace spt::cli
