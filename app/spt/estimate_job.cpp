// spt estimate: the PPTBF parameters, scale and threshold of a binary structure (paper §4;
// docs/estimator.md, "Estimation"). The job itself is estimator/estimate.h; this file reads the
// structure, runs it with a progress bar and writes the outputs.
#include "app/spt/estimate_job.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/spt/cmd_db.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/staged_dir.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/structure/structure_make.h"
#include "estimator/database.h"
#include "estimator/default_db.h"
#include "estimator/index.h"
#include "estimator/structure_distance.h"
#include "spt_version.h"

namespace spt::cli {
namespace fs = std::filesystem;

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

int integerOption(const std::string& text, const std::string& what, int lo, int hi) {
  const double v = parseNumber(text, what, lo, hi);
  if (v != std::floor(v)) throw InputError(what + " " + text + ": must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return int(v);
}

// The refinement's best distance on stderr: a redrawn bar on a terminal, nothing otherwise.
class BestProgress {
 public:
  explicit BestProgress(bool quiet) : on_(!quiet && isatty(2)) {}
  ~BestProgress() { finish(); }
  void update(int done, int total, double best) {
    if (!on_) return;
    const int width = 30, filled = total ? done * width / total : width;
    std::fprintf(stderr, "\restimate [%.*s%*s] step %d/%d, best distance %.4f", filled, "##############################",
                 width - filled, "", done, total, best);
    std::fflush(stderr);
    drawn_ = true;
  }
  void finish() {
    if (on_ && drawn_) std::fprintf(stderr, "\n");
    on_ = false;
  }

 private:
  bool on_, drawn_ = false;
};

nlohmann::json candidateJson(const estimator::Candidate& c) {
  nlohmann::json j = {{"params", c.params.toText()}, {"scale", c.scale}, {"threshold", c.params.threshold},
                      {"distance", c.objective}, {"working_coverage", c.coverage}};
  if (c.fullSizeObjective && c.windowsObjective)
    j["distance_parts"] = {{"full_size", *c.fullSizeObjective}, {"windows", *c.windowsObjective}};
  return j;
}

// The check statistic (structure_distance.h) of a full-size binary against the exemplar's stats.
nlohmann::json checkStatistic(const estimator::StructureStats& ex, const std::vector<uint8_t>& binary, int w, int h) {
  const estimator::StructureDistanceParts p =
      estimator::structureDistanceParts(ex, estimator::structureStats(estimator::packedFrom(binary, w, h)));
  return {{"structure_distance", p.total()},
          {"structure_distance_parts", {{"rho", p.rho}, {"coverage", p.coverage}, {"granulometry_bg", p.granulometryBg},
                                        {"granulometry_fg", p.granulometryFg}}}};
}

std::vector<uint8_t> unpack(const estimator::PackedImage& im) {
  std::vector<uint8_t> v(size_t(im.width) * im.height);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) v[size_t(y) * im.width + x] = im.at(x, y) ? 1 : 0;
  return v;
}

}  // namespace

void addEstimateOptions(CLI::App& cmd, EstimateArgs& a, bool withSeed) {
  cmd.add_option("--db", a.db, "Structure database (default: the shipped default database; its index DB.flann is used when present)");
  cmd.add_option("--k", a.k, "Database matches to start from (1..64)")->capture_default_str();
  cmd.add_option("--iterations", a.iterations, "Metropolis refinement steps (0..10000)")->capture_default_str();
  cmd.add_option("--time-budget", a.timeBudget,
                 "Seconds for the whole estimate (0 = no limit); the refinement stops early when it would pass it")
      ->capture_default_str();
  if (withSeed) cmd.add_option("--seed", a.seed, "Seed of every random choice of the search")->capture_default_str();
  cmd.add_option("--reference-params", a.referenceParams,
                 "Also score this parameter file (e.g. the authors' fit) at its natural scale (the exemplar's width = 400 world "
                 "units) and at its best scale; reported in estimate.json, never used by the search");
  cmd.add_option("--reference-scale", a.referenceScale,
                 "The scale (world units per pixel) --reference-params is scored at instead of 400 / exemplar width "
                 "(e.g. the scale a test structure was rendered at)");
  cmd.add_option("--query-coverage", a.queryCoverage,
                 "How the query meets the database's thresholds: morph (erode/dilate to the nearest level) or own")
      ->capture_default_str();
}

estimator::EstimateOptions estimateOptionsFrom(const EstimateArgs& a) {
  estimator::EstimateOptions o;
  o.k = integerOption(a.k, "--k", 1, 64);
  o.iterations = integerOption(a.iterations, "--iterations", 0, 10000);
  o.timeBudget = parseNumber(a.timeBudget, "--time-budget", 0, 86400);
  const double seed = parseNumber(a.seed, "--seed", 0, 4294967295.0);
  if (seed != std::floor(seed)) throw InputError("--seed " + a.seed + ": must be an integer");
  o.seed = uint64_t(seed);
  if (a.queryCoverage == "morph") o.queryCoverage = estimator::QueryCoverage::Morph;
  else if (a.queryCoverage == "own") o.queryCoverage = estimator::QueryCoverage::Own;
  else throw InputError("--query-coverage '" + a.queryCoverage + "': must be morph or own");
  if (!a.referenceParams.empty()) o.reference = pptbf::loadParams(a.referenceParams);
  if (!a.referenceScale.empty()) {
    if (a.referenceParams.empty()) throw InputError("--reference-scale needs --reference-params");
    o.referenceScale = parseNumber(a.referenceScale, "--reference-scale", 1.0 / 512, 1024);
  }
  return o;
}

estimator::PackedImage loadEstimateStructure(const fs::path& file, bool quiet) {
  const std::string name = file.string();
  int alpha = -1;
  const io::Image im = structure::readInputImage(file, &alpha, size_t(estimator::kMaxExemplarSide) * estimator::kMaxExemplarSide);
  if (im.width < estimator::kMinExemplarSide || im.height < estimator::kMinExemplarSide || im.width > estimator::kMaxExemplarSide ||
      im.height > estimator::kMaxExemplarSide)
    throw InputError(name + ": " + std::to_string(im.width) + "x" + std::to_string(im.height) + " is outside the sizes " +
                     std::to_string(estimator::kMinExemplarSide) + ".." + std::to_string(estimator::kMaxExemplarSide) +
                     " a side that spt estimate accepts");
  structure::checkImageShape(im, name, alpha);
  structure::Binary b;
  try {
    b = structure::binaryStructureFromImage(im, name, alpha);
  } catch (const structure::StructureImageError& e) {
    const std::string what = e.what();
    if (what.find("has no foreground") != std::string::npos || what.find("has no background") != std::string::npos)
      throw InputError(name + ": the structure is all one colour (all " +
                       std::string(what.find("no foreground") != std::string::npos ? "black" : "white") +
                       "): there is no structure to estimate");
    // Not a binary image: binarize it as `spt structure make` does by default (its checks too).
    const structure::MadeStructure made = makeCheckedStructure(name, {});
    b = made.structure;
    if (!quiet)
      std::fprintf(stderr, "spt: %s is not a binary structure: binarized as `spt structure make` does (Otsu threshold %.4f, "
                           "foreground = the %s pixels, %.1f %%)\n",
                   name.c_str(), double(made.threshold), made.brightIsForeground ? "bright" : "dark", 100.0 * made.foregroundFraction);
  }
  size_t fg = 0;
  for (uint8_t v : b.data) fg += v ? 1 : 0;
  if (fg == 0 || fg == b.size())
    throw InputError(name + ": the structure is all " + std::string(fg ? "white" : "black") + ": there is no structure to estimate");
  return estimator::packBinary(b.data, b.width, b.height);
}

EstimateOutcome runEstimateJob(vk::Context& ctx, const estimator::PackedImage& s, const std::string& structureName,
                               const std::string& dbArg, const estimator::EstimateOptions& options, bool quiet,
                               const estimator::EstimateProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  estimator::EstimateOptions o = options;
  if (!o.budgetStart) o.budgetStart = t0;  // the database's loading counts too
  std::string dbPath = dbArg;
  if (!dbPath.empty()) {
    std::error_code ec;
    if (!fs::exists(dbPath, ec))
      throw InputError(dbPath + ": no such structure database: build one with `spt db build --count " +
                       std::to_string(estimator::kDefaultDbCount) + " --out " + dbPath +
                       "` (or leave out --db for the shipped default database)");
  }
  dbPath = databaseOrDefault(dbPath);
  EstimateOutcome e;
  estimator::Database db;
  estimator::StructureIndex ix;
  dbGuard([&] {
    db = estimator::Database::load(dbPath);
    ix = estimator::StructureIndex::loadOrBuild(db, dbPath, quiet);
  });
  const double loadMs = msSince(t0);
  BestProgress bar(quiet);
  e.result = estimator::estimate(ctx, db, ix, s, o, [&](int d, int n, double best) {
    bar.update(d, n, best);
    if (progress) progress(d, n, best);
  });
  bar.finish();
  const auto tf = std::chrono::steady_clock::now();
  e.final = estimator::finalStructure(ctx, e.result.best, s.width, s.height, e.result.exemplarCoverage);
  const double finalMs = msSince(tf);
  // The independent statistic (not optimized): structure_distance.h on the full-size binaries.
  const auto tsd = std::chrono::steady_clock::now();
  const estimator::StructureStats ex = estimator::structureStats(s);
  const nlohmann::json checkFinal = checkStatistic(ex, e.final.binary, s.width, s.height);
  const double dFinal = checkFinal["structure_distance"].get<double>();
  const estimator::Candidate& bm = e.result.bestMatch;
  e.matchBinary = estimator::renderOwnThreshold(ctx, bm.params, bm.scale, s.width, s.height);
  const nlohmann::json checkMatch = checkStatistic(ex, e.matchBinary, s.width, s.height);
  const double dMatch = checkMatch["structure_distance"].get<double>();
  nlohmann::json reference;
  if (e.result.referenceNatural) {
    for (const auto& [name, c] : {std::pair{"natural_scale", *e.result.referenceNatural}, std::pair{"best_scale", *e.result.referenceBestScale}}) {
      const estimator::FinalStructure f = estimator::finalStructure(ctx, c, s.width, s.height, -1.0);
      nlohmann::json j = candidateJson(c);
      j["scale"] = f.scale;
      j["coverage"] = f.coverage;
      j.update(checkStatistic(ex, f.binary, s.width, s.height));
      reference[name] = j;
    }
  }
  const double statsMs = msSince(tsd);

  const estimator::EstimateResult& r = e.result;
  nlohmann::json matches = nlohmann::json::array();
  for (size_t i = 0; i < r.matches.size(); ++i) {
    const estimator::Match& m = r.matches[i];
    matches.push_back({{"record", m.record}, {"sample", m.sample}, {"level", m.levelFraction}, {"descriptor_distance", m.distance},
                       {"full_size_distance", i < r.matchFullSize.size() ? nlohmann::json(r.matchFullSize[i]) : nlohmann::json()},
                       {"working_distance", i < r.matchWorking.size() ? nlohmann::json(r.matchWorking[i]) : nlohmann::json()},
                       {"downsampling", m.factor}, {"scale", m.scale}, {"params", m.params.toText()}});
  }
  nlohmann::json best = candidateJson(bm);
  best.update(checkMatch);
  e.json = {
      {"command", "estimate"},
      {"spt_version", SPT_VERSION},
      {"structure", {{"path", structureName}, {"width", s.width}, {"height", s.height}, {"coverage", r.exemplarCoverage}}},
      {"params", e.final.params.toText()},
      {"threshold", e.final.params.threshold},
      {"scale", e.final.scale},
      {"scale_unit", "world units per exemplar pixel"},
      {"origin", {e.final.window.ox, e.final.window.oy}},
      {"render_command", "spt render --params params.txt --size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                             " --scale " + nlohmann::json(e.final.scale).dump() + " --binary structure.png"},
      {"distance", r.best.objective},
      {"distance_parts", candidateJson(r.best).value("distance_parts", nlohmann::json::object())},
      {"objective", "J = L2 distance in the database descriptor's index space (coverage x 4 included) + granulometry "
                    "EMDs, at the working resolution; distance = mean of J over the exemplar's whole extent rendered at "
                    "its size (downsampled like the exemplar) and J's mean over 4 working windows (docs/estimator.md §9)"},
      {"final_coverage", e.final.coverage},
      {"structure_distance", dFinal},
      {"structure_distance_parts", checkFinal["structure_distance_parts"]},
      {"check_statistic", "structure distance D (estimator/structure_distance.h) at full resolution, never computed by the search"},
      {"best_match", best},
      {"reference", reference},
      {"matches", matches},
      {"database", {{"path", dbPath}, {"records", db.size()}, {"indexed", ix.size()}, {"descriptor", db.design().name},
                    {"crc32", db.fileCrc}}},
      {"query", {{"coverage", o.queryCoverage == estimator::QueryCoverage::Morph ? "morph" : "own"},
                 {"morph_radius", r.morphRadius}, {"query_coverage", r.queryCoverage}, {"k", o.k}}},
      {"working", {{"factor", r.workingFactor}, {"feature_pixels", r.featurePixels}, {"width", r.workingWidth}, {"height", r.workingHeight}}},
      {"refinement", {{"iterations", o.iterations}, {"steps", r.steps}, {"evaluations", r.evaluations}, {"seed", o.seed},
                      {"chains", o.chains}, {"proposals", o.proposals}, {"time_budget", o.timeBudget},
                      {"stopped_by", r.stoppedByTime ? "time budget" : "iterations"}, {"history", r.history},
                      {"full_size_finalists", r.fullSizeScored}}},
      {"timings_ms", {{"database_and_index", loadMs}, {"query", r.timings.queryMs}, {"monte_carlo", r.timings.monteCarloMs},
                      {"matches_full_size", r.timings.matchesFullSizeMs},
                      {"refinement", r.timings.refineMs}, {"full_size", r.timings.fullSizeMs}, {"final_render", finalMs}, {"statistics", statsMs},
                      {"total", msSince(t0)}}},
      {"device", ctx.driverDescription()}};
  if (!quiet) {
    std::fprintf(stderr, "spt: estimated %s (%dx%d, %.1f %% foreground): distance %.4f (best database match %.4f), "
                         "structure distance %.4f (match %.4f); scale %.6g world units/pixel, threshold %.4f; %d evaluations%s in %.1f s\n",
                 structureName.c_str(), s.width, s.height, 100 * r.exemplarCoverage, r.best.objective, bm.objective, dFinal, dMatch,
                 e.final.scale, double(e.final.params.threshold), r.evaluations, r.stoppedByTime ? " (stopped by the time budget)" : "",
                 msSince(t0) / 1000);
  }
  return e;
}

void writeEstimateFiles(const fs::path& dir, const estimator::PackedImage& s, const EstimateOutcome& e,
                        const EstimateFileNames& names) {
  const int W = s.width, H = s.height;
  io::writeTextFile(dir / names.params, e.final.params.toText());
  io::writeTextFile(dir / names.json, e.json.dump(2) + "\n");
  std::vector<uint8_t> bin(e.final.binary.size());
  for (size_t i = 0; i < bin.size(); ++i) bin[i] = e.final.binary[i] ? 255 : 0;
  io::writeGray8BottomUp(dir / names.structure, W, H, bin);
  // comparison.png: exemplar | best database match | refined, 8 grey pixels apart.
  const std::vector<uint8_t>& match = e.matchBinary;
  const std::vector<uint8_t> ex = unpack(s);
  const int gap = 8, CW = 3 * W + 2 * gap;
  std::vector<uint8_t> sheet(size_t(CW) * H, 128);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const size_t i = size_t(y) * W + x, row = size_t(y) * CW;
      sheet[row + x] = ex[i] ? 255 : 0;
      sheet[row + W + gap + x] = match[i] ? 255 : 0;
      sheet[row + 2 * (W + gap) + x] = e.final.binary[i] ? 255 : 0;
    }
  io::writeGray8BottomUp(dir / names.comparison, CW, H, sheet);
}

void addEstimateCommand(CLI::App& app, Globals& g) {
  struct Args {
    EstimateArgs e;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("estimate",
                                 "PPTBF parameters, scale and threshold of a binary structure (database query + Metropolis refinement)");
  cmd->add_option("--structure", a->e.structure, "Binary structure, white = foreground (a photo is binarized as `spt structure make` does)")
      ->required();
  addEstimateOptions(*cmd, a->e);
  cmd->add_option("--out", a->e.out, "Output directory: params.txt, estimate.json, structure.png, comparison.png")->required();
  cmd->callback([a, &g] {
    estimator::EstimateOptions o = estimateOptionsFrom(a->e);
    o.budgetStart = std::chrono::steady_clock::now();  // the budget covers the whole command
    io::StagedDirectory out(a->e.out, {"params.txt", "estimate.json", "structure.png", "comparison.png"}, {a->e.structure});
    const estimator::PackedImage s = loadEstimateStructure(a->e.structure, g.quiet);
    vk::Context ctx(contextOptions(g));
    const EstimateOutcome e = runEstimateJob(ctx, s, a->e.structure, a->e.db, o, g.quiet);
    writeEstimateFiles(out.tempPath(), s, e);
    out.commit();
    if (!g.quiet) std::fprintf(stderr, "spt: wrote %s/{params.txt,estimate.json,structure.png,comparison.png}\n", a->e.out.c_str());
  });
}

}  // namespace spt::cli
