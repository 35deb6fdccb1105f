// GPU structure passes (threshold, jump flood, guidance) against the C++ references, under the
// validation layer. Bit-exact: binary, JFA words (class + seed), labels, χ. Floats: the distance (GLSL sqrt is
// not correctly rounded in Vulkan) within 4 ULP-ish relative 1e-6, ±clamp exactly; the distance
// code (GLSL division and pow) within 2e-5.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "engine/structure/guidance_pass.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/jfa_reference.h"
#include "engine/structure/jump_flood_pass.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/threshold_pass.h"
#include "engine/vk/buffer.h"
#include "support/gpu_env.h"

namespace fs = std::filesystem;
using namespace spt;
using namespace spt::structure;

namespace {

Binary loadStructure(const fs::path& path) { return readStructure(path); }

template <class T>
vk::Buffer uploadVector(vk::Context& ctx, const std::vector<T>& v) {
  vk::Buffer b(ctx, v.size() * sizeof(T));
  vk::upload(ctx, b, v.data(), v.size() * sizeof(T));
  return b;
}

template <class T>
std::vector<T> downloadVector(vk::Context& ctx, const vk::Buffer& b, std::size_t n) {
  std::vector<T> v(n);
  vk::download(ctx, b, v.data(), n * sizeof(T));
  return v;
}

std::vector<uint32_t> asU32(const Binary& b) { return std::vector<uint32_t>(b.data.begin(), b.data.end()); }

Binary randomBlobs(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Binary b(w, h, 0);
  for (int n = 0; n < 30; ++n) {
    const double cx = U(rng) * w, cy = U(rng) * h, r = 2.0 + U(rng) * 25.0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        if ((i - cx) * (i - cx) + (j - cy) * (j - cy) <= r * r) b(i, j) = U(rng) < 0.995 ? 1 : 0;
  }
  return b;
}

void expectDistanceClose(const std::vector<float>& gpu, const Grid<float>& ref, int clamp) {
  std::size_t exact = 0;
  for (std::size_t k = 0; k < gpu.size(); ++k) {
    const float r = ref.data[k];
    if (std::fabs(r) == float(clamp)) {
      ASSERT_EQ(gpu[k], r) << k;  // the clamp is exact
    }
    ASSERT_NEAR(gpu[k], r, 1e-6f * std::fabs(r)) << k;
    exact += gpu[k] == r;
  }
  std::printf("  distance: %.3f %% of pixels bit-exact\n", 100.0 * double(exact) / double(gpu.size()));
}

}  // namespace

TEST(StructureGpu, JumpFloodMatchesReferenceBitExact) {
  vk::Context& ctx = test::gpu();
  std::printf("device: %s\n", ctx.deviceName().c_str());
  struct Case {
    Binary binary;
    JfaConfig config;
  };
  std::vector<Case> cases;
  cases.push_back({loadStructure(fs::path(SPT_TEST_DATA_DIR) /
                                 "reference/tilings/TexturesCom_FloorsPortuguese0052_S_seg_scrop_pptbf_binary.png"),
                   JfaConfig{}});
  cases.push_back({loadStructure(fs::path(SPT_TEST_DATA_DIR) / "exemplars/cells/structure.png"), JfaConfig{}});
  cases.push_back({randomBlobs(77, 53, 5), JfaConfig{8, JfaVariant::Plain}});  // not a multiple of 16
  cases.push_back({randomBlobs(300, 41, 6), JfaConfig{20, JfaVariant::OnePlusJfa}});
  cases.push_back({Binary(19, 7, 1), JfaConfig{}});  // no background: +clamp everywhere
  // The step shader's 2×2 blocks spaced `step` apart: steps longer than the grid, odd sizes, one
  // row or column, one pixel; a noise image (many near ties).
  cases.push_back({randomBlobs(9, 131, 7), JfaConfig{100, JfaVariant::JfaPlusTwo}});  // steps 64 … 1
  cases.push_back({randomBlobs(133, 1, 8), JfaConfig{}});
  cases.push_back({Binary(1, 1, 0), JfaConfig{}});
  {
    std::mt19937 rng(9);
    Binary noise(97, 66);
    for (auto& v : noise.data) v = rng() % 3 == 0 ? 1 : 0;
    cases.push_back({noise, JfaConfig{}});
  }
  for (const Case& c : cases) {
    const int W = c.binary.width, H = c.binary.height;
    vk::Buffer binary = uploadVector(ctx, asU32(c.binary));
    JumpFloodPass pass(ctx, binary, W, H, c.config);
    ctx.submit([&](vk::Sequence& cmd) { pass.record(cmd); });
    const std::vector<uint32_t> seeds = downloadVector<uint32_t>(ctx, pass.seeds(), c.binary.size());
    const std::vector<float> distance = downloadVector<float>(ctx, pass.distance(), c.binary.size());
    const Grid<uint32_t> refSeeds = jfaSeeds(c.binary, c.config);
    std::printf("%dx%d clamp %d, %d dispatches\n", W, H, c.config.clamp, pass.dispatchCount());
    EXPECT_EQ(seeds, refSeeds.data);
    expectDistanceClose(distance, jfaResolveGrid(refSeeds, c.config.clamp), c.config.clamp);
  }
  test::expectNoValidationErrors();
}

TEST(StructureGpu, ThresholdJumpFloodGuidanceChain) {
  vk::Context& ctx = test::gpu();
  const int W = 150, H = 110;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> U(0.0f, 1.0f);
  Grid<float> field(W, H), ell(W, H);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      field(i, j) = 0.5f + 0.25f * std::sin(i * 0.11f) * std::cos(j * 0.07f + 0.3f) + 0.05f * U(rng);
      ell(i, j) = float((i / 12 + 7 * (j / 9)) % 13) / 12.0f;  // piecewise constant, 0..1 inclusive
    }
  field(3, 4) = NAN;
  ell(5, 5) = -0.25f;
  const PercentileTable stats(field.data);
  const double t = 0.4, epsilon = 0.06;
  GuidanceParams params;
  params.nLabels = 6;
  params.chi = 0.7f;
  params.band = chiBand(stats, t, epsilon);
  const float T = thresholdValue(stats, t);

  vk::Buffer fieldBuf = uploadVector(ctx, field.data), ellBuf = uploadVector(ctx, ell.data);
  ThresholdPass threshold(ctx, fieldBuf, W, H);
  JumpFloodPass jfa(ctx, threshold.binary(), W, H);
  GuidancePass guidance(ctx, fieldBuf, ellBuf, jfa.distance(), W, H);
  ctx.submit([&](vk::Sequence& cmd) {
    threshold.record(cmd, T);
    jfa.record(cmd);
    guidance.record(cmd, params);
  });
  const std::size_t n = field.size();
  const std::vector<uint32_t> binary = downloadVector<uint32_t>(ctx, threshold.binary(), n);
  const std::vector<uint32_t> seeds = downloadVector<uint32_t>(ctx, jfa.seeds(), n);
  const std::vector<float> distance = downloadVector<float>(ctx, jfa.distance(), n);
  const std::vector<GuidancePixel> g = downloadVector<GuidancePixel>(ctx, guidance.guidance(), n);

  const Grid<uint32_t> refBinary32 = thresholdGrid(field, T);
  EXPECT_EQ(binary, refBinary32.data);
  Binary refBinary(W, H);
  for (std::size_t k = 0; k < n; ++k) refBinary.data[k] = uint8_t(refBinary32.data[k]);
  const Grid<uint32_t> refSeeds = jfaSeeds(refBinary, jfa.config());
  EXPECT_EQ(seeds, refSeeds.data);
  const Grid<float> refDistance = jfaResolveGrid(refSeeds, jfa.config().clamp);
  expectDistanceClose(distance, refDistance, jfa.config().clamp);
  const Grid<GuidancePixel> ref = proceduralGuidance(field, ell, refDistance, params);
  int inBand = 0;
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(g[k].label, ref.data[k].label) << k;
    ASSERT_EQ(g[k].chi, ref.data[k].chi) << k;
    ASSERT_NEAR(g[k].code, ref.data[k].code, 2e-5f) << k;
    inBand += g[k].chi == 0.0f;
  }
  EXPECT_NEAR(double(inBand) / double(n), 2 * epsilon, 0.01);

  // A rectangle (the viewer's tile cores): a new χ changes exactly its pixels.
  const int x0 = 17, y0 = 9, x1 = 131, y1 = 100;
  guidance.setRect(x0, y0, x1, y1);
  GuidanceParams second = params;
  second.chi = 0.3f;
  ctx.submit([&](vk::Sequence& cmd) { guidance.record(cmd, second); });
  const std::vector<GuidancePixel> g2 = downloadVector<GuidancePixel>(ctx, guidance.guidance(), n);
  const Grid<GuidancePixel> ref2 = proceduralGuidance(field, ell, refDistance, second);
  int inside = 0;
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) {
      const std::size_t k = std::size_t(i) + std::size_t(j) * W;
      const bool in = i >= x0 && i < x1 && j >= y0 && j < y1;
      inside += in;
      ASSERT_EQ(g2[k].chi, in ? ref2.data[k].chi : g[k].chi) << i << "," << j;
      ASSERT_EQ(g2[k].label, g[k].label) << k;
    }
  EXPECT_EQ(inside, (x1 - x0) * (y1 - y0));
  EXPECT_THROW(guidance.setRect(0, 0, W + 1, H), std::invalid_argument);
  EXPECT_THROW(guidance.setRect(5, 5, 5, 9), std::invalid_argument);
  test::expectNoValidationErrors();
}
