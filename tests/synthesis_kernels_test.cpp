// Synthesis engine: GPU == C++ reference (bit-exact coordinates), determinism, seamless windows
// (alone vs cut from a larger one, far and negative offsets), tiling, multi-map consistency,
// bad input.
#include <gtest/gtest.h>

#include <climits>
#include <set>

#include <cmath>
#include <string>

#include "engine/io/image_io.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"
#include "engine/synthesis/reference.h"
#include "engine/synthesis/synthesizer.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::synthesis;

namespace {

const std::string kData = SPT_TEST_DATA_DIR;

// A binary structure (bottom-up) from a file: channel 0 > 0.5 is foreground.
structure::Binary loadBinary(const std::string& path, int x0 = 0, int y0 = 0, int w = 0, int h = 0) {
  io::Image im = io::readImage(path);
  if (w == 0) { w = im.width; h = im.height; }
  structure::Binary b(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) b(x, y) = im.at(x0 + x, y0 + (h - 1 - y), 0) > 0.5f ? 1 : 0;
  return b;
}

io::Image crop(const io::Image& im, int x0, int y0, int w, int h) {
  io::Image out;
  out.width = w; out.height = h; out.channels = im.channels;
  out.pixels.resize(size_t(w) * h * im.channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < im.channels; ++c) out.at(x, y, c) = im.at(x0 + x, y0 + y, c);
  return out;
}

// A small exemplar (a 96×96 crop of the cells exemplar and its structure) shared by the tests.
struct Small {
  std::shared_ptr<const ExemplarAnalysis> ex;
  structure::Binary target;
};
const Small& small() {
  static Small s = [] {
    Small r;
    ExemplarInput in;
    in.maps.push_back({"cells/exemplar.png", crop(io::readImage(kData + "/exemplars/cells/exemplar.png"), 100, 140, 96, 96)});
    in.guidance = exemplarGuidanceFromBinary(loadBinary(kData + "/exemplars/cells/structure.png", 100, 140, 96, 96));
    in.kCoherence = 4;  // the k-coherence kernels are part of what the GPU == reference tests check
    r.ex = analyzeExemplar(in);
    r.target = loadBinary(kData + "/exemplars/cells/structure.png", 0, 0, 200, 160);
    return r;
  }();
  return s;
}

Params smallParams() {
  Params p;
  p.seed = 7;
  p.initCandidates = 24;
  p.kCoherence = 4;
  return p;
}

}  // namespace

TEST(SynthesisPlan, LevelRectanglesCoverTheDependencies) {
  // Each level's rectangles against the dependency cone propagated pixel by pixel: before a
  // sub-pass of class c, the pixels that must be right are those after it and the 5×5 of its
  // class-c pixels among them. The plan's work rectangles must be exactly those sets' bounds.
  auto bounds = [](const std::set<std::pair<int, int>>& px) {
    int x0 = INT_MAX, y0 = INT_MAX, x1 = INT_MIN, y1 = INT_MIN;
    for (const auto& [x, y] : px) x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
    return Rect{x0, y0, x1 - x0 + 1, y1 - y0 + 1};
  };
  for (const int passes : {1, 2, 3}) {
    Params p;
    p.passSchedule = {passes == 3 ? 2 : 1, passes, passes + 3, passes + 1};
    for (const Rect w : {Rect{-3001, 6999, 37, 21}, Rect{4, 5, 6, 7}}) {
      const auto plan = planLevels(w, p, 4);
      ASSERT_EQ(plan.size(), 4u);
      EXPECT_EQ(plan[0].core, w);
      for (int k = 0; k < 4; ++k) {
        const LevelPlan& L = plan[k];
        if (k > 0) {
          EXPECT_EQ(L.core, parentRect(plan[k - 1].rect)) << k;
        }
        ASSERT_EQ(L.work.size(), size_t(kSubPasses * L.passes));
        std::set<std::pair<int, int>> need;
        for (int y = L.core.y0; y < L.core.y1(); ++y)
          for (int x = L.core.x0; x < L.core.x1(); ++x) need.insert({x, y});
        for (int s = int(L.work.size()) - 1; s >= 0; --s) {
          EXPECT_EQ(L.work[size_t(s)], bounds(need)) << "level " << k << " sub-pass " << s;
          const auto c = kParityOrder[s % kSubPasses];
          std::set<std::pair<int, int>> before = need;
          for (const auto& [x, y] : need)
            if ((x & 1) == c.x && (y & 1) == c.y)
              for (int dy = -kSubPassRadius; dy <= kSubPassRadius; ++dy)
                for (int dx = -kSubPassRadius; dx <= kSubPassRadius; ++dx) before.insert({x + dx, y + dy});
          need = std::move(before);
        }
        const Rect cone = bounds(need);
        EXPECT_TRUE(L.rect.contains(cone)) << k;
        if (k + 1 < 4) {
          EXPECT_EQ(L.rect, cone) << k;  // the coarsest is widened to whole init blocks
        }
      }
      EXPECT_EQ(plan[3].rect.x0 % p.initBlock, 0);
      EXPECT_EQ(plan[3].rect.w % p.initBlock, 0);
    }
  }
  EXPECT_EQ(floorDiv(-1, 2), -1);
  EXPECT_EQ(floorDiv(-4, 2), -2);
  EXPECT_EQ(floorDiv(5, 2), 2);
}

TEST(SynthesisGpu, MatchesTheReferenceBitExactly) {
  vk::Context& ctx = test::gpu();
  const Small& s = small();
  const auto fn = tiledBinaryGuidance(s.target);
  HostGuidance guide(ctx, fn);
  for (const Rect w : {Rect{0, 0, 48, 40}, Rect{-37, 91, 33, 27}}) {
    Params p = smallParams();
    Synthesizer syn(ctx, s.ex, p);
    const auto gpu = syn.synthesize(w, guide, false);
    const auto ref = reference::synthesize(*s.ex, p, w, fn);
    ASSERT_EQ(gpu.coords.size(), ref.size());
    size_t diff = 0;
    for (size_t i = 0; i < ref.size(); ++i) diff += gpu.coords[i] != ref[i];
    EXPECT_EQ(diff, 0u) << "window " << w.x0 << "," << w.y0;
  }
  // Kernel subsets: initialization + jitter only; no guidance weight; several random samples;
  // fewer k-coherence candidates with another penalty and a guidance schedule; plain coherence.
  for (int variant = 0; variant < 4; ++variant) {
    Params p = smallParams();
    if (variant == 0) { p.passSchedule = {0}; p.jitterFinest = 0.3f; }
    else if (variant == 1) { p.guidanceWeight = 0.0f; p.randomSamples = 4; }
    else if (variant == 2) { p.kCoherence = 2; p.kCoherencePenalty = 1.25f; p.guidanceWeightFinest = 1.0f; p.passSchedule = {2, 1, 3}; }
    else { p.kCoherence = 0; p.guidanceWeightFinest = 0.0f; }
    Synthesizer syn(ctx, s.ex, p);
    const Rect w{5, -9, 30, 30};
    const auto gpu = syn.synthesize(w, guide, false);
    const auto ref = reference::synthesize(*s.ex, p, w, fn);
    EXPECT_EQ(gpu.coords, ref) << "variant " << variant;
  }
  test::expectNoValidationErrors();
}

TEST(SynthesisGpu, IsDeterministic) {
  vk::Context& ctx = test::gpu();
  const Small& s = small();
  HostGuidance guide(ctx, tiledBinaryGuidance(s.target));
  Synthesizer a(ctx, s.ex, smallParams()), b(ctx, s.ex, smallParams());
  const Rect w{-50, 20, 120, 90};
  const auto r1 = a.synthesize(w, guide), r2 = a.synthesize(w, guide), r3 = b.synthesize(w, guide);
  EXPECT_EQ(r1.coords, r2.coords);
  EXPECT_EQ(r1.coords, r3.coords);
  Params other = smallParams();
  other.seed = 8;
  Synthesizer c(ctx, s.ex, other);
  EXPECT_NE(c.synthesize(w, guide).coords, r1.coords) << "the seed must matter";
  test::expectNoValidationErrors();
}

TEST(SynthesisGpu, WindowAloneEqualsTheSameWindowCutFromALargerOne) {
  vk::Context& ctx = test::gpu();
  const Small& s = small();
  HostGuidance guide(ctx, tiledBinaryGuidance(s.target));
  Synthesizer syn(ctx, s.ex, smallParams());
  for (const auto& [X, Y] : {std::pair{0, 0}, {-77, -13}, {-3000, 7000}, {1000000, -1000000}}) {
    const Rect big{X, Y, 150, 110};
    const auto whole = syn.synthesize(big, guide, false);
    for (const Rect sub : {Rect{X + 1, Y + 3, 41, 37}, Rect{X + 73, Y + 50, 77, 60}, Rect{X + 99, Y, 1, 1}}) {
      const auto part = syn.synthesize(sub, guide, false);
      size_t diff = 0;
      for (int y = 0; y < sub.h; ++y)
        for (int x = 0; x < sub.w; ++x)
          diff += part.coords[size_t(y) * sub.w + x] !=
                  whole.coords[size_t(sub.y0 - Y + y) * big.w + (sub.x0 - X + x)];
      EXPECT_EQ(diff, 0u) << "window at " << sub.x0 << "," << sub.y0;
    }
  }
  test::expectNoValidationErrors();
}

TEST(SynthesisGpu, TilesAgreeWithOneWindow) {
  vk::Context& ctx = test::gpu();
  const Small& s = small();
  HostGuidance guide(ctx, tiledBinaryGuidance(s.target));
  Synthesizer syn(ctx, s.ex, smallParams());
  const Rect w{-64, 33, 130, 70};
  const auto whole = syn.synthesize(w, guide, false);
  size_t diff = 0, seen = 0;
  syn.synthesizeTiled(w, 48, guide, [&](const SynthesisResult& t) {
    for (int y = 0; y < t.window.h; ++y)
      for (int x = 0; x < t.window.w; ++x, ++seen)
        diff += t.coords[size_t(y) * t.window.w + x] !=
                whole.coords[size_t(t.window.y0 - w.y0 + y) * w.w + (t.window.x0 - w.x0 + x)];
  }, false);
  EXPECT_EQ(seen, size_t(w.area()));
  EXPECT_EQ(diff, 0u);
  test::expectNoValidationErrors();
}

TEST(SynthesisGpu, AllMapsGoThroughOneCoordinateMap) {
  vk::Context& ctx = test::gpu();
  ExemplarInput in;
  io::Image albedo = crop(io::readImage(kData + "/exemplars/cells/exemplar.png"), 100, 140, 96, 96);
  io::Image inverse = albedo;
  for (float& v : inverse.pixels) v = 1.0f - v;
  inverse.channels = albedo.channels;
  in.maps.push_back({"albedo", albedo});
  in.maps.push_back({"inverse", inverse, 0.5f});
  in.guidance = exemplarGuidanceFromBinary(loadBinary(kData + "/exemplars/cells/structure.png", 100, 140, 96, 96));
  auto ex = analyzeExemplar(in);
  HostGuidance guide(ctx, tiledBinaryGuidance(small().target));
  Synthesizer syn(ctx, ex, smallParams());
  const Rect w{10, 10, 64, 48};
  const auto r = syn.synthesize(w, guide);
  ASSERT_EQ(r.maps.size(), 2u);
  for (size_t i = 0; i < r.coords.size(); ++i) {
    const glm::ivec2 u = r.coords[i];
    ASSERT_TRUE(u.x >= 0 && u.y >= 0 && u.x < 96 && u.y < 96);
    const glm::ivec2 f = fileCoordinate(u, 96);
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(r.maps[1][i][c], 1.0f - r.maps[0][i][c]) << i;
      ASSERT_EQ(r.maps[0][i][c], albedo.at(f.x, f.y, c)) << i;
    }
  }
  test::expectNoValidationErrors();
}

TEST(SynthesisInput, BadInputIsAOneLineErrorNamingTheFile) {
  ExemplarInput in;
  io::Image a = crop(io::readImage(kData + "/exemplars/cells/exemplar.png"), 0, 0, 64, 64);
  io::Image b = crop(a, 0, 0, 32, 64);
  in.maps.push_back({"albedo.png", a});
  in.maps.push_back({"normal.png", b});
  try {
    analyzeExemplar(in);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("normal.png"), std::string::npos) << m;
    EXPECT_NE(m.find("32x64"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  ExemplarInput tiny;
  tiny.maps.push_back({"tiny.png", crop(a, 0, 0, 4, 4)});
  try {
    analyzeExemplar(tiny);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("neighbourhood"), std::string::npos) << e.what();
  }
  ExemplarInput wrongGuide;
  wrongGuide.maps.push_back({"albedo.png", a});
  wrongGuide.guidance.resize(10);
  wrongGuide.guidanceName = "structure.png";
  EXPECT_THROW(analyzeExemplar(wrongGuide), std::invalid_argument);
  ExemplarInput tooDeep;
  tooDeep.maps.push_back({"albedo.png", a});
  tooDeep.levels = 7;
  EXPECT_THROW(analyzeExemplar(tooDeep), std::invalid_argument);
}
