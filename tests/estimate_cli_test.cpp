// `spt estimate` and `spt synth --estimate` end to end through the CLI (docs/estimator.md,
// "Estimation"): a fixed seed gives the same estimate; structure.png is what `spt render` gives
// for params.txt at the estimated scale; a held-out database sample is recovered; the synth path
// and its recipe round trip; every bad input gives one line, exit 2 and nothing written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/io/image_io.h"
#include "estimator/database.h"
#include "estimator/default_db.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace spt;
using spt::test::expectInputError;
using spt::test::runSpt;

namespace {

const std::string kData = std::string(SPT_TEST_DATA_DIR) + "/exemplars/";
const std::string kCells = kData + "cells/structure.png";

fs::path tempDir() { return spt::test::freshTempDir("spt-estimate-cli-test"); }

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(bytes(p)); }

// A short search: 4 matches, 2 steps (the defaults' search takes half a minute).
std::vector<std::string> quick(const std::string& structure, const fs::path& out, const std::string& seed = "7") {
  return {"-q", "estimate", "--structure", structure, "--k", "4", "--iterations", "2", "--time-budget", "0",
          "--seed", seed, "--out", out.string()};
}

// The cells structure, estimated once with the quick search (shared by the tests).
const fs::path& cellsRun() {
  static fs::path out = [] {
    fs::path o = tempDir() / "cells";
    const auto r = runSpt(quick(kCells, o));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return o;
  }();
  return out;
}

std::vector<float> pixels(const fs::path& p) { return io::readImage(p).pixels; }

}  // namespace

TEST(EstimateCli, WritesTheFourOutputs) {
  const fs::path& o = cellsRun();
  for (const char* f : {"params.txt", "estimate.json", "structure.png", "comparison.png"}) ASSERT_TRUE(fs::exists(o / f)) << f;
  const nlohmann::json j = readJson(o / "estimate.json");
  EXPECT_EQ(j["structure"]["width"], 450);
  EXPECT_EQ(j["matches"].size(), 4u);
  for (size_t i = 1; i < j["matches"].size(); ++i)  // nearest first
    EXPECT_LE(j["matches"][i - 1]["descriptor_distance"].get<double>(), j["matches"][i]["descriptor_distance"].get<double>());
  EXPECT_EQ(j["refinement"]["steps"], 2);
  EXPECT_EQ(j["refinement"]["stopped_by"], "iterations");
  EXPECT_GT(j["scale"].get<double>(), 0.0);
  EXPECT_EQ(j["scale"].get<double>() * 512, std::round(j["scale"].get<double>() * 512));  // multiple of 1/512, as spt synth needs
  EXPECT_EQ(bytes(o / "params.txt"), j["params"].get<std::string>());
  // The refinement never ends worse than where it started (its history is the best so far).
  const auto& h = j["refinement"]["history"];
  for (size_t i = 1; i < h.size(); ++i) EXPECT_LE(h[i].get<double>(), h[i - 1].get<double>());
  const io::Image cmp = io::readImage(o / "comparison.png");
  EXPECT_EQ(cmp.width, 3 * 450 + 16);
  EXPECT_EQ(cmp.height, 450);
  // The final structure has the exemplar's coverage (the threshold is calibrated for it).
  EXPECT_NEAR(j["final_coverage"].get<double>(), j["structure"]["coverage"].get<double>(), 0.01);
}

// The query's candidates (each match as it is) are rendered at the exemplar's size and scored
// there; the best database match is the one with the lowest mean of that J and its working
// window's, and step 6 scores it with the same full-size J. With 16 matches of cells the working
// window alone would pick another record, so the test tells the two rules apart.
TEST(EstimateCli, TheQuerysCandidatesAreScoredAtTheExemplarsSize) {
  const fs::path o = tempDir() / "cells16";
  const auto r = runSpt({"-q", "estimate", "--structure", kCells, "--k", "16", "--iterations", "1", "--time-budget", "0",
                         "--seed", "7", "--out", o.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = readJson(o / "estimate.json");
  const auto& m = j["matches"];
  ASSERT_EQ(m.size(), 16u);
  size_t best = 0, bestWorking = 0;
  auto mean = [&](size_t i) { return m[i]["full_size_distance"].get<double>() + m[i]["working_distance"].get<double>(); };
  for (size_t i = 0; i < m.size(); ++i) {
    ASSERT_TRUE(m[i]["full_size_distance"].is_number()) << i;
    EXPECT_TRUE(std::isfinite(m[i]["full_size_distance"].get<double>())) << i;
    EXPECT_GT(m[i]["full_size_distance"].get<double>(), 0.0) << i;
    if (mean(i) < mean(best)) best = i;
    if (m[i]["working_distance"].get<double>() < m[bestWorking]["working_distance"].get<double>()) bestWorking = i;
  }
  ASSERT_NE(m[best]["params"], m[bestWorking]["params"]) << "this input no longer tells the two rules apart";
  const auto& bm = j["best_match"];
  EXPECT_EQ(bm["params"], m[best]["params"]);
  EXPECT_EQ(bm["distance_parts"]["full_size"].get<double>(), m[best]["full_size_distance"].get<double>());
  EXPECT_NEAR(bm["distance"].get<double>(),
              0.5 * (bm["distance_parts"]["full_size"].get<double>() + bm["distance_parts"]["windows"].get<double>()), 1e-12);
  EXPECT_GT(j["timings_ms"]["matches_full_size"].get<double>(), 0.0);
}

TEST(EstimateCli, StructurePngIsWhatSptRenderGivesForTheEstimate) {
  const fs::path& o = cellsRun();
  const nlohmann::json j = readJson(o / "estimate.json");
  const fs::path r = tempDir() / "render.png";
  char scale[64];
  std::snprintf(scale, sizeof scale, "%.17g", j["scale"].get<double>());
  const auto run = runSpt({"-q", "render", "--params", (o / "params.txt").string(), "--size", "450x450", "--scale", scale,
                           "--binary", r.string()});
  ASSERT_EQ(run.exitCode, 0) << run.err;
  EXPECT_EQ(pixels(r), pixels(o / "structure.png"));
}

TEST(EstimateCli, AFixedSeedGivesTheSameEstimateAndAnotherSeedSearchesElsewhere) {
  const fs::path o = tempDir() / "again", other = tempDir() / "seed8";
  ASSERT_EQ(runSpt(quick(kCells, o)).exitCode, 0);
  EXPECT_EQ(bytes(o / "params.txt"), bytes(cellsRun() / "params.txt"));
  EXPECT_EQ(pixels(o / "structure.png"), pixels(cellsRun() / "structure.png"));
  EXPECT_EQ(readJson(o / "estimate.json")["distance"], readJson(cellsRun() / "estimate.json")["distance"]);
  ASSERT_EQ(runSpt(quick(kCells, other, "8")).exitCode, 0);
  EXPECT_NE(readJson(other / "estimate.json")["distance"], readJson(cellsRun() / "estimate.json")["distance"]);
}

// A database sample the default database does not hold (its indices end at 10000), rendered where
// no database window was: the estimate (default search) must come near what its own parameters
// give elsewhere. Bound (docs/estimator.md, held-out table): the check statistic D of the estimate
// at most D_self + 0.12, where D_self is that of the sample's own parameters rendered at the
// estimate's window; unrelated structures are ≈ 0.49 apart.
TEST(EstimateCli, RecoversAHeldOutDatabaseSample) {
  const fs::path d = tempDir() / "heldout";
  fs::create_directories(d);
  const auto sample = runSpt({"db", "sample", "20000", "--threshold", "0.5"});
  ASSERT_EQ(sample.exitCode, 0) << sample.err;
  { std::ofstream(d / "p.txt") << sample.out; }
  ASSERT_EQ(runSpt({"-q", "render", "--params", (d / "p.txt").string(), "--size", "256x256", "--origin", "100000,300000",
                    "--binary", (d / "s.png").string()})
                .exitCode,
            0);
  const auto r = runSpt({"-q", "estimate", "--structure", (d / "s.png").string(), "--reference-params", (d / "p.txt").string(),
                         "--reference-scale", "1", "--time-budget", "0", "--out", (d / "out").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = readJson(d / "out" / "estimate.json");
  const double self = j["reference"]["natural_scale"]["structure_distance"].get<double>();
  const double est = j["structure_distance"].get<double>();
  EXPECT_LE(est, self + 0.12) << "self " << self;
  EXPECT_LT(j["distance"].get<double>(), j["best_match"]["distance"].get<double>());  // the refinement helped
  // Step 6: finalists (and the best match, on the same footing) scored at the exemplar's size; the
  // distance is the mean of that and the working windows' mean.
  const int scored = j["refinement"]["full_size_finalists"].get<int>();
  EXPECT_GE(scored, 1);
  EXPECT_LE(scored, 6);
  for (const nlohmann::json& c : {j, j["best_match"]}) {
    ASSERT_TRUE(c.contains("distance_parts")) << c.dump();
    const double full = c["distance_parts"]["full_size"].get<double>(), windows = c["distance_parts"]["windows"].get<double>();
    EXPECT_NEAR(c["distance"].get<double>(), 0.5 * (full + windows), 1e-12);
    EXPECT_GT(full, 0.0);
  }
}

TEST(EstimateCli, SynthEstimateMakesTheStructureEstimatesAndItsRecipeReplaysWithoutEstimating) {
  const fs::path o = tempDir() / "synth", again = tempDir() / "replay";
  const auto r = runSpt({"-q", "synth", "--exemplar", kData + "cc0/gravel.png", "--estimate", "--k", "2", "--iterations", "1",
                         "--time-budget", "0", "--size", "64x48", "--out", o.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* f : {"albedo.png", "structure.png", "recipe.json", "params.txt", "estimate.json", "estimate_structure.png",
                        "comparison.png", "exemplar_structure.png"})
    EXPECT_TRUE(fs::exists(o / f)) << f;
  const nlohmann::json recipe = readJson(o / "recipe.json"), est = readJson(o / "estimate.json");
  EXPECT_EQ(recipe["pptbf"]["source"], "estimate");
  EXPECT_EQ(recipe["pptbf"]["text"], est["params"]);
  EXPECT_EQ(recipe["pptbf"]["estimate"]["distance"], est["distance"]);
  EXPECT_EQ(recipe["scale"].get<double>(), est["scale"].get<double>());
  EXPECT_EQ(fs::path(recipe["structure"]["path"].get<std::string>()), fs::absolute(o / "exemplar_structure.png"));
  // The replay needs no database: it must not estimate again.
  const std::string noDb = (tempDir() / "none.sptdb").string();
  setenv("SPT_DB", noDb.c_str(), 1);
  const auto re = runSpt({"-q", "synth", "--recipe", (o / "recipe.json").string(), "--out", again.string()});
  unsetenv("SPT_DB");
  ASSERT_EQ(re.exitCode, 0) << re.err;
  EXPECT_EQ(pixels(again / "albedo.png"), pixels(o / "albedo.png"));
  EXPECT_FALSE(fs::exists(again / "estimate.json"));
}

TEST(EstimateCli, SynthEstimateRefusesHandGivenParameters) {
  const fs::path o = tempDir() / "refused";
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--preset", "cells/stones_seg_scrop"}, {"--scale", "2"}, {"--threshold", "0.5"}}) {
    std::vector<std::string> args = {"synth", "--exemplar", kData + "cc0/gravel.png", "--estimate", "--size", "64x64", "--out", o.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    expectInputError(args, "--estimate");
    EXPECT_FALSE(fs::exists(o));
  }
  // The estimate's options without --estimate are refused, not ignored.
  expectInputError({"synth", "--exemplar", kData + "asphalt/exemplar.png", "--structure", kData + "asphalt/structure.png",
                    "--params", kData + "asphalt/pptbf_params.txt", "--size", "64x64", "--iterations", "3", "--out", o.string()},
                   "--iterations is an option of --estimate");
  EXPECT_FALSE(fs::exists(o));
}

TEST(EstimateCli, BadInputsGiveOneLineAndWriteNothing) {
  const fs::path d = tempDir() / "bad";
  fs::create_directories(d);
  const fs::path out = d / "out";
  auto write = [&](const std::string& name, int w, int h, uint8_t v) {
    const fs::path p = d / name;
    io::writeGray8BottomUp(p, w, h, std::vector<uint8_t>(size_t(w) * h, v));
    return p.string();
  };
  auto refuse = [&](const std::string& structure, const std::string& needle, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"estimate", "--structure", structure, "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    expectInputError(args, needle);
    EXPECT_FALSE(fs::exists(out)) << structure;
  };
  refuse(write("black.png", 128, 128, 0), "all black");
  refuse(write("white.png", 128, 128, 255), "all white");
  refuse(write("tiny.png", 1, 1, 255), "1x1");
  refuse(write("huge.png", 4100, 64, 0), "4100x64");
  { std::ofstream(d / "garbage.png") << "not an image at all"; }
  refuse((d / "garbage.png").string(), "garbage.png");
  refuse((d / "missing.png").string(), "missing.png");
  refuse(kCells, "spt db build", {"--db", (d / "no.sptdb").string()});
  refuse(kCells, "--k", {"--k", "0"});
  refuse(kCells, "--iterations", {"--iterations", "-1"});
  refuse(kCells, "--time-budget", {"--time-budget", "-5"});
  refuse(kCells, "--query-coverage", {"--query-coverage", "sideways"});
  refuse(kCells, "--reference-params", {"--reference-scale", "2"});

  // A database of another sampler version (valid CRC): refused with the command that rebuilds it.
  std::string db = bytes(estimator::defaultDatabasePath());
  ASSERT_GT(db.size(), 200u);
  db[16] = char(99);
  const size_t body = db.size() - 12;  // the trailer: SPTDBEND, then the CRC-32 of the bytes before it
  const uint32_t crc = estimator::crc32Of(std::span(reinterpret_cast<const uint8_t*>(db.data()), body));
  for (int k = 0; k < 4; ++k) db[body + 8 + size_t(k)] = char((crc >> (8 * k)) & 0xff);
  { std::ofstream(d / "old.sptdb", std::ios::binary) << db; }
  refuse(kCells, "spt db build", {"--db", (d / "old.sptdb").string()});
}
