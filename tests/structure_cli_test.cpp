// `spt structure render | analyze | make` (and `spt bench structure`) as a user meets them:
// outputs exist and are well-formed, windows are seamless through the CLI, and bad input (images
// of the wrong kind, missing files, bad options) gives one clear line, exit 2 and no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/io/image_io.h"
#include "engine/structure/edt_reference.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/structure_make.h"
#include "support/temp_dir.h"
#include "support/run_cli.h"

using spt::test::lineCount;
using spt::test::runSpt;
using spt::test::expectInputError;
namespace fs = std::filesystem;
using namespace spt;

namespace {

fs::path tempDir() { return spt::test::freshTempDir("spt-structure-cli-test"); }

fs::path data(const std::string& rel) { return fs::path(SPT_TEST_DATA_DIR) / rel; }

fs::path writeFile(const std::string& name, const std::string& content) {
  fs::path p = tempDir() / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}


const std::vector<std::string> kMaps = {"binary.png", "distance.exr", "distance.png",
                                        "labels.png", "guidance.png", "chi.png"};

struct Maps {
  io::Image binary, distance, distancePng, labels, guidance, chi;
};

Maps readMaps(const fs::path& dir, int W, int H) {
  Maps m;
  m.binary = io::readImage(dir / "binary.png");
  m.distance = io::readImage(dir / "distance.exr");
  m.distancePng = io::readImage(dir / "distance.png");
  m.labels = io::readImage(dir / "labels.png");
  m.guidance = io::readImage(dir / "guidance.png");
  m.chi = io::readImage(dir / "chi.png");
  for (const io::Image* img : {&m.binary, &m.distance, &m.distancePng, &m.labels, &m.guidance, &m.chi}) {
    EXPECT_EQ(img->width, W);
    EXPECT_EQ(img->height, H);
  }
  EXPECT_EQ(m.binary.channels, 1);
  EXPECT_EQ(m.binary.bitsPerChannel, 8);
  EXPECT_EQ(m.distance.channels, 1);
  EXPECT_EQ(m.distance.bitsPerChannel, 32);
  EXPECT_EQ(m.distancePng.channels, 1);
  EXPECT_EQ(m.labels.channels, 3);
  EXPECT_EQ(m.guidance.channels, 3);
  EXPECT_EQ(m.chi.channels, 1);
  return m;
}

// The invariants every set of maps satisfies (file row order; same for both sides).
void checkConsistent(const Maps& m, float clamp, const std::set<int>& chiBytes) {
  const std::size_t n = std::size_t(m.binary.width) * m.binary.height;
  std::size_t fg = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const float b = m.binary.pixels[k], d = m.distance.pixels[k];
    ASSERT_TRUE(b == 0.0f || b == 1.0f) << k;
    ASSERT_EQ(b == 1.0f, d > 0.0f) << k;  // positive inside the foreground
    ASSERT_GE(std::fabs(d), 1.0f) << k;
    ASSERT_LE(std::fabs(d), clamp) << k;
    const bool black = m.labels.pixels[3 * k] == 0 && m.labels.pixels[3 * k + 1] == 0 && m.labels.pixels[3 * k + 2] == 0;
    if (b == 0.0f) {
      ASSERT_TRUE(black) << k;  // background: label 0
      ASSERT_EQ(m.guidance.pixels[3 * k + 2], 0.0f) << k;
    }
    // guidance: R > 100/255 inside, G > 100/255 outside.
    ASSERT_EQ(m.guidance.pixels[3 * k] > 100.5f / 255.0f, b == 1.0f) << k;
    ASSERT_EQ(m.guidance.pixels[3 * k + 1] > 100.5f / 255.0f, b == 0.0f) << k;
    ASSERT_EQ(chiBytes.count(int(std::lround(m.chi.pixels[k] * 255.0f))), 1u) << k << " " << m.chi.pixels[k];
    fg += b == 1.0f;
  }
  EXPECT_GT(fg, 0u);
  EXPECT_LT(fg, n);
}

std::set<uint32_t> colours(const io::Image& rgb) {
  std::set<uint32_t> out;
  for (std::size_t k = 0; k < std::size_t(rgb.width) * rgb.height; ++k) {
    uint32_t c = 0;
    for (int ch = 0; ch < 3; ++ch) c = c << 8 | uint32_t(std::lround(rgb.pixels[3 * k + ch] * 255.0f));
    if (c) out.insert(c);
  }
  return out;
}

// ---- images of the wrong kind --------------------------------------------------------------------

uint32_t crc32(const unsigned char* p, std::size_t n, uint32_t c = 0xFFFFFFFFu) {
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c;
}

// A PNG whose header claims w×h pixels (no pixel data: readers must refuse it from the header).
fs::path hugePng(const std::string& name, uint32_t w, uint32_t h) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  auto be32 = [](std::string& o, uint32_t v) {
    for (int k = 3; k >= 0; --k) o.push_back(char((v >> (8 * k)) & 0xFF));
  };
  std::string chunk = "IHDR";
  be32(chunk, w);
  be32(chunk, h);
  chunk += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit grey
  be32(s, 13);
  s += chunk;
  be32(s, crc32(reinterpret_cast<const unsigned char*>(chunk.data()), chunk.size()) ^ 0xFFFFFFFFu);
  // One IDAT chunk (an empty zlib stream: readers stop at the first IDAT to report the size).
  const std::string idat = std::string("IDAT\x78\x9c\x03\x00\x00\x00\x00\x01", 12);
  be32(s, 8);
  s += idat;
  be32(s, crc32(reinterpret_cast<const unsigned char*>(idat.data()), idat.size()) ^ 0xFFFFFFFFu);
  s += std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  return writeFile(name, s);
}

fs::path writeImage(const std::string& name, int w, int h, int c, io::PixelType type,
                    const std::function<float(int x, int y, int ch)>& f) {
  io::Image img;
  img.width = w, img.height = h, img.channels = c;
  img.pixels.resize(std::size_t(w) * h * c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < c; ++ch) img.at(x, y, ch) = f(x, y, ch);
  const fs::path p = tempDir() / name;
  io::writeImage(p, img, type);
  return p;
}

float disc(int x, int y) { return (x - 20) * (x - 20) + (y - 20) * (y - 20) < 100 ? 1.0f : 0.0f; }

}  // namespace

TEST(StructureCli, HelpListsTheSubcommands) {
  auto r = runSpt({"structure", "--help"});
  EXPECT_EQ(r.exitCode, 0);
  for (const char* s : {"render", "analyze", "make"}) EXPECT_NE(r.out.find(s), std::string::npos) << s;
  auto rr = runSpt({"structure", "render", "--help"});
  EXPECT_EQ(rr.exitCode, 0);
  for (const char* s : {"--params", "--preset", "--size", "--origin", "--scale", "--labels-count", "--chi",
                        "--epsilon", "--out", "distance.exr", "chi.png"})
    EXPECT_NE(rr.out.find(s), std::string::npos) << s;
  EXPECT_EQ(runSpt({"structure"}).exitCode, 2);
}

TEST(StructureCli, RenderWritesTheSixMaps) {
  const fs::path out = tempDir() / "render";  // created by spt (its parent exists)
  auto r = runSpt({"structure", "render", "--preset", "cells/stones_seg_scrop", "--size", "96x64", "--origin",
                   "30,-10", "--labels-count", "3", "--chi", "0.5", "--epsilon", "0.1", "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const std::string& f : kMaps) EXPECT_TRUE(fs::exists(out / f)) << f;
  const Maps m = readMaps(out, 96, 64);
  checkConsistent(m, 32.0f, {0, 128});
  EXPECT_LE(colours(m.labels).size(), 3u);
  EXPECT_GE(colours(m.labels).size(), 1u);
  std::size_t band = 0;
  for (float v : m.chi.pixels) band += v == 0.0f;
  EXPECT_GT(band, 0u);
  // No temporary files left behind.
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.is_regular_file(), (void)e;
  EXPECT_EQ(files, kMaps.size());
}

TEST(StructureCli, RenderWindowsAreSeamless) {
  // A window alone equals the same window cut from a larger one (distance, labels, guidance, χ).
  const fs::path big = tempDir() / "big", small = tempDir() / "small";
  auto a = runSpt({"structure", "render", "--params", data("exemplars/cells/pptbf_params.txt").string(), "--size",
                   "120x90", "--origin", "1000,200", "--out", big.string()});
  ASSERT_EQ(a.exitCode, 0) << a.err;
  auto b = runSpt({"structure", "render", "--params", data("exemplars/cells/pptbf_params.txt").string(), "--size",
                   "50x40", "--origin", "1037,229", "--out", small.string()});
  ASSERT_EQ(b.exitCode, 0) << b.err;
  const Maps mb = readMaps(big, 120, 90), ms = readMaps(small, 50, 40);
  checkConsistent(mb, 32.0f, {0, 255});
  // File rows are top first: small pixel (x, y) = big pixel (x + 37, y + (90 − 40 − 29)).
  const int dx = 37, dy = 90 - 40 - 29;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 50; ++x) {
      ASSERT_EQ(ms.distance.at(x, y), mb.distance.at(x + dx, y + dy)) << x << "," << y;
      ASSERT_EQ(ms.binary.at(x, y), mb.binary.at(x + dx, y + dy));
      ASSERT_EQ(ms.chi.at(x, y), mb.chi.at(x + dx, y + dy));
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(ms.labels.at(x, y, c), mb.labels.at(x + dx, y + dy, c));
        ASSERT_EQ(ms.guidance.at(x, y, c), mb.guidance.at(x + dx, y + dy, c));
      }
    }
}

TEST(StructureCli, AnalyzeWritesTheSameMapsForAnExemplar) {
  for (const char* name : {"cells", "asphalt"}) {
    const fs::path in = data(std::string("exemplars/") + name + "/structure.png");
    const fs::path out = tempDir() / (std::string("analyze-") + name);
    auto r = runSpt({"structure", "analyze", "--structure", in.string(), "--out", out.string(), "--cache",
                     (tempDir() / "cache").string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const structure::Binary s = structure::readStructure(in);
    const Maps m = readMaps(out, s.width, s.height);
    checkConsistent(m, 32.0f, {255});
    // distance.exr is the exact EDT of the majority-filtered structure (file rows top first).
    const structure::Grid<float> exact = structure::signedDistance(structure::majority3x3(s), 32.0f);
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) ASSERT_EQ(m.distance.at(x, y), exact(x, s.height - 1 - y)) << x << "," << y;
    EXPECT_GT(colours(m.labels).size(), 3u);
    // Second run: from the disk cache, same bytes.
    const fs::path again = tempDir() / (std::string("analyze2-") + name);
    auto r2 = runSpt({"structure", "analyze", "--structure", in.string(), "--out", again.string(), "--cache",
                      (tempDir() / "cache").string()});
    ASSERT_EQ(r2.exitCode, 0) << r2.err;
    EXPECT_NE(r2.err.find("cache"), std::string::npos) << r2.err;
    EXPECT_EQ(io::readImage(again / "distance.exr").pixels, m.distance.pixels);
    EXPECT_EQ(io::readImage(again / "labels.png").pixels, m.labels.pixels);
  }
}

TEST(StructureCli, MakeFromGravelThenAnalyze) {
  const fs::path photo = data("exemplars/cc0/gravel.png");
  for (const char* method : {"otsu", "kmeans"}) {
    const fs::path out = tempDir() / (std::string("gravel-") + method + ".png");
    auto r = runSpt({"structure", "make", "--exemplar", photo.string(), "--out", out.string(), "--method", method,
                     "--clean", "2"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const io::Image img = io::readImage(out);
    EXPECT_EQ(img.width, 512);
    EXPECT_EQ(img.height, 512);
    EXPECT_EQ(img.channels, 1);
    std::size_t white = 0;
    for (float v : img.pixels) {
      ASSERT_TRUE(v == 0.0f || v == 1.0f);
      white += v == 1.0f;
    }
    const double fraction = double(white) / double(img.pixels.size());
    std::printf("gravel, %s, clean 2: %.1f %% foreground\n", method, 100.0 * fraction);
    EXPECT_GT(fraction, 0.05);
    EXPECT_LE(fraction, 0.5);  // the minority class
    // Same result as the library call.
    structure::MakeOptions o;
    o.method = std::string(method) == "otsu" ? structure::ThresholdMethod::Otsu : structure::ThresholdMethod::KMeans;
    o.cleanRadius = 2;
    const structure::MadeStructure made = structure::makeStructure(structure::readLuminance(photo), o);
    EXPECT_EQ(structure::readStructure(out).data, made.structure.data);
    // The made structure is a valid input of analyze.
    auto a = runSpt({"structure", "analyze", "--structure", out.string(), "--out",
                     (tempDir() / (std::string("gravel-maps-") + method)).string()});
    EXPECT_EQ(a.exitCode, 0) << a.err;
  }
}

TEST(StructureCli, BadInputOneLineExitTwoNothingWritten) {
  const fs::path out = tempDir() / "never";
  const std::string o = out.string();
  const fs::path outPng = tempDir() / "never.png";
  const std::string op = outPng.string();
  const std::string cells = data("exemplars/cells/structure.png").string();
  const std::string gravel = data("exemplars/cc0/gravel.png").string();

  // Images of the wrong kind, for analyze.
  const fs::path sixteen = writeImage("sixteen.png", 40, 40, 1, io::PixelType::U16,
                                      [](int x, int y, int) { return disc(x, y); });
  const fs::path alphaOnly = writeImage("alpha.png", 40, 40, 4, io::PixelType::U8,
                                        [](int x, int y, int c) { return c == 3 ? disc(x, y) : 1.0f; });
  const fs::path tiny = writeImage("tiny.png", 1, 1, 1, io::PixelType::U8, [](int, int, int) { return 1.0f; });
  const fs::path black = writeImage("black.png", 40, 40, 3, io::PixelType::U8, [](int, int, int) { return 0.0f; });
  const fs::path huge = hugePng("huge.png", 100000, 100000);
  const fs::path text = writeFile("text.png", "this is not an image\n");
  // A valid PNG cut in the middle of its pixel data: libpng itself would print a second line.
  const fs::path whole = writeImage("whole.png", 64, 64, 3, io::PixelType::U8,
                                    [](int x, int y, int c) { return float((x * 7 + y * 13 + c * 5) % 256) / 255.0f; });
  std::string bytes;
  {
    std::ifstream in(whole, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 400u);
  const fs::path cut = writeFile("cut.png", bytes.substr(0, bytes.size() / 2));
  expectInputError({"structure", "analyze", "--structure", gravel, "--out", o}, "not a binary structure");
  expectInputError({"structure", "analyze", "--structure", sixteen.string(), "--out", o}, "8-bit");
  expectInputError({"structure", "analyze", "--structure", alphaOnly.string(), "--out", o}, "alpha");
  expectInputError({"structure", "analyze", "--structure", tiny.string(), "--out", o}, "1x1");
  expectInputError({"structure", "analyze", "--structure", huge.string(), "--out", o}, "100000x100000");
  expectInputError({"structure", "analyze", "--structure", black.string(), "--out", o}, "no foreground");
  expectInputError({"structure", "analyze", "--structure", (tempDir() / "missing.png").string(), "--out", o},
                   "no such file");
  expectInputError({"structure", "analyze", "--structure", tempDir().string(), "--out", o}, "directory");
  expectInputError({"structure", "analyze", "--structure", text.string(), "--out", o}, "text.png");
  expectInputError({"structure", "analyze", "--structure", cut.string(), "--out", o}, "cut.png");
  expectInputError({"structure", "analyze", "--structure", cells, "--out", o, "--labels-count", "-1"},
                   "--labels-count");
  expectInputError({"structure", "analyze", "--structure", cells, "--out", o, "--clamp", "0"}, "--clamp");
  expectInputError({"structure", "analyze", "--structure", cells}, "--out");
  expectInputError({"structure", "analyze", "--structure", cells, "--out", (tempDir() / "no/such/dir").string()},
                   "does not exist");
  expectInputError({"structure", "analyze", "--structure", cells, "--out", cells}, "not a directory");
  // The input is never an output.
  const fs::path inside = tempDir() / "inside";
  fs::create_directories(inside);
  fs::copy_file(data("exemplars/cells/structure.png"), inside / "binary.png", fs::copy_options::overwrite_existing);
  expectInputError({"structure", "analyze", "--structure", (inside / "binary.png").string(), "--out", inside.string()},
                   "input");
  EXPECT_EQ(io::readImage(inside / "binary.png").pixels, io::readImage(cells).pixels);
  EXPECT_FALSE(fs::exists(inside / "distance.exr"));

  // make: photos of the wrong kind, bad options.
  const fs::path uniform = writeImage("uniform.png", 40, 40, 3, io::PixelType::U8, [](int, int, int) { return 0.4f; });
  expectInputError({"structure", "make", "--exemplar", tiny.string(), "--out", op}, "1x1");
  expectInputError({"structure", "make", "--exemplar", huge.string(), "--out", op}, "100000x100000");
  expectInputError({"structure", "make", "--exemplar", alphaOnly.string(), "--out", op}, "alpha");
  expectInputError({"structure", "make", "--exemplar", uniform.string(), "--out", op}, "uniform");
  expectInputError({"structure", "make", "--exemplar", (tempDir() / "missing.png").string(), "--out", op},
                   "no such file");
  expectInputError({"structure", "make", "--exemplar", gravel, "--out", op, "--method", "median"}, "--method");
  expectInputError({"structure", "make", "--exemplar", gravel, "--out", op, "--clean", "-1"}, "--clean");
  expectInputError({"structure", "make", "--exemplar", gravel, "--out", gravel}, "input");
  expectInputError({"structure", "make", "--exemplar", gravel, "--out", (tempDir() / "no/such/x.png").string()},
                   "does not exist");

  // render: bad parameters and options.
  const std::string params = data("exemplars/cells/pptbf_params.txt").string();
  expectInputError({"structure", "render", "--out", o}, "--params");
  expectInputError({"structure", "render", "--params", (tempDir() / "missing.txt").string(), "--out", o},
                   "missing.txt");
  expectInputError({"structure", "render", "--preset", "cells/nope", "--out", o}, "no such preset");
  expectInputError({"structure", "render", "--params", writeFile("short.txt", "0.5\n1 2 3\n").string(), "--out", o},
                   "short.txt");
  expectInputError({"structure", "render", "--params", params, "--size", "0x10", "--out", o}, "--size");
  expectInputError({"structure", "render", "--params", params, "--size", "40000x40000", "--out", o}, "--size");
  expectInputError({"structure", "render", "--params", params, "--scale", "0", "--out", o}, "--scale");
  expectInputError({"structure", "render", "--params", params, "--origin", "1,nan", "--out", o}, "--origin");
  expectInputError({"structure", "render", "--params", params, "--chi", "1.5", "--out", o}, "--chi");
  expectInputError({"structure", "render", "--params", params, "--epsilon", "-0.1", "--out", o}, "--epsilon");
  expectInputError({"structure", "render", "--params", params, "--labels-count", "0", "--out", o}, "--labels-count");
  expectInputError({"structure", "render", "--params", params, "--threshold", "2", "--out", o}, "--threshold");
  expectInputError({"structure", "render", "--params", params, "--clamp", "0", "--out", o}, "--clamp");
  expectInputError({"structure", "render", "--params", params}, "--out");
  expectInputError({"structure", "render", "--params", params, "--out", params}, "not a directory");

  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(outPng));
}

TEST(StructureCli, BenchStructureWritesJson) {
  const auto help = runSpt({"bench", "structure", "--help"});
  if (help.exitCode != 0 || help.out.find("--sizes") == std::string::npos)
    GTEST_SKIP() << "no 'spt bench structure' command in this build";
  const fs::path json = tempDir() / "bench.json";
  auto r = runSpt({"bench", "structure", "--sizes", "48,64", "--repeat", "1", "--json", json.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("jfa ms"), std::string::npos) << r.out;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);
  for (const auto& rec : j) {
    for (const char* key : {"pptbf_ms", "threshold_ms", "jfa_ms", "guidance_ms", "structure_ms", "ratio_to_pptbf"})
      EXPECT_TRUE(rec.contains(key)) << key;
    EXPECT_GT(rec["jfa_ms"].get<double>(), 0.0);
    EXPECT_EQ(rec["padded_size"].get<int>(), rec["size"].get<int>() + 2 * rec["padding"].get<int>());
    EXPECT_EQ(rec["padding"].get<int>(), 38);  // jfaPadding of the default JFA+4,2,1, clamp 32
  }
  expectInputError({"bench", "structure", "--sizes", "0"}, "--sizes");
}
