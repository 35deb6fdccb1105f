// `spt synth` end to end through the CLI (tests/support/run_cli.h): outputs exist and are
// well-formed, a recipe re-run reproduces identical files, a window alone (--origin) equals the
// same pixels of a larger synthesis, and every bad input gives one line, exit 2, nothing written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/io/image_io.h"
#include "support/temp_dir.h"
#include "support/run_cli.h"

namespace fs = std::filesystem;
using namespace spt;
using spt::test::runSpt;

namespace {

const std::string kData = std::string(SPT_TEST_DATA_DIR) + "/exemplars/";

fs::path tempDir() { return spt::test::freshTempDir("spt-synth-cli-test"); }

std::vector<std::string> baseArgs(const std::string& size, const fs::path& out) {
  return {"-q", "synth", "--exemplar", kData + "asphalt/exemplar.png", "--structure", kData + "asphalt/structure.png",
          "--params", kData + "asphalt/pptbf_params.txt", "--size", size, "--out", out.string()};
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The big run, shared by the tests (96x80 at origin 0,0).
const fs::path& bigRun() {
  static fs::path out = [] {
    fs::path o = tempDir() / "big";
    const auto r = runSpt(baseArgs("96x80", o));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return o;
  }();
  return out;
}

}  // namespace

TEST(SynthCli, WritesWellFormedOutputs) {
  const fs::path& o = bigRun();
  for (const char* f : {"albedo.png", "coords.exr", "structure.png", "band.png", "recipe.json"})
    ASSERT_TRUE(fs::exists(o / f)) << f;
  const io::Image a = io::readImage(o / "albedo.png"), ex = io::readImage(kData + "asphalt/exemplar.png");
  EXPECT_EQ(a.width, 96);
  EXPECT_EQ(a.height, 80);
  EXPECT_EQ(a.channels, ex.channels);
  EXPECT_EQ(a.bitsPerChannel, 8);
  const io::Image c = io::readImage(o / "coords.exr");
  ASSERT_EQ(c.width, 96);
  ASSERT_EQ(c.height, 80);
  ASSERT_GE(c.channels, 2);
  // Every albedo pixel is the exemplar pixel its coordinate names (row 0 = top row of the file).
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 96; ++x) {
      const float cx = c.at(x, y, 0), cy = c.at(x, y, 1);
      ASSERT_EQ(cx, std::floor(cx));
      ASSERT_GE(cx, 0);
      ASSERT_LT(cx, ex.width);
      ASSERT_GE(cy, 0);
      ASSERT_LT(cy, ex.height);
      for (int k = 0; k < ex.channels; ++k) ASSERT_EQ(a.at(x, y, k), ex.at(int(cx), int(cy), k));
    }
  const io::Image s = io::readImage(o / "structure.png"), b = io::readImage(o / "band.png");
  int fg = 0, band = 0;
  for (float v : s.pixels) {
    ASSERT_TRUE(v == 0.0f || v == 1.0f);
    fg += v > 0;
  }
  for (float v : b.pixels) band += v > 0;
  EXPECT_GT(fg, 0);
  EXPECT_LT(fg, 96 * 80);
  EXPECT_GT(band, 0);
  const nlohmann::json r = nlohmann::json::parse(bytes(o / "recipe.json"));
  EXPECT_EQ(r["command"], "synth");
  EXPECT_EQ(r["scale"], 0.78125);  // 400 / 512
  EXPECT_EQ(r["size"][0], 96);
  EXPECT_FALSE(r["pptbf"]["text"].get<std::string>().empty());
  EXPECT_EQ(r["exemplar"]["fnv1a64"].get<std::string>().size(), 16u);
  EXPECT_FALSE(r["spt_version"].get<std::string>().empty());
}

TEST(SynthCli, RecipeReRunReproducesIdenticalFiles) {
  const fs::path& o = bigRun();
  const fs::path o2 = tempDir() / "again";
  const auto r = runSpt({"-q", "synth", "--recipe", (o / "recipe.json").string(), "--out", o2.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* f : {"albedo.png", "coords.exr", "structure.png", "band.png", "recipe.json"})
    EXPECT_EQ(bytes(o / f), bytes(o2 / f)) << f;
  // Only --out may accompany --recipe.
  const auto bad = runSpt({"-q", "synth", "--recipe", (o / "recipe.json").string(), "--size", "8x8", "--out",
                           (tempDir() / "x").string()});
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_FALSE(fs::exists(tempDir() / "x"));
}

TEST(SynthCli, RecipeSynthesisTermsAreRangeCheckedAndOptional) {
  const fs::path& o = bigRun();
  nlohmann::json r = nlohmann::json::parse(bytes(o / "recipe.json"));
  EXPECT_EQ(r["synthesis"]["coherence_penalty"], 8.0);
  EXPECT_EQ(r["synthesis"]["sign_weight"], 22.0);
  const fs::path edited = tempDir() / "edited.json";
  r["synthesis"]["sign_weight"] = 40.0;
  writeFile(edited, r.dump());
  const auto bad = runSpt({"-q", "synth", "--recipe", edited.string(), "--out", (tempDir() / "y").string()});
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("synthesis.sign_weight = 40.0 is outside [0.0, 32.0]"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(tempDir() / "y"));
  // A recipe from before the terms existed runs with them off: different coordinates, same size.
  r["synthesis"].erase("sign_weight");
  r["synthesis"].erase("coherence_penalty");
  writeFile(edited, r.dump());
  const fs::path old = tempDir() / "old";
  const auto ok = runSpt({"-q", "synth", "--recipe", edited.string(), "--out", old.string()});
  ASSERT_EQ(ok.exitCode, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(bytes(old / "recipe.json"))["synthesis"]["coherence_penalty"], 0.0);
  EXPECT_NE(bytes(o / "coords.exr"), bytes(old / "coords.exr"));
}

TEST(SynthCli, AWindowAloneEqualsTheSameWindowCutFromALargerSynthesis) {
  const fs::path& o = bigRun();
  const fs::path w = tempDir() / "window";
  std::vector<std::string> args = baseArgs("40x36", w);
  args.push_back("--origin");
  args.push_back("21,13");
  const auto r = runSpt(args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* f : {"albedo.png", "coords.exr", "structure.png"}) {
    const io::Image big = io::readImage(o / f), small = io::readImage(w / f);
    ASSERT_EQ(small.width, 40);
    // Window rows y ∈ [13, 49) of the plane; file row 0 is the top: big row (80 − 1 − y).
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 40; ++x)
        for (int k = 0; k < small.channels; ++k)
          ASSERT_EQ(small.at(x, y, k), big.at(x + 21, y + (80 - 13 - 36), k)) << f << " at " << x << "," << y;
  }
}

TEST(SynthCli, BadInputsGiveOneLineAndExitTwo) {
  const fs::path tmp = tempDir();
  {  // a 4x4 exemplar with a 4x4 structure
    io::Image tiny{4, 4, 3, std::vector<float>(48, 0.5f), 8};
    io::writeImage(tmp / "tiny.png", tiny, io::PixelType::U8);
    io::Image ts{4, 4, 1, std::vector<float>(16, 0.0f), 8};
    ts.pixels[5] = 1.0f;
    io::writeImage(tmp / "tiny_structure.png", ts, io::PixelType::U8);
  }
  std::ofstream(tmp / "a_file") << "x";
  struct Case {
    std::string what;
    std::vector<std::string> change;  // option value pairs replacing / adding to the base args
  };
  const std::vector<Case> cases = {
      {"mismatched map size", {"--map", "normal=" + kData + "cells/exemplar.png"}},
      {"map with a reserved name", {"--map", "coords=" + kData + "asphalt/exemplar.png"}},
      {"malformed map", {"--map", "normal"}},
      {"non-binary structure", {"--structure", kData + "asphalt/exemplar.png"}},
      {"structure of another size", {"--structure", kData + "cells/structure.png"}},
      {"exemplar smaller than the neighbourhood", {"--exemplar", (tmp / "tiny.png").string(), "--structure", (tmp / "tiny_structure.png").string()}},
      {"missing exemplar", {"--exemplar", (tmp / "nope.png").string()}},
      {"unknown preset", {"--params", "", "--preset", "cells/no_such_preset"}},
      {"out parent missing", {"--out", (tmp / "no/such/dir").string()}},
      {"out is a file", {"--out", (tmp / "a_file").string()}},
      {"zero size", {"--size", "0x5"}},
      {"absurd size", {"--size", "100000x100000"}},
      {"too many pixels", {"--size", "40000x40000"}},
      {"bad chi", {"--chi", "2"}},
      {"bad epsilon", {"--epsilon", "-0.1"}},
      {"fractional origin", {"--origin", "0.5,3"}},
      {"bad seed", {"--seed", "1.5"}},
      {"fractional coarse passes", {"--passes-coarse", "2.5"}},
      {"too many coarse passes", {"--passes-coarse", "17"}},
      {"too many passes at a level", {"--passes", "1,2,17"}},
      {"a pass list with a hole", {"--passes", "1,,2"}},
  };
  for (const Case& c : cases) {
    const fs::path out = tmp / ("bad_" + std::to_string(&c - cases.data()));
    std::vector<std::string> args = baseArgs("32x32", out);
    for (size_t i = 0; i + 1 < c.change.size(); i += 2) {
      auto it = std::find(args.begin(), args.end(), c.change[i]);
      if (c.change[i + 1].empty()) {  // remove the option
        if (it != args.end()) args.erase(it, it + 2);
      } else if (it != args.end() && c.change[i] != "--map") {
        *(it + 1) = c.change[i + 1];
      } else {
        args.push_back(c.change[i]);
        args.push_back(c.change[i + 1]);
      }
    }
    const auto r = runSpt(args);
    EXPECT_EQ(r.exitCode, 2) << c.what << ": " << r.err;
    EXPECT_EQ(spt::test::lineCount(r.err), 1) << c.what << ": " << r.err;
    if (c.what != "out is a file") {
      EXPECT_FALSE(fs::exists(out)) << c.what;
    }
  }
  // Nothing half-written: no temporary directories left beside the outputs.
  for (const auto& e : fs::directory_iterator(tmp)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

// Issue 13 item 2: the brick photo's default structure (its minority class, the mortar: 18 %)
// against a brick tiling whose foreground is the bricks (61 %) is named in one warning line that
// gives both shares and the fixes; the run still succeeds, and even then no output pixel takes
// its colour from within 1 pixel of the exemplar's edge.
TEST(SynthCli, AGrossForegroundMismatchIsNamedAndNoCoordinateIsPinnedToTheBorder) {
  const fs::path d = tempDir() / "mismatch";
  fs::create_directories(d);
  const std::string brick = kData + "cc0/brick.png", structure = (d / "brick_structure.png").string();
  const auto made = runSpt({"-q", "structure", "make", "--exemplar", brick, "--clean", "1", "--out", structure});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  const std::vector<std::string> synth{"-q", "synth", "--exemplar", brick, "--structure", structure, "--preset",
                                       "tilings/TexturesCom_BrickRound0134_2_seamless_S_seg_scrop", "--size", "96x96"};
  auto args = synth;
  args.insert(args.end(), {"--out", (d / "out").string()});
  const auto r = runSpt(args);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(spt::test::lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("18 % foreground"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is 61 %"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--foreground"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--threshold"), std::string::npos) << r.err;

  const io::Image ex = io::readImage(brick), c = io::readImage(d / "out" / "coords.exr");
  int nearBorder = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const int u = int(c.at(x, y, 0)), v = int(c.at(x, y, 1));
      ASSERT_TRUE(u >= 0 && v >= 0 && u < ex.width && v < ex.height) << u << "," << v;
      nearBorder += u <= 1 || v <= 1 || u >= ex.width - 2 || v >= ex.height - 2;
    }
  EXPECT_EQ(nearBorder, 0);

  // The matching structure (its other class as foreground) gives no warning.
  const std::string dark = (d / "brick_dark.png").string();
  ASSERT_EQ(runSpt({"-q", "structure", "make", "--exemplar", brick, "--foreground", "dark", "--clean", "1", "--out",
                    dark}).exitCode, 0);
  args = synth;
  args[5] = dark;
  args.insert(args.end(), {"--out", (d / "out_dark").string()});
  const auto ok = runSpt(args);
  ASSERT_EQ(ok.exitCode, 0) << ok.err;
  EXPECT_EQ(ok.err.find("warning"), std::string::npos) << ok.err;
}
