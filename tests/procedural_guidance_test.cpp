// ProceduralGuidance (engine/synthesis/procedural_guidance.h), the GPU guidance source of
// `spt synth`, under the validation layer:
//   * every level's packed guidance equals a host computation through the structure stage's
//     reference functions (PPTBF field of the padded level window → thresholdGrid → C++ jump
//     flood → guidancePixel → packGuidance), labels and χ exactly, the code within 1e-5 (pow);
//   * a rect computed alone equals the same rect cut from a larger one, bit for bit, at every
//     level, also at negative positions;
//   * a new χ, ε or threshold re-runs only the passes after the field (no PPTBF evaluation) and
//     gives what a fresh source gives;
//   * the level geometry (pixel centres) and the scale quantization.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/params.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/jfa_reference.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/synthesis/procedural_guidance.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::synthesis;

namespace {

pptbf::Params asphalt() { return pptbf::loadParams(std::string(SPT_TEST_DATA_DIR) + "/exemplars/asphalt/pptbf_params.txt"); }

ProceduralGuidanceSettings settings(double eps = 0.03, float chi = 1.0f) {
  ProceduralGuidanceSettings s;
  s.scale = 0.78125;
  s.foregroundFraction = 0.737301;
  s.epsilon = eps;
  s.chi = chi;
  return s;
}

// The host computation of one level's guidance.
std::vector<glm::vec4> hostGuidance(vk::Context& ctx, const pptbf::Params& params, const ProceduralGuidance& g,
                                    int level, const Rect& rect) {
  const int pad = g.pad(level);
  const pptbf::Window w = structure::paddedWindow(g.levelWindow(level, rect), pad);
  pptbf::FieldRenderer renderer(ctx);
  const pptbf::FieldImage f = renderer.render(params, w, true);
  structure::Grid<float> field(w.width, w.height), ell(w.width, w.height);
  field.data = f.value;
  ell.data = f.label;
  const structure::StructureSettings s = g.structureSettings();
  const structure::Grid<uint32_t> bin32 = structure::thresholdGrid(field, s.threshold);
  structure::Binary bin(w.width, w.height);
  for (size_t i = 0; i < bin.size(); ++i) bin.data[i] = bin32.data[i] ? 1 : 0;
  const structure::Grid<float> d = structure::jfaSignedDistance(bin, g.levelJfa(level));
  structure::GuidanceParams gp;
  gp.nLabels = s.nLabels;
  gp.chi = s.chi;
  gp.band = s.band;
  gp.codeRange = float(g.levelJfa(level).clamp);
  std::vector<glm::vec4> out(size_t(rect.area()));
  for (int y = 0; y < rect.h; ++y)
    for (int x = 0; x < rect.w; ++x) {
      const int i = x + pad, j = y + pad;
      const structure::GuidancePixel px = structure::guidancePixel(field(i, j), ell(i, j), d(i, j), gp);
      out[size_t(y) * rect.w + x] = packGuidance(d(i, j), px, level, s.nLabels, g.settings().code);
    }
  return out;
}

bool sameBits(const std::vector<glm::vec4>& a, const std::vector<glm::vec4>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec4)) == 0;
}

}  // namespace

TEST(ProceduralGuidance, GeometryAndScale) {
  EXPECT_EQ(quantizeScale(400.0 / 512), 0.78125);
  EXPECT_EQ(quantizeScale(1e-9), 1.0 / 512);
  EXPECT_NEAR(quantizeScale(400.0 / 300), 400.0 / 300, 1.0 / 1024);
  ProceduralGuidance g(test::gpu(), asphalt(), settings());
  const pptbf::Window w0 = g.levelWindow(0, Rect{-3, 5, 10, 10});
  EXPECT_EQ(w0.ox, -3 * 0.78125);
  EXPECT_EQ(w0.oy, 5 * 0.78125);
  EXPECT_EQ(w0.scale, 0.78125);
  // Level 2 pixel x covers finest pixels 4x .. 4x+3: its sample sits at their centre, 4x + 1.5.
  const pptbf::Window w2 = g.levelWindow(2, Rect{-3, 5, 10, 10});
  EXPECT_EQ(w2.ox, (-12 + 1.5) * 0.78125);
  EXPECT_EQ(w2.oy, (20 + 1.5) * 0.78125);
  EXPECT_EQ(w2.scale, 4 * 0.78125);
  EXPECT_THROW(ProceduralGuidance(test::gpu(), asphalt(), [] { auto s = settings(); s.scale = 0.3; return s; }()),
               std::invalid_argument);
  test::expectNoValidationErrors();
}

TEST(ProceduralGuidance, MatchesTheHostReferenceAtEveryLevel) {
  vk::Context& ctx = test::gpu();
  const pptbf::Params params = asphalt();
  ProceduralGuidance g(ctx, params, settings());
  for (int level : {0, 1, 3}) {
    const Rect rect{-23 + 7 * level, 14 - 5 * level, 44, 36};
    const std::vector<glm::vec4> gpu = g.read(level, rect), host = hostGuidance(ctx, params, g, level, rect);
    ASSERT_EQ(gpu.size(), host.size());
    int inside = 0, band = 0;
    for (size_t i = 0; i < gpu.size(); ++i) {
      ASSERT_NEAR(gpu[i].x, host[i].x, 1e-5f) << "level " << level << " pixel " << i;
      ASSERT_EQ(gpu[i].y, host[i].y) << "level " << level << " pixel " << i;
      ASSERT_EQ(gpu[i].z, host[i].z) << "level " << level << " pixel " << i;
      ASSERT_EQ(gpu[i].w, 0.0f);
      ASSERT_GE(gpu[i].x, -1.0f);
      ASSERT_LE(gpu[i].x, 1.0f);
      ASSERT_EQ(gpu[i].x > 0, gpu[i].y > 0) << "label code must mark the foreground (N = 1)";
      inside += gpu[i].x > 0;
      band += gpu[i].z == 0.0f;
    }
    // The window holds both phases and a non-empty χ band.
    EXPECT_GT(inside, 0);
    EXPECT_LT(inside, int(gpu.size()));
    EXPECT_GT(band, 0);
  }
  test::expectNoValidationErrors();
}

TEST(ProceduralGuidance, AWindowAloneEqualsTheSameWindowCutFromALargerOne) {
  vk::Context& ctx = test::gpu();
  ProceduralGuidance big(ctx, asphalt(), settings()), small(ctx, asphalt(), settings());
  for (int level : {0, 2, 4}) {
    const Rect large{-70, -41, 120, 96}, part{-70 + 37, -41 + 29, 45, 31};
    const std::vector<glm::vec4> a = big.read(level, large), b = small.read(level, part);
    std::vector<glm::vec4> cut(size_t(part.area()));
    for (int y = 0; y < part.h; ++y)
      for (int x = 0; x < part.w; ++x) cut[size_t(y) * part.w + x] = a[size_t(y + 29) * large.w + (x + 37)];
    EXPECT_TRUE(sameBits(cut, b)) << "level " << level;
  }
  test::expectNoValidationErrors();
}

TEST(ProceduralGuidance, ChiEpsilonThresholdChangesDoNotReevaluateThePptbf) {
  vk::Context& ctx = test::gpu();
  ProceduralGuidance g(ctx, asphalt(), settings());
  const Rect rect{5, -9, 40, 40};
  const std::vector<glm::vec4> first = g.read(1, rect);
  EXPECT_EQ(g.pptbfEvaluations(), 1);
  EXPECT_TRUE(sameBits(first, g.read(1, rect)));  // same rect again: nothing re-rendered
  g.setChi(0.5f);
  g.setEpsilon(0.08);
  g.setForegroundFraction(0.6);
  const std::vector<glm::vec4> changed = g.read(1, rect);
  EXPECT_EQ(g.pptbfEvaluations(), 1);
  auto s = settings(0.08, 0.5f);
  s.foregroundFraction = 0.6;
  ProceduralGuidance fresh(ctx, asphalt(), s);
  EXPECT_TRUE(sameBits(changed, fresh.read(1, rect)));
  EXPECT_FALSE(sameBits(changed, first));
  test::expectNoValidationErrors();
}

// Rects are cached separately (several windows in flight) under a memory bound: the least
// recently used are retired, a rect still cached is not re-rendered, an evicted one is rendered
// again with the same values.
TEST(ProceduralGuidance, RectCacheIsBoundedLeastRecentlyUsed) {
  vk::Context& ctx = test::gpu();
  ProceduralGuidanceSettings s = settings();
  const Rect a{0, 0, 64, 48}, b{64, 0, 64, 48}, c{0, 48, 64, 48};
  {
    ProceduralGuidance probe(ctx, asphalt(), s);
    probe.read(0, a);
    s.cacheBytes = probe.cachedBytes() * 2 + 1;  // room for two of these rects
  }
  ProceduralGuidance g(ctx, asphalt(), s);
  const std::vector<glm::vec4> ga = g.read(0, a);
  g.read(0, b);
  EXPECT_EQ(g.cachedRects(), 2u);
  g.read(0, a);  // cached: no evaluation, a becomes the most recent
  EXPECT_EQ(g.pptbfEvaluations(), 2);
  g.read(0, c);  // evicts b, the least recently used
  EXPECT_EQ(g.cachedRects(), 2u);
  EXPECT_LE(g.cachedBytes(), s.cacheBytes);
  EXPECT_EQ(g.pptbfEvaluations(), 3);
  g.read(0, a);
  EXPECT_EQ(g.pptbfEvaluations(), 3);  // a stayed
  g.read(0, b);
  EXPECT_EQ(g.pptbfEvaluations(), 4);  // b was evicted: rendered again
  EXPECT_TRUE(sameBits(ga, g.read(0, a)));  // a is still cached (c went): same values, no evaluation
  EXPECT_EQ(g.pptbfEvaluations(), 4);
  ProceduralGuidance fresh(ctx, asphalt(), settings());
  EXPECT_TRUE(sameBits(g.read(0, b), fresh.read(0, b)));
  test::expectNoValidationErrors();
}
