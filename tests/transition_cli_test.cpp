// Transitions through the command line (docs/transitions.md): spt render --to at t = 0 / 1 writes
// the plain renders' bytes; spt morph writes its frames, sheet and json; spt structure render and
// spt synth take the same options; a synth recipe with a transition and a second material replays
// to the same bytes; bad transition input gives one line, exit 2 and writes nothing; spt bench
// transition reports device and CPU times and their ratios.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "engine/io/image_io.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

using spt::test::expectInputError;
using spt::test::runSpt;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() { return spt::test::freshTempDir("spt-transition-cli-test"); }
fs::path data(const std::string& rel) { return fs::path(SPT_TEST_DATA_DIR) / rel; }

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

const char* kA = "cells/stones_seg_scrop";
const char* kB = "grains/whiteash_seg_scrop";

}  // namespace

TEST(TransitionCli, RenderAtTZeroAndOneWritesThePlainRenders) {
  const fs::path d = tempDir();
  const std::vector<std::string> window{"--size", "96x64", "--origin", "-40,300"};
  auto render = [&](std::vector<std::string> args, const std::string& tag) {
    args.insert(args.begin(), "render");
    args.insert(args.end(), window.begin(), window.end());
    args.insert(args.end(), {"--binary", (d / (tag + "binary.png")).string(), "--field", (d / (tag + "field.exr")).string()});
    const auto r = runSpt(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  };
  render({"--preset", kA}, "a");
  render({"--preset", kB}, "b");
  render({"--preset", kA, "--to", kB, "--t", "0"}, "t0");
  render({"--preset", kA, "--to", kB, "--t", "1"}, "t1");
  render({"--preset", kA, "--to", kB, "--transition", "linear:-40,0,54,0"}, "lin");
  for (const char* k : {"binary.png", "field.exr"}) {
    EXPECT_EQ(bytes(d / (std::string("t0") + k)), bytes(d / (std::string("a") + k))) << k;
    EXPECT_EQ(bytes(d / (std::string("t1") + k)), bytes(d / (std::string("b") + k))) << k;
  }
  // Across the map: its left column is A's, its right column B's, the middle neither.
  const spt::io::Image lin = spt::io::readImage(d / "linfield.exr"), a = spt::io::readImage(d / "afield.exr"),
                       b = spt::io::readImage(d / "bfield.exr");
  int leftA = 0, rightB = 0, midA = 0, midB = 0;
  for (int y = 0; y < lin.height; ++y) {
    leftA += lin.at(0, y) == a.at(0, y);
    rightB += lin.at(95, y) == b.at(95, y);
    midA += lin.at(48, y) == a.at(48, y);
    midB += lin.at(48, y) == b.at(48, y);
  }
  EXPECT_EQ(leftA, lin.height);
  EXPECT_EQ(rightB, lin.height);
  EXPECT_LT(midA + midB, lin.height / 4);
}

// An image map: a grey image stretched over a world rectangle, t = 0 outside it. Here black on
// its left half and white on its right: A left of the rectangle and on its left half, B on its
// right half.
TEST(TransitionCli, ImageMapPicksTheSidesWhereItIsBlackAndWhite) {
  const fs::path d = tempDir();
  spt::io::Image map;
  map.width = 8, map.height = 4, map.channels = 1;
  map.pixels.assign(32, 0.0f);
  for (int y = 0; y < 4; ++y)
    for (int x = 4; x < 8; ++x) map.at(x, y) = 1.0f;
  spt::io::writeImage(d / "map.png", map, spt::io::PixelType::U8);
  const std::string spec = "image:" + (d / "map.png").string() + ":32,0,64,48";
  for (const auto& [args, name] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--preset", kA}, "a"}, {{"--preset", kB}, "b"}, {{"--preset", kA, "--to", kB, "--transition", spec}, "m"}}) {
    std::vector<std::string> full{"render", "--size", "96x48", "--labels", (d / (name + "l.png")).string(),
                                  "--labels-count", "8", "--field", (d / (name + ".exr")).string()};
    full.insert(full.end(), args.begin(), args.end());
    const auto r = runSpt(full);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  }
  const spt::io::Image m = spt::io::readImage(d / "m.exr"), a = spt::io::readImage(d / "a.exr"),
                       b = spt::io::readImage(d / "b.exr");
  int leftA = 0, insideA = 0, rightB = 0;
  for (int y = 0; y < 48; ++y) {
    leftA += m.at(10, y) == a.at(10, y);     // X = 10: outside the rectangle
    insideA += m.at(40, y) == a.at(40, y);   // X = 40: the black half (bilinear: black up to X = 60)
    rightB += m.at(90, y) == b.at(90, y);    // X = 90: the white half
  }
  EXPECT_EQ(leftA, 48);
  EXPECT_EQ(insideA, 48);
  EXPECT_EQ(rightB, 48);
}

TEST(TransitionCli, MorphWritesFramesSheetAndJson) {
  const fs::path out = tempDir() / "morph";
  const auto r = runSpt({"morph", "--preset", kA, "--to", kB, "--frames", "5", "--size", "48x40", "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(bytes(out / "morph.json"));
  ASSERT_EQ(j.at("frames").size(), 5u);
  EXPECT_EQ(j["frames"][0]["t"].get<double>(), 0.0);
  EXPECT_EQ(j["frames"][4]["t"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["frames"][2]["t"].get<double>(), 0.5);
  for (int k = 0; k < 5; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "binary_%03d.png", k);
    const spt::io::Image im = spt::io::readImage(out / name);
    EXPECT_EQ(im.width, 48);
    EXPECT_EQ(im.height, 40);
  }
  const spt::io::Image sheet = spt::io::readImage(out / "sheet.png");
  EXPECT_EQ(sheet.width, 3 * (48 + 4) + 4);
  EXPECT_EQ(sheet.height, 2 * (40 + 4) + 4);
  // Frame 0 is A's binary structure of the same window.
  const fs::path plain = tempDir() / "a.png";
  ASSERT_EQ(runSpt({"render", "--preset", kA, "--size", "48x40", "--binary", plain.string()}).exitCode, 0);
  EXPECT_EQ(bytes(plain), bytes(out / "binary_000.png"));
}

TEST(TransitionCli, StructureRenderFollowsTheTransition) {
  const fs::path d = tempDir();
  auto run = [&](std::vector<std::string> extra, const std::string& name) {
    std::vector<std::string> args{"structure", "render", "--preset", kA, "--size", "64x48", "--out", (d / name).string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runSpt(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
  };
  run({}, "a");
  run({"--to", kB, "--t", "0"}, "t0");
  run({"--to", kB, "--transition", "radial:32,24,5,30"}, "radial");
  for (const char* f : {"binary.png", "distance.exr", "guidance.png", "chi.png", "labels.png"})
    EXPECT_EQ(bytes(d / "t0" / f), bytes(d / "a" / f)) << f;
  EXPECT_NE(bytes(d / "radial" / "binary.png"), bytes(d / "a" / "binary.png"));
}

TEST(TransitionCli, TwoMaterialSynthReplaysFromItsRecipe) {
  const fs::path d = tempDir();
  const fs::path e = data("exemplars");
  const auto r = runSpt({"synth", "--exemplar", (e / "cells/exemplar.png").string(), "--structure",
                         (e / "cells/structure.png").string(), "--params", (e / "cells/pptbf_params.txt").string(),
                         "--to-exemplar", (e / "asphalt/exemplar.png").string(), "--to-structure",
                         (e / "asphalt/structure.png").string(), "--to", (e / "asphalt/pptbf_params.txt").string(),
                         "--transition", "linear:0,0,120,0", "--size", "160x64", "--tile", "96", "--out",
                         (d / "first").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(bytes(d / "first" / "recipe.json"));
  EXPECT_EQ(j.at("transition").at("map").get<std::string>(), "linear:0,0,120,0");
  EXPECT_EQ(j["transition"].at("to").at("source").get<std::string>(), "file");
  EXPECT_TRUE(j["transition"].contains("to_exemplar"));
  // The material mask: A on the left, B on the right (t = 1 beyond 120 world units).
  const spt::io::Image m = spt::io::readImage(d / "first" / "material.png");
  int left = 0, right = 0;
  for (int y = 0; y < m.height; ++y) left += m.at(0, y) > 0.5f, right += m.at(m.width - 1, y) > 0.5f;
  EXPECT_EQ(left, 0);
  EXPECT_EQ(right, m.height);
  const auto again = runSpt({"synth", "--recipe", (d / "first" / "recipe.json").string(), "--out", (d / "again").string()});
  ASSERT_EQ(again.exitCode, 0) << again.err;
  for (const char* f : {"albedo.png", "coords.exr", "structure.png", "material.png", "band.png"})
    EXPECT_EQ(bytes(d / "first" / f), bytes(d / "again" / f)) << f;
}

TEST(TransitionCli, BadTransitionsAreOneLineAndWriteNothing) {
  const fs::path d = tempDir();
  const std::string out = (d / "x.png").string();
  const fs::path grey = d / "grey.txt";
  std::ofstream(grey) << "not an image";
  expectInputError({"render", "--preset", kA, "--to", kB, "--t", "1.5", "--binary", out}, "--t");
  expectInputError({"render", "--preset", kA, "--to", kB, "--t", "-0.1", "--binary", out}, "--t");
  expectInputError({"render", "--preset", kA, "--to", kB, "--transition", "linear:0,0,0,0", "--binary", out}, "width 0");
  expectInputError({"render", "--preset", kA, "--to", kB, "--transition", "radial:0,0,9,9", "--binary", out}, "width 0");
  expectInputError({"render", "--preset", kA, "--to", kB, "--transition", "image:" + grey.string() + ":0,0,10,10",
                    "--binary", out},
                   "cannot be read");
  expectInputError({"render", "--preset", kA, "--to", kB, "--transition", "image:" + grey.string() + ":0,0,0,10",
                    "--binary", out},
                   "W and H");
  expectInputError({"render", "--preset", kA, "--to", kB, "--transition", "spiral:1", "--binary", out}, "not a transition");
  expectInputError({"render", "--preset", kA, "--t", "0.5", "--binary", out}, "--to");
  expectInputError({"render", "--preset", kA, "--to", kB, "--binary", out}, "--t");
  expectInputError({"render", "--preset", kA, "--to", "nope/none", "--t", "0.5", "--binary", out}, "--to");
  expectInputError({"morph", "--preset", kA, "--to", kB, "--frames", "1", "--out", (d / "m").string()}, "--frames");
  expectInputError({"structure", "render", "--preset", kA, "--to", kB, "--transition", "linear:1,1,1,1", "--out",
                    (d / "s").string()},
                   "width 0");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(d / "m"));
  EXPECT_FALSE(fs::exists(d / "s"));
}

// `spt bench transition` on one small case: both clocks (device and CPU) for every case, and the
// ratios as the docs define them (against the dearer side's plain evaluation, and against A + B),
// recomputed here from the times it reports.
TEST(TransitionCli, BenchTransitionReportsDeviceAndCpuRatios) {
  const fs::path json = tempDir() / "bench.json";
  const std::string pair = std::string(kA) + ":" + kB;
  const auto r = runSpt({"bench", "transition", "--pairs", pair, "--sizes", "32", "--repeat", "1", "--json", json.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find(" dev "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" cpu "), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(bytes(json));
  EXPECT_EQ(j.at("benchmark").get<std::string>(), "transition");
  ASSERT_EQ(j.at("records").size(), 1u);
  const nlohmann::json& rec = j["records"][0];
  EXPECT_EQ(rec.at("pair").get<std::string>(), pair);
  EXPECT_EQ(rec.at("size").get<int>(), 32);
  for (const std::string x : {"", "_cpu"}) {
    const double a = rec.at("plain_a" + x + "_ms").get<double>(), b = rec.at("plain_b" + x + "_ms").get<double>();
    EXPECT_GT(a, 0.0) << x;
    EXPECT_GT(b, 0.0) << x;
    for (const std::string c : {"half", "linear", "narrow"}) {
      const double ms = rec.at("transition_" + c + x + "_ms").get<double>();
      EXPECT_GT(ms, 0.0) << c << x;
      EXPECT_DOUBLE_EQ(rec.at("ratio_" + c + "_to_one" + x).get<double>(), ms / std::max(a, b)) << c << x;
    }
    EXPECT_DOUBLE_EQ(rec.at("ratio_half_to_sum" + x).get<double>(),
                     rec["transition_half" + x + "_ms"].get<double>() / (a + b)) << x;
  }
  expectInputError({"bench", "transition", "--pairs", kA, "--sizes", "32"}, "--pairs");
  expectInputError({"bench", "transition", "--pairs", pair, "--sizes", "8"}, "--sizes");
}
