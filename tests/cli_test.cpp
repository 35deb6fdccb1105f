// The spt command line as a user meets it: help, presets, and bad input → one clear line on
// stderr, exit code 2, and no output file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <set>

#include "engine/io/image_io.h"
#include "support/temp_dir.h"
#include "support/run_cli.h"

using spt::test::lineCount;
using spt::test::runSpt;
using spt::test::expectInputError;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() { return spt::test::freshTempDir("spt-cli-test"); }

fs::path writeFile(const std::string& name, const std::string& content) {
  fs::path p = tempDir() / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}


const char* kValid =
    "0.892735\r\n5 1 55 0.359 0.850971 0.034 0.872 0.547 1 10 0 2 0 0.812 0.01 0 2 0 5 1 1 0.855 0.855 1 1 0.0844974 1 0\r\n";

}  // namespace

TEST(Cli, HelpListsSubcommands) {
  auto r = runSpt({"--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_NE(r.out.find("render"), std::string::npos);
  EXPECT_NE(r.out.find("presets"), std::string::npos);
  auto rr = runSpt({"render", "--help"});
  EXPECT_EQ(rr.exitCode, 0);
  EXPECT_NE(rr.out.find("--origin"), std::string::npos);
}

TEST(Cli, NoSubcommandIsAnError) {
  auto r = runSpt({});
  EXPECT_EQ(r.exitCode, 2);
}

TEST(Cli, PresetsListHasThe147PublishedFiles) {
  auto r = runSpt({"presets", "list"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(lineCount(r.out), 147);
  EXPECT_NE(r.out.find("cells/stones_seg_scrop\n"), std::string::npos);
  auto c = runSpt({"presets", "list", "--class", "dots"});
  ASSERT_EQ(c.exitCode, 0);
  EXPECT_GT(lineCount(c.out), 0);
  EXPECT_LT(lineCount(c.out), 147);
}

TEST(Cli, PresetsShowPrintsTheFileByteForByte) {
  auto r = runSpt({"presets", "show", "cells/stones_seg_scrop"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream in(std::string(SPT_SOURCE_DIR) + "/presets/cells/stones_seg_scrop_pptbf_params.txt",
                   std::ios::binary);
  std::string file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(r.out, file);
}

TEST(Cli, UnknownPresetSuggestsClosest) {
  expectInputError({"presets", "show", "cells/stone_seg_scrop"}, "cells/stones_seg_scrop");
  expectInputError({"render", "--preset", "nope", "--binary", (tempDir() / "x.png").string()}, "no such preset");
}

TEST(Cli, RenderRejectsBadInputWithoutWritingAnything) {
  const fs::path out = tempDir() / "never.png";
  const std::string o = out.string();
  const fs::path good = writeFile("good.txt", kValid);
  expectInputError({"render", "--binary", o}, "--params");
  expectInputError({"render", "--params", (tempDir() / "missing.txt").string(), "--binary", o}, "missing.txt");
  expectInputError({"render", "--params", tempDir().string(), "--binary", o}, "directory");
  expectInputError({"render", "--params", writeFile("empty.txt", "").string(), "--binary", o}, "empty.txt");
  expectInputError({"render", "--params", writeFile("short.txt", "0.5\n1 2 3\n").string(), "--binary", o}, "short.txt");
  expectInputError({"render", "--params", writeFile("nan.txt", "0.5\n5 1 55 nan 0.85 0.03 0.87 0.54 1 10 0 2 0 0.81 0.01 0 2 0 5 1 1 0.85 0.85 1 1 0.08 1 0\n").string(), "--binary", o}, "nan.txt");
  expectInputError({"render", "--params", writeFile("frac.txt", "0.5\n5 1 55 0.3 0.85 0.03 0.87 0.54 1.5 10 0 2 0 0.81 0.01 0 2 0 5 1 1 0.85 0.85 1 1 0.08 1 0\n").string(), "--binary", o}, "window shape");
  expectInputError({"render", "--params", good.string(), "--size", "100000x100000", "--binary", o}, "--size");
  expectInputError({"render", "--params", good.string(), "--size", "60000x60000", "--binary", o}, "GiB");
  expectInputError({"render", "--params", good.string(), "--size", "0x10", "--binary", o}, "--size");
  expectInputError({"render", "--params", good.string(), "--scale", "0", "--binary", o}, "--scale");
  expectInputError({"render", "--params", good.string(), "--scale", "-2", "--binary", o}, "--scale");
  expectInputError({"render", "--params", good.string(), "--origin", "1,inf", "--binary", o}, "--origin");
  expectInputError({"render", "--params", good.string(), "--threshold", "1.5", "--binary", o}, "--threshold");
  expectInputError({"render", "--params", good.string(), "--binary", (tempDir() / "no/such/dir/b.png").string()}, "does not exist");
  expectInputError({"render", "--params", good.string(), "--binary", good.string()}, "input");
  expectInputError({"render", "--params", good.string()}, "nothing to write");
  expectInputError({"render", "--params", good.string(), "--labels", o}, "--labels-count");
  EXPECT_FALSE(fs::exists(out));
  // The input was not touched.
  std::ifstream in(good, std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), kValid);
}

namespace {
spt::io::Image readOrFail(const fs::path& p) { return spt::io::readImage(p); }
}  // namespace

namespace {
std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}
}  // namespace

// Pipelines are made from SPIR-V specialized by SPIRV-Tools (engine/vk/spirv_specialize.h);
// SPT_SPIRV_OPT=0 gives the driver the embedded module and the specialization constants as
// before. Same field, binary and labels, byte for byte, at an odd window of a cellular preset
// (the cache-only, fix-up, cell and border shaders all run).
TEST(Cli, SpecializedSpirvRendersTheSameBytes) {
  const fs::path dir = tempDir() / "spirv-ab";
  fs::create_directories(dir);
  auto render = [&](const std::string& tag) {
    return runSpt({"-q", "render", "--preset", "cells/stones_seg_scrop", "--origin", "-37.25,211.5", "--scale",
                   "1.3", "--size", "96x64", "--field", (dir / (tag + ".exr")).string(), "--binary",
                   (dir / (tag + ".png")).string(), "--labels", (dir / (tag + "-l.png")).string(),
                   "--labels-count", "16"});
  };
  auto a = render("specialized");
  ASSERT_EQ(a.exitCode, 0) << a.err;
  setenv("SPT_SPIRV_OPT", "0", 1);
  auto b = render("embedded");
  unsetenv("SPT_SPIRV_OPT");
  ASSERT_EQ(b.exitCode, 0) << b.err;
  for (const char* ext : {".exr", ".png", "-l.png"}) {
    const std::string x = fileBytes(dir / ("specialized" + std::string(ext)));
    EXPECT_FALSE(x.empty()) << ext;
    EXPECT_TRUE(x == fileBytes(dir / ("embedded" + std::string(ext)))) << ext << " differs";
  }
}

// spt render end to end: the reference window reproduces REF's binary, EXR fields are the raw
// floats, a window given with --origin equals the same pixels of a larger render, labels.
TEST(Cli, RenderWritesReferenceBinaryExrFieldAndSeamlessWindows) {
  const fs::path dir = tempDir() / "render";
  fs::create_directories(dir);
  auto r = runSpt({"-q", "render", "--preset", "cells/stones_seg_scrop", "--binary", (dir / "b.png").string(),
                   "--field", (dir / "f.exr").string(), "--labels", (dir / "l.png").string(),
                   "--labels-count", "4"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const spt::io::Image b = readOrFail(dir / "b.png");
  const spt::io::Image ref =
      readOrFail(fs::path(SPT_TEST_DATA_DIR) / "reference/cells/stones_seg_scrop_pptbf_binary.png");
  ASSERT_EQ(b.width, 400);
  ASSERT_EQ(b.height, 400);
  size_t equal = 0;
  for (size_t k = 0; k < b.pixels.size(); ++k) equal += b.pixels[k] == ref.pixels[k * ref.channels / b.channels];
  EXPECT_GE(double(equal) / b.pixels.size(), 0.999);
  const spt::io::Image f = readOrFail(dir / "f.exr");
  EXPECT_EQ(f.channels, 1);
  EXPECT_EQ(f.bitsPerChannel, 32);
  const spt::io::Image l = readOrFail(dir / "l.png");
  std::set<float> labelValues(l.pixels.begin(), l.pixels.end());
  EXPECT_EQ(labelValues.size(), 4u) << "4 labels, stored as k*255/3";

  // A window alone (origin 100,50, 64x48, file rows top first) = the same pixels of the big render.
  auto w = runSpt({"-q", "render", "--preset", "cells/stones_seg_scrop", "--origin", "100,50", "--size", "64x48",
                   "--field", (dir / "w.exr").string()});
  ASSERT_EQ(w.exitCode, 0) << w.err;
  const spt::io::Image win = readOrFail(dir / "w.exr");
  for (int r0 = 0; r0 < 48; ++r0)
    for (int c = 0; c < 64; ++c) {
      // window row r0 (from the top) is world y = 50 + 47 − r0; the big render's row is 399 − y.
      const int bigRow = 399 - (50 + 47 - r0), bigCol = 100 + c;
      ASSERT_EQ(win.at(c, r0), f.at(bigCol, bigRow)) << c << "," << r0;
    }
}
