// Synthesis quality on the asphalt and cells exemplars as issue 5 measures it (`spt bench synth
// --quality`): each exemplar with its own structure and PPTBF parameter file, the target being the
// procedural guidance (thresholded PPTBF of the same window) at the product's default scale
// (400 / exemplar width), χ = 1, ε = 0.02, at 1024² — and also at a far, negative window, so the
// defaults are not tuned to one window. Asserts the targets: adherence ≥ 0.95, patch energy
// ratio ≤ the peer's (Embark texture-synthesis guided: asphalt 0.62, cells 0.50), largest verbatim
// region ≤ 1 %, colour EMD ≤ 0.03; and issue 13's: no coordinate pinned to the exemplar's border
// (border share ≤ 0.2 %) and no streaks (duplicate share ≤ 0.1 %), also on the three CC0 photos
// with structures made as `spt structure make` makes them, filled into published presets.
// SPT_SYNTH_SIZE=N another size, SPT_SYNTH_PARAMS="key=value,..." other synthesis parameters
// (passes=1:2:6:4 a pass schedule),
// SPT_SYNTH_DUMP=dir writes the albedo and coordinate images, SPT_SYNTH_NO_VALIDATION=1 times
// without the validation layer.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/io/image_io.h"
#include "engine/io/presets.h"
#include "engine/pptbf/params.h"
#include "engine/structure/structure_make.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"
#include "engine/synthesis/procedural_guidance.h"
#include "engine/synthesis/quality.h"
#include "engine/synthesis/synthesizer.h"
#include "engine/vk/context.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::synthesis;

namespace {

const std::string kData = SPT_TEST_DATA_DIR;

structure::Binary loadBinary(const std::string& path) {
  io::Image im = io::readImage(path);
  structure::Binary b(im.width, im.height);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) b(x, y) = im.at(x, im.height - 1 - y, 0) > 0.5f ? 1 : 0;
  return b;
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void dump(const std::string& dir, const std::string& name, const SynthesisResult& r, int exH) {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  const int w = r.window.w, h = r.window.h;
  io::Image a{w, h, 3, std::vector<float>(size_t(w) * h * 3)}, c{w, h, 3, std::vector<float>(size_t(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t src = size_t(h - 1 - y) * w + x;  // file order: top row first
      const glm::ivec2 f = fileCoordinate(r.coords[src], exH);
      for (int k = 0; k < 3; ++k) a.at(x, y, k) = r.maps[0][src][k];
      c.at(x, y, 0) = float(f.x);
      c.at(x, y, 1) = float(f.y);
      c.at(x, y, 2) = 0.0f;
    }
  io::writeImage(dir + "/" + name + "_albedo.png", a, io::PixelType::U8);
  io::writeImage(dir + "/" + name + "_coords.exr", c, io::PixelType::F32);
}

// A test case: an exemplar, its structure (the file beside it, or made from the photo) and the
// PPTBF target (its parameter file, or a preset with a scale and threshold).
struct Case {
  std::string name;
  glm::ivec2 origin;
  double maxEnergy = 0;          // patch-energy ratio bound (the guided peer's); 0: only border and duplicates
  double minAdherence = 0.95;
  structure::ForegroundClass madeForeground = structure::ForegroundClass::Bright;  // cc0: the structure
  std::string preset;            // cc0: the target
  double scale = 0, threshold = -1;
  int size = 1024;
};

void runCase(const Case& c) {
  const std::string& name = c.name;
  const glm::ivec2 origin = c.origin;
  // SPT_SYNTH_NO_VALIDATION=1: a context without the validation layer, for honest timings.
  static std::unique_ptr<vk::Context> plain;
  if (std::getenv("SPT_SYNTH_NO_VALIDATION") && !plain) {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = false;
    plain = std::make_unique<vk::Context>(o);
  }
  vk::Context& ctx = plain ? *plain : test::gpu();
  const char* sizeEnv = std::getenv("SPT_SYNTH_SIZE");
  const int size = sizeEnv ? std::atoi(sizeEnv) : c.size;
  const char* dumpEnv = std::getenv("SPT_SYNTH_DUMP");
  auto t0 = std::chrono::steady_clock::now();
  ExemplarInput in;
  const bool photo = !c.preset.empty();
  const std::string exemplarFile = photo ? kData + "/exemplars/cc0/" + name + ".png" : kData + "/exemplars/" + name + "/exemplar.png";
  in.maps.push_back({name + ".png", io::readImage(exemplarFile)});
  const CodeParams code{};  // the product's distance code (spt synth's recipe default)
  structure::Binary exemplarStructure;
  if (photo) {  // as `spt structure make --foreground bright|dark --clean 1`
    const io::Image& im = in.maps[0].image;
    structure::MakeOptions mo;
    mo.foreground = c.madeForeground;
    mo.cleanRadius = 1;
    exemplarStructure = structure::makeStructure(structure::luminance(im.pixels.data(), im.width, im.height, im.channels, true), mo).structure;
  } else {
    exemplarStructure = loadBinary(kData + "/exemplars/" + name + "/structure.png");
  }
  in.guidance = exemplarGuidanceFromBinary(exemplarStructure, code);
  in.guidanceName = name + " structure";
  if (const char* e = std::getenv("SPT_SYNTH_ANALYSIS")) {  // "k,checks"
    in.kCoherence = std::atoi(e);
    if (const char* c = std::strchr(e, ',')) in.kCoherenceChecks = std::atoi(c + 1);
  }
  auto ex = analyzeExemplar(in);
  const double tAnalysis = seconds(t0);
  const pptbf::Params pp = photo ? pptbf::parseParams(io::findPreset(c.preset)->text, c.preset)
                                 : pptbf::loadParams(kData + "/exemplars/" + name + "/pptbf_params.txt");
  ProceduralGuidanceSettings gs;
  gs.scale = quantizeScale(c.scale > 0 ? c.scale : 400.0 / ex->width);  // spt synth's default scale
  gs.foregroundFraction = c.threshold >= 0 ? c.threshold : pp.threshold;
  gs.epsilon = 0.02;
  gs.chi = 1.0f;
  gs.code = code;
  ProceduralGuidance guide(ctx, pp, gs);
  Params params;
  if (const char* e = std::getenv("SPT_SYNTH_PARAMS")) {  // "key=value,key=value"
    std::string all = e;
    size_t pos = 0;
    while (pos < all.size()) {
      size_t end = all.find(',', pos);
      if (end == std::string::npos) end = all.size();
      const std::string kv = all.substr(pos, end - pos);
      const size_t eq = kv.find('=');
      const std::string k = kv.substr(0, eq);
      const double v = std::atof(kv.substr(eq + 1).c_str());
      if (k == "seed") params.seed = uint32_t(v);
      else if (k == "initCandidates") params.initCandidates = int(v);
      else if (k == "passesCoarse") params.setCoarsePasses(int(v));
      else if (k == "passesFinest") params.passSchedule[0] = int(v);
      else if (k == "passes") {  // passes=1:2:6:4
        params.passSchedule.clear();
        for (size_t i = eq + 1; i < kv.size();) {
          size_t j = kv.find(':', i);
          if (j == std::string::npos) j = kv.size();
          params.passSchedule.push_back(std::atoi(kv.substr(i, j - i).c_str()));
          i = j + 1;
        }
      }
      else if (k == "jitter") params.jitter = float(v);
      else if (k == "jitterFinest") params.jitterFinest = float(v);
      else if (k == "randomSamples") params.randomSamples = int(v);
      else if (k == "randomRadius") params.randomRadius = int(v);
      else if (k == "guidanceWeight") params.guidanceWeight = float(v);
      else if (k == "labelWeight") params.labelWeight = float(v);
      else if (k == "randomPenalty") params.randomPenalty = float(v);
      else if (k == "kCoherence") params.kCoherence = int(v);
      else if (k == "kCoherencePenalty") params.kCoherencePenalty = float(v);
      else if (k == "guidanceWeightFinest") params.guidanceWeightFinest = float(v);
      else if (k == "coherencePenalty") params.coherencePenalty = float(v);
      else if (k == "signWeight") params.signWeight = float(v);
      else if (k == "signWeightFinest") params.signWeightFinest = float(v);
      else ADD_FAILURE() << "unknown parameter " << k;
      pos = end + 1;
    }
  }
  Synthesizer syn(ctx, ex, params);
  const Rect window{origin.x, origin.y, size, size};
  t0 = std::chrono::steady_clock::now();
  const auto r = syn.synthesize(window, guide);
  const double tFirst = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  const auto r2 = syn.synthesize(window, guide);
  const double tSecond = seconds(t0);
  EXPECT_EQ(r.coords, r2.coords);
  std::printf("[speed] %s: analysis %.2f s inside (k-coherence %.2f s)\n", name.c_str(), ex->seconds,
              ex->kCoherenceSeconds);
  std::printf("[speed] %s on %s: analysis %.2f s, synthesis %.2f s (first, with pipeline creation), %.2f s (second)\n",
              name.c_str(), ctx.deviceName().c_str(), tAnalysis, tFirst, tSecond);
  std::printf("[speed] device ms: guidance %.0f", syn.lastTimings().empty() ? 0.0 : syn.lastTimings()[0]);
  for (size_t i = 1; i < syn.lastTimings().size(); ++i) std::printf(" | %.0f", syn.lastTimings()[i]);
  std::printf("\n");
  if (std::getenv("SPT_SYNTH_NO_QUALITY")) return;
  const auto tg = guide.readWindow(planLevels(window, params, syn.levels())[0].rect, window);
  const auto q = measureQuality(r.coords, r.maps[0], size, size, tg, *ex);
  std::printf("[quality] %s %dx%d at (%d, %d) from %dx%d (%d levels): adherence %.4f  patch energy ratio %.3f (%.4f / %.4f)  "
              "largest verbatim %.4f%%  colour EMD %.4f  border %.3f%%  duplicates %.3f%%\n",
              name.c_str(), size, size, origin.x, origin.y, ex->width, ex->height, ex->levels, q.structureAdherence,
              q.patchEnergyRatio, q.patchEnergy, q.exemplarPatchEnergy, 100.0 * q.largestVerbatim, q.colourEmd,
              100.0 * q.borderShare, 100.0 * q.duplicateShare);
  if (dumpEnv) dump(dumpEnv, name, r, ex->height);
  EXPECT_LE(q.borderShare, 0.002);
  EXPECT_LE(q.duplicateShare, 0.001);
  if (c.maxEnergy > 0) {  // the cases with a measured peer: the quality targets too
    EXPECT_GE(q.structureAdherence, c.minAdherence);
    EXPECT_LE(q.largestVerbatim, 0.01);
    EXPECT_LE(q.colourEmd, 0.03);
    EXPECT_LE(q.patchEnergyRatio, c.maxEnergy);
  }
  test::expectNoValidationErrors();
}

}  // namespace

// The bench's window (origin 0, 0) and a far, negative one.
// Energy bounds: the guided peer's on the same inputs (texture-synthesis 0.8.3, scored by
// `spt bench synth --score-coords`: asphalt 0.528, cells 0.472), and issue 13 item 4's: cells
// adherence ≥ 0.97 with an energy no worse than before it (cells 0.44–0.46, asphalt 0.51 at the
// bench's window; 0.433 and 0.520 at the far one, so there the peer's bound stays for asphalt).
TEST(SynthesisQuality, Asphalt) { runCase({"asphalt", {0, 0}, 0.51}); }
TEST(SynthesisQuality, AsphaltFarWindow) { runCase({"asphalt", {-12345, 67890}, 0.528}); }
TEST(SynthesisQuality, Cells) { runCase({"cells", {0, 0}, 0.45, 0.97}); }
TEST(SynthesisQuality, CellsFarWindow) { runCase({"cells", {-12345, 67890}, 0.45, 0.97}); }
// The CC0 photos, as a user brings them (512², structure by `spt structure make`): gravel as the
// demo makes it (bright stones into pebbles), brick with the bricks as foreground, grass blades.
const Case kGravel{"gravel", {0, 0}, 0, 0, structure::ForegroundClass::Bright, "piles/pebbles_seg_scrop", 3.0, 0.63, 512};
const Case kBrick{"brick", {0, 0}, 0, 0, structure::ForegroundClass::Dark, "tilings/TexturesCom_BrickRound0134_2_seamless_S_seg_scrop", 0, -1, 512};
const Case kGrass{"grass", {0, 0}, 0, 0, structure::ForegroundClass::Bright, "lines/TexturesCom_SoilMud0040_1_seamless_S_seg_scrop", 0, -1, 512};
Case far(Case c) {
  c.origin = {-12345, 67890};
  return c;
}
TEST(SynthesisQuality, Gravel) { runCase(kGravel); }
TEST(SynthesisQuality, GravelFarWindow) { runCase(far(kGravel)); }
TEST(SynthesisQuality, Brick) { runCase(kBrick); }
TEST(SynthesisQuality, BrickFarWindow) { runCase(far(kBrick)); }
TEST(SynthesisQuality, Grass) { runCase(kGrass); }
TEST(SynthesisQuality, GrassFarWindow) { runCase(far(kGrass)); }
