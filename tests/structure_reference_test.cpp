// C++ references of engine/structure: exact EDT, jump flood (error bound, seamless windows),
// components and labels, structure make (Otsu / 2-means / clean-up), guidance band semantics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>

#include "engine/structure/components.h"
#include "engine/structure/edt_reference.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/jfa_reference.h"
#include "engine/structure/structure_make.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/threshold_reference.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/reference.h"

namespace fs = std::filesystem;
using namespace spt::structure;

namespace {

const fs::path kData = SPT_TEST_DATA_DIR;

Grid<float> loadLuminance(const fs::path& path) { return readLuminance(path); }

Binary loadStructure(const fs::path& path) { return binaryFromLuminance(loadLuminance(path)); }

Binary randomNoise(int w, int h, double p, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution bit(p);
  Binary b(w, h);
  for (auto& v : b.data) v = bit(rng) ? 1 : 0;
  return b;
}

// Union of random discs and rectangles: blob-like structures with curved borders.
Binary randomBlobs(int w, int h, int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Binary b(w, h, 0);
  for (int n = 0; n < count; ++n) {
    const double cx = U(rng) * w, cy = U(rng) * h, r = 2.0 + U(rng) * 30.0;
    const bool disc = U(rng) < 0.7, hole = U(rng) < 0.25;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const double dx = i - cx, dy = j - cy;
        const bool in = disc ? dx * dx + dy * dy <= r * r : std::fabs(dx) <= r && std::fabs(dy) <= 0.4 * r;
        if (in) b(i, j) = hole ? 0 : 1;
      }
  }
  return b;
}

MakeOptions options(ThresholdMethod m, ForegroundClass fg = ForegroundClass::Minority, bool invert = false,
                    int radius = 0) {
  MakeOptions o;
  o.method = m;
  o.foreground = fg;
  o.invert = invert;
  o.cleanRadius = radius;
  return o;
}

struct ErrorStats {
  double maxError = 0.0;
  std::size_t exact = 0, total = 0;
  void add(const Grid<float>& got, const Grid<float>& want) {
    for (std::size_t k = 0; k < got.size(); ++k) {
      const double e = std::fabs(double(got.data[k]) - double(want.data[k]));
      maxError = std::max(maxError, e);
      exact += got.data[k] == want.data[k];
      ++total;
    }
  }
  double exactPercent() const { return total ? 100.0 * double(exact) / double(total) : 100.0; }
};

std::vector<fs::path> realStructures() {
  std::vector<fs::path> out;
  for (const char* name : {"asphalt", "cells"}) out.push_back(kData / "exemplars" / name / "structure.png");
  for (const auto& dir : fs::directory_iterator(kData / "reference"))
    for (const auto& f : fs::directory_iterator(dir.path()))
      if (f.path().string().ends_with("_binary.png")) out.push_back(f.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Exact EDT

TEST(Edt, FelzenszwalbHuttenlocherEqualsBruteForce) {
  const int sizes[][2] = {{1, 1}, {1, 9}, {13, 1}, {17, 23}, {40, 31}, {64, 64}};
  uint32_t seed = 1;
  for (auto [w, h] : sizes)
    for (double p : {0.0, 0.002, 0.05, 0.5, 0.97, 1.0}) {
      const Binary b = randomNoise(w, h, p, seed++);
      EXPECT_EQ(squaredEdt(b).data, squaredEdtBruteForce(b).data) << w << "x" << h << " p=" << p;
    }
  const Binary blobs = randomBlobs(96, 80, 12, 7);
  EXPECT_EQ(squaredEdt(blobs).data, squaredEdtBruteForce(blobs).data);
  EXPECT_EQ(signedDistance(blobs, 20.0f).data, signedDistanceBruteForce(blobs, 20.0f).data);
}

TEST(Edt, SignedDistanceDefinition) {
  Binary b(5, 5, 1);
  b(2, 2) = 0;  // one background pixel in a foreground square
  const Grid<float> d = signedDistance(b);
  EXPECT_EQ(d(2, 2), -1.0f);  // to the nearest foreground centre
  EXPECT_EQ(d(1, 2), 1.0f);
  EXPECT_EQ(d(1, 1), std::sqrt(2.0f));
  EXPECT_EQ(d(0, 0), std::sqrt(8.0f));
  EXPECT_EQ(signedDistance(b, 2.0f)(0, 0), 2.0f);  // clamp
  const Grid<float> all = signedDistance(Binary(4, 3, 1), 7.0f);  // no background in the grid
  for (float v : all.data) EXPECT_EQ(v, 7.0f);
  for (float v : signedDistance(Binary(4, 3, 0)).data) EXPECT_EQ(v, -INFINITY);
}

// ---------------------------------------------------------------------------------------------
// Jump flood vs exact

TEST(Jfa, StepsAndPadding) {
  EXPECT_EQ(jfaSteps({32, JfaVariant::Plain}), (std::vector<int>{16, 8, 4, 2, 1}));
  EXPECT_EQ(jfaSteps({33, JfaVariant::Plain}), (std::vector<int>{32, 16, 8, 4, 2, 1}));
  EXPECT_EQ(jfaSteps({31, JfaVariant::JfaPlusOne}), (std::vector<int>{16, 8, 4, 2, 1, 1}));
  EXPECT_EQ(jfaSteps({1, JfaVariant::OnePlusJfa}), (std::vector<int>{1, 1}));
  EXPECT_EQ(jfaSteps({2, JfaVariant::Plain}), (std::vector<int>{1}));
  EXPECT_EQ(jfaSteps({10, JfaVariant::JfaPlusTwo}), (std::vector<int>{8, 4, 2, 1, 2, 1}));
  EXPECT_EQ(jfaSteps({32, JfaVariant::JfaPlusFour}), (std::vector<int>{16, 8, 4, 2, 1, 4, 2, 1}));
  EXPECT_EQ(jfaPadding({32, JfaVariant::JfaPlusOne}), 32);
  EXPECT_EQ(jfaPadding(JfaConfig{}), 38);
  // The first step is the smallest power of two whose reach 2·s0 − 1 covers clamp − 1, the largest
  // Chebyshev offset of a seed at Euclidean distance < clamp.
  for (int clamp = 1; clamp <= 1024; ++clamp) {
    const int s0 = jfaSteps({clamp, JfaVariant::Plain}).front();
    EXPECT_GE(2 * s0 - 1, clamp - 1) << clamp;
    EXPECT_TRUE(s0 == 1 || s0 - 1 < clamp - 1) << clamp;  // s0 / 2 would not reach
    EXPECT_EQ(s0 & (s0 - 1), 0) << clamp;
  }
}

// The word format: class bit, 15-bit y, and the no-seed word as a far point that never wins.
TEST(Jfa, WordFormatAndNoSeedIsFarthest) {
  EXPECT_EQ(jfaInit(true), kJfaForeground | kJfaNoSeed);
  EXPECT_EQ(jfaInit(false), kJfaNoSeed);
  const uint32_t w = kJfaForeground | jfaPack(kJfaMaxSize - 1, kJfaMaxSize - 1);
  EXPECT_TRUE(jfaIsForeground(w) && jfaHasSeed(w));
  EXPECT_EQ(jfaSeedX(w), kJfaMaxSize - 1);
  EXPECT_EQ(jfaSeedY(w), kJfaMaxSize - 1);
  EXPECT_FALSE(jfaHasSeed(jfaInit(true)));
  // Over the largest grid: every real seed is strictly nearer than no seed, no u32 overflow.
  const int M = kJfaMaxSize - 1;
  const uint64_t farthestReal = 2ull * uint64_t(M) * uint64_t(M);
  for (int i : {0, 1, M / 2, M - 1, M})
    for (int j : {0, 1, M / 2, M - 1, M}) {
      const int64_t dx = 32767 - i, dy = 32767 - j;
      EXPECT_EQ(uint64_t(jfaSquaredDistance(kJfaNoSeed, i, j)), uint64_t(dx * dx + dy * dy));
      EXPECT_GT(uint64_t(jfaSquaredDistance(kJfaNoSeed, i, j)), farthestReal);
      EXPECT_GT(jfaSquaredDistance(kJfaForeground | kJfaNoSeed, i, j), jfaSquaredDistance(jfaPack(M - i, M - j), i, j));
    }
  EXPECT_EQ(jfaCandidate(kJfaForeground | kJfaNoSeed, jfaPack(3, 4), jfaPack(7, 8)), kJfaForeground | jfaPack(7, 8));
  EXPECT_EQ(jfaCandidate(jfaPack(1, 2), jfaPack(3, 4), jfaPack(7, 8)), jfaPack(3, 4));
  EXPECT_EQ(jfaResolve(kJfaNoSeed, 0, 0, 5), -5.0f);
  EXPECT_EQ(jfaResolve(kJfaForeground | jfaPack(3, 4), 0, 0, 6), 5.0f);
  EXPECT_EQ(jfaResolve(kJfaForeground | jfaPack(3, 4), 0, 0, 5), 5.0f);
  EXPECT_EQ(jfaResolve(jfaPack(3, 4), 0, 0, 5), -5.0f);
}

// The one-load formulation (class in the word, no-seed as a far point) is the textbook pair of
// jump floods: binary read at every neighbour, seeds without class, no-seed candidates skipped.
TEST(Jfa, WordsEqualTwoFloodsWithExplicitSkips) {
  std::vector<Binary> images;
  images.push_back(randomBlobs(150, 97, 25, 3));
  images.push_back(randomNoise(61, 80, 0.4, 4));
  images.push_back(randomNoise(40, 33, 0.02, 5));
  images.push_back(Binary(17, 9, 1));
  for (const Binary& b : images)
    for (const JfaConfig cfg : {JfaConfig{}, JfaConfig{12, JfaVariant::OnePlusJfa}, JfaConfig{64, JfaVariant::Plain}}) {
      constexpr uint32_t kNone = 0xFFFFFFFFu;
      Grid<uint32_t> seeds(b.width, b.height, kNone);
      auto d2 = [](uint32_t s, int i, int j) {
        const int dx = int(s & 0xFFFFu) - i, dy = int(s >> 16) - j;
        return uint32_t(dx * dx + dy * dy);
      };
      for (int step : jfaSteps(cfg)) {
        Grid<uint32_t> next(b.width, b.height);
        for (int j = 0; j < b.height; ++j)
          for (int i = 0; i < b.width; ++i) {
            uint32_t best = seeds(i, j), bestD2 = best == kNone ? 0xFFFFFFFFu : d2(best, i, j);
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                const int x = i + step * dx, y = j + step * dy;
                if ((dx == 0 && dy == 0) || !b.inside(x, y)) continue;
                const uint32_t c = (b(x, y) != 0) != (b(i, j) != 0) ? jfaPack(x, y) : seeds(x, y);
                if (c != kNone && d2(c, i, j) < bestD2) best = c, bestD2 = d2(c, i, j);
              }
            next(i, j) = best;
          }
        seeds = next;
      }
      const Grid<uint32_t> words = jfaSeeds(b, cfg);
      for (std::size_t k = 0; k < b.size(); ++k) {
        ASSERT_EQ(jfaIsForeground(words.data[k]), b.data[k] != 0) << k;
        ASSERT_EQ(jfaHasSeed(words.data[k]) ? jfaSeed(words.data[k]) : kNone, seeds.data[k]) << k;
      }
    }
}

TEST(Jfa, ErrorOnRandomBlobsAndNoise) {
  const JfaVariant variants[] = {JfaVariant::Plain, JfaVariant::OnePlusJfa, JfaVariant::JfaPlusOne,
                                 JfaVariant::JfaPlusTwo, JfaVariant::JfaPlusFour};
  const char* names[] = {"JFA", "1+JFA", "JFA+1", "JFA+2", "JFA+4"};
  std::vector<Binary> images;
  for (uint32_t s = 0; s < 6; ++s) images.push_back(randomBlobs(256, 256, 40, 100 + s));
  for (double p : {0.01, 0.3, 0.7}) images.push_back(randomNoise(192, 160, p, uint32_t(p * 1000)));
  for (int v = 0; v < 5; ++v)
    for (int clamp : {8, 32}) {
      const JfaConfig cfg{clamp, variants[v]};
      ErrorStats st;
      for (const Binary& b : images) st.add(jfaSignedDistance(b, cfg), signedDistance(b, float(clamp)));
      std::printf("[random] %-6s clamp %2d: max error %.4f px, exact %.4f %% of %zu px\n", names[v], clamp,
                  st.maxError, st.exactPercent(), st.total);
      if (cfg.variant == JfaConfig{}.variant) {
        EXPECT_LE(st.maxError, 1.0);
        EXPECT_GE(st.exactPercent(), 99.5);
      }
    }
}

TEST(Jfa, ErrorOnRealStructures) {
  const JfaConfig cfg{};  // the default the GPU uses
  ErrorStats all, plain;
  double worstMax = 0;
  std::string worst;
  int n = 0;
  for (const fs::path& p : realStructures()) {
    const Binary b = loadStructure(p);
    const Grid<float> exact = signedDistance(b, float(cfg.clamp)), jfa = jfaSignedDistance(b, cfg);
    ErrorStats st;
    st.add(jfa, exact);
    all.add(jfa, exact);
    plain.add(jfaSignedDistance(b, {cfg.clamp, JfaVariant::Plain}), exact);
    if (st.maxError > worstMax) worstMax = st.maxError, worst = p.filename().string();
    EXPECT_LE(st.maxError, 1.0) << p;
    EXPECT_GE(st.exactPercent(), 99.5) << p;
    ++n;
  }
  std::printf("[real] %d images, JFA+4,2,1 clamp %d: max error %.4f px (%s), exact %.4f %% of %zu px\n", n,
              cfg.clamp, all.maxError, worst.c_str(), all.exactPercent(), all.total);
  std::printf("[real] plain JFA: max error %.4f px, exact %.4f %%\n", plain.maxError, plain.exactPercent());
  EXPECT_GE(n, 100);
}

TEST(Jfa, WindowAloneEqualsWindowCutFromLarger) {
  const JfaConfig cfg{};
  const int pad = jfaPadding(cfg);
  Binary big = loadStructure(kData / "reference/cells/111357_seg_scrop_pptbf_binary.png");
  const Grid<float> bigD = jfaSignedDistance(big, cfg);
  const Grid<uint32_t> bigSeeds = jfaSeeds(big, cfg);
  const int windows[][4] = {{pad, pad, 64, 64}, {150, 90, 100, 37}, {400 - pad - 33, 200, 33, 70}};
  for (auto [x0, y0, w, h] : windows) {
    const Binary local = big.crop(x0 - pad, y0 - pad, w + 2 * pad, h + 2 * pad);
    const Grid<float> d = jfaSignedDistance(local, cfg);
    const Grid<uint32_t> seeds = jfaSeeds(local, cfg);
    int mismatches = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        mismatches += d(pad + i, pad + j) != bigD(x0 + i, y0 + j);
        const uint32_t a = seeds(pad + i, pad + j), b = bigSeeds(x0 + i, y0 + j);
        ASSERT_EQ(jfaIsForeground(a), jfaIsForeground(b));
        ASSERT_EQ(jfaHasSeed(a), jfaHasSeed(b));
        if (jfaHasSeed(a)) {  // same seed, in the two frames
          EXPECT_EQ(jfaSeedX(a) - pad + x0, jfaSeedX(b));
          EXPECT_EQ(jfaSeedY(a) - pad + y0, jfaSeedY(b));
        }
      }
    EXPECT_EQ(mismatches, 0) << "window " << x0 << "," << y0;
  }
  // With too little padding the window does differ somewhere (the padding is needed).
  const Binary thin = big.crop(150 - 8, 90 - 8, 100 + 16, 37 + 16);
  const Grid<float> d = jfaSignedDistance(thin, cfg);
  int diff = 0;
  for (int j = 0; j < 37; ++j)
    for (int i = 0; i < 100; ++i) diff += d(8 + i, 8 + j) != bigD(150 + i, 90 + j);
  EXPECT_GT(diff, 0);
}

TEST(Jfa, DistanceIsExactWithinClampOnWindows) {
  // The window's JFA distance vs the exact EDT of the full image, on the core: same error bound,
  // so the distance of a window is the plane's distance up to the clamp.
  const JfaConfig cfg{};
  const int pad = jfaPadding(cfg);
  Binary big = randomBlobs(320, 320, 60, 42);
  const Grid<float> exact = signedDistance(big, float(cfg.clamp));
  const Binary local = big.crop(100 - pad, 120 - pad, 90 + 2 * pad, 60 + 2 * pad);
  const Grid<float> d = jfaSignedDistance(local, cfg);
  ErrorStats st;
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 90; ++i) {
      const double e = std::fabs(double(d(pad + i, pad + j)) - double(exact(100 + i, 120 + j)));
      st.maxError = std::max(st.maxError, e);
      st.exact += e == 0.0;
      ++st.total;
    }
  EXPECT_LE(st.maxError, 1.0);
  EXPECT_GE(st.exactPercent(), 99.5);
}

// ---------------------------------------------------------------------------------------------
// Components and labels

TEST(Components, CountsAndConnectivity) {
  Binary b(40, 30, 0);
  auto rect = [&](int x0, int y0, int w, int h) {
    for (int j = y0; j < y0 + h; ++j)
      for (int i = x0; i < x0 + w; ++i) b(i, j) = 1;
  };
  rect(1, 1, 3, 3);
  rect(4, 4, 2, 2);    // touches the first one diagonally: same component (8-connected)
  rect(10, 2, 5, 1);
  rect(10, 4, 5, 1);   // one empty row between: separate
  rect(20, 20, 10, 8);
  b(35, 0) = 1;        // single pixel
  const Components c = connectedComponents(b);
  ASSERT_EQ(c.list.size(), 5u);
  EXPECT_EQ(c.list[0].firstX, 35);  // scan order from the bottom row (j = 0)
  EXPECT_EQ(c.list[1].firstX, 1);
  EXPECT_EQ(c.list[1].size, 9 + 4);
  EXPECT_EQ(c.id(5, 5), c.id(1, 1));
  EXPECT_NE(c.id(10, 2), c.id(10, 4));
  EXPECT_EQ(c.list[4].maxX, 29);
  EXPECT_EQ(c.list[4].maxY, 27);
  EXPECT_EQ(connectedComponents(Binary(7, 7, 1)).list.size(), 1u);
  EXPECT_EQ(connectedComponents(Binary(7, 7, 0)).list.size(), 0u);
  // Checkerboard: all 8-connected.
  Binary chk(9, 9);
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) chk(i, j) = (i + j) % 2;
  EXPECT_EQ(connectedComponents(chk).list.size(), 1u);
}

TEST(Components, SizeFilterAndLabels) {
  Binary b(300, 200, 0);
  auto rect = [&](int x0, int y0, int w, int h) {
    for (int j = y0; j < y0 + h; ++j)
      for (int i = x0; i < x0 + w; ++i) b(i, j) = 1;
  };
  rect(10, 10, 30, 30);   // kept: 30×30, away from the borders
  rect(60, 10, 15, 40);   // dropped: 15 wide
  rect(0, 60, 30, 30);    // dropped: touches the border
  rect(50, 100, 120, 8);  // kept: wider than 100
  rect(200, 10, 40, 40);  // kept
  LabelOptions o;
  o.erode = false;
  ExemplarLabels L = exemplarLabels(b, o);
  EXPECT_EQ(L.components.list.size(), 5u);
  EXPECT_EQ(L.keptCount, 3);
  EXPECT_EQ(L.nLabels, 3);
  EXPECT_EQ(L.label(65, 20), 0u);
  EXPECT_EQ(L.label(5, 70), 0u);
  EXPECT_EQ(L.label(0, 0), 0u);
  std::vector<uint32_t> got = {L.label(20, 20), L.label(100, 104), L.label(220, 30)};
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<uint32_t>{1, 2, 3}));  // one distinct label each
  // Deterministic, seed-dependent, and with nLabels > 0 in [1, nLabels].
  EXPECT_EQ(exemplarLabels(b, o).label.data, L.label.data);
  o.nLabels = 4;
  for (uint32_t seed = 0; seed < 20; ++seed) {
    o.seed = seed;
    const ExemplarLabels q = exemplarLabels(b, o);
    for (uint32_t v : q.label.data) EXPECT_LE(v, 4u);
    EXPECT_GE(q.label(20, 20), 1u);
  }
  // Erosion first (the default): a 1-pixel bridge no longer merges two blobs.
  Binary two(120, 60, 0);
  for (int j = 10; j < 50; ++j)
    for (int i = 10; i < 110; ++i)
      if (i < 50 || i >= 70 || j == 30) two(i, j) = 1;
  LabelOptions noErode;
  noErode.erode = false;
  EXPECT_EQ(exemplarLabels(two, noErode).keptCount, 1);
  const ExemplarLabels e = exemplarLabels(two);
  EXPECT_EQ(e.keptCount, 2);
  EXPECT_NE(e.label(10, 10), 0u);  // the eroded-away rim gets the label back (3×3 dilation)
  EXPECT_NE(e.label(10, 10), e.label(109, 49));
}

// ---------------------------------------------------------------------------------------------
// structure make

TEST(StructureMake, OtsuAndTwoMeansOnBimodal) {
  std::mt19937 rng(3);
  std::normal_distribution<float> dark(0.2f, 0.05f), bright(0.75f, 0.05f);
  Grid<float> lum(128, 128);
  for (int j = 0; j < 128; ++j)
    for (int i = 0; i < 128; ++i) {
      const bool disc = (i - 64) * (i - 64) + (j - 64) * (j - 64) < 30 * 30;  // ~17 % bright
      lum(i, j) = std::clamp(disc ? bright(rng) : dark(rng), 0.0f, 1.0f);
    }
  for (ThresholdMethod m : {ThresholdMethod::Otsu, ThresholdMethod::KMeans}) {
    const float t = m == ThresholdMethod::Otsu ? otsuThreshold(lum) : twoMeansThreshold(lum);
    EXPECT_GT(t, 0.35f);
    EXPECT_LT(t, 0.6f);
    const MadeStructure s = makeStructure(lum, options(m));
    EXPECT_TRUE(s.brightIsForeground);  // the disc is the minority
    EXPECT_EQ(s.structure(64, 64), 1);
    EXPECT_EQ(s.structure(2, 2), 0);
    EXPECT_NEAR(s.foregroundFraction, M_PI * 900 / (128.0 * 128.0), 0.01);
    const MadeStructure inv = makeStructure(lum, options(m, ForegroundClass::Minority, true));
    EXPECT_EQ(inv.structure(64, 64), 0);
    EXPECT_EQ(makeStructure(lum, options(m, ForegroundClass::Dark)).structure(64, 64), 0);
  }
}

TEST(StructureMake, CleanRemovesSpecksSmallerThanRadius) {
  Binary b(100, 100, 0);
  for (int j = 0; j < 100; ++j)
    for (int i = 0; i < 100; ++i) {
      if ((i - 30) * (i - 30) + (j - 30) * (j - 30) <= 12 * 12) b(i, j) = 1;  // big disc
      if (i % 10 == 2 && j % 10 == 7 && i > 50) b(i, j) = b(i + 1, j) = 1;  // 2×1 specks
    }
  b(30, 30) = 0;  // a pinhole in the disc
  const Binary c = cleanStructure(b, 3);
  EXPECT_EQ(c(30, 30), 1);  // closed
  for (int j = 0; j < 100; ++j)
    for (int i = 51; i < 100; ++i) EXPECT_EQ(c(i, j), 0) << i << "," << j;
  EXPECT_EQ(c(30, 20), 1);
  EXPECT_EQ(cleanStructure(b, 0).data, b.data);
}

TEST(StructureMake, GravelPhoto) {
  const Grid<float> lum = loadLuminance(kData / "exemplars/cc0/gravel.png");
  const int R = 2;
  for (ThresholdMethod m : {ThresholdMethod::Otsu, ThresholdMethod::KMeans}) {
    const MadeStructure raw = makeStructure(lum, options(m));
    const MadeStructure s = makeStructure(lum, options(m, ForegroundClass::Minority, false, R));
    std::printf("[gravel] %s: threshold %.4f, %s foreground, fraction %.3f (cleaned %.3f)\n",
                m == ThresholdMethod::Otsu ? "otsu" : "2-means", s.threshold,
                s.brightIsForeground ? "bright" : "dark", raw.foregroundFraction, s.foregroundFraction);
    EXPECT_GT(raw.foregroundFraction, 0.15);
    EXPECT_LE(raw.foregroundFraction, 0.5);  // the minority class
    EXPECT_GT(s.foregroundFraction, 0.1);
    // After the clean-up, every component away from the border holds a whole disk of radius R.
    int diskArea = 0;
    for (int dy = -R; dy <= R; ++dy)
      for (int dx = -R; dx <= R; ++dx) diskArea += dx * dx + dy * dy <= R * R;
    const Components c = connectedComponents(s.structure);
    const Components before = connectedComponents(raw.structure);
    EXPECT_LT(c.list.size(), before.list.size());
    for (const Component& k : c.list) {
      const bool nearBorder = k.minX < R || k.minY < R || k.maxX > lum.width - 1 - R || k.maxY > lum.height - 1 - R;
      if (!nearBorder) {
        EXPECT_GE(k.size, diskArea);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Guidance

TEST(Guidance, PercentileBandSemantics) {
  std::vector<float> sample(1000);
  for (int k = 0; k < 1000; ++k) sample[k] = float((k * 7919) % 1000) / 1000.0f;  // 0..0.999, shuffled
  sample.push_back(NAN);
  sample.push_back(INFINITY);
  const PercentileTable stats(sample);
  EXPECT_EQ(stats.size(), 1000u);
  EXPECT_EQ(stats.value(0.5), 0.499f);
  EXPECT_EQ(stats.value(0.0), -INFINITY);
  EXPECT_EQ(stats.value(1.0), 0.999f);
  EXPECT_EQ(stats.value(0.0005), 0.0f);
  const double t = 0.3;  // foreground fraction
  const float T = thresholdValue(stats, t);
  int fg = 0;
  for (int k = 0; k < 1000; ++k) fg += thresholdBinary(float(k) / 1000.0f, T);
  EXPECT_EQ(fg, 300);
  const Band band = chiBand(stats, t, 0.05);
  int in = 0, below = 0, above = 0;
  for (int k = 0; k < 1000; ++k) {
    const float f = float(k) / 1000.0f;
    if (band.contains(f)) {
      ++in;
      EXPECT_EQ(guidanceChi(f, band.lo, band.hi, 0.8f), 0.0f);
    } else {
      (f <= T ? below : above)++;
      EXPECT_EQ(guidanceChi(f, band.lo, band.hi, 0.8f), 0.8f);
    }
  }
  EXPECT_EQ(in, 100);  // 2ε·n, ε·n each side of the threshold
  EXPECT_EQ(below, 650);
  EXPECT_EQ(above, 250);
  EXPECT_TRUE(band.lo < T && T <= band.hi);
  const Band none = chiBand(stats, t, 0.0);
  for (int k = 0; k < 1000; ++k) EXPECT_FALSE(none.contains(float(k) / 1000.0f));
  const Band wide = chiBand(stats, t, 1.0);
  for (int k = 0; k < 1000; ++k) EXPECT_TRUE(wide.contains(float(k) / 1000.0f));
  EXPECT_FALSE(band.contains(NAN));
  EXPECT_EQ(thresholdBinary(NAN, T), 0u);
}

TEST(Guidance, LabelsAndDistanceCode) {
  EXPECT_EQ(labelFromValue(0.0f, 5), 1u);
  EXPECT_EQ(labelFromValue(0.2f, 5), 2u);
  EXPECT_EQ(labelFromValue(0.999f, 5), 5u);
  EXPECT_EQ(labelFromValue(1.0f, 5), 5u);
  EXPECT_EQ(labelFromValue(-0.3f, 5), 1u);
  EXPECT_EQ(labelFromValue(NAN, 5), 1u);
  EXPECT_EQ(labelFromValue(INFINITY, 5), 5u);
  EXPECT_EQ(guidanceLabel(false, 0.7f, 5), 0u);
  EXPECT_EQ(unitDistanceCode(32.0f, 32.0f, 0.1f), 1.0f);
  EXPECT_EQ(unitDistanceCode(-40.0f, 32.0f, 0.1f), 0.0f);
  EXPECT_EQ(unitDistanceCode(4.0f, 32.0f, 1.0f), 0.5625f);
  EXPECT_EQ(unitDistanceCode(-4.0f, 32.0f, 1.0f), 0.4375f);
  float prev = -1.0f;
  for (float d : {-32.f, -10.f, -2.f, -1.f, 1.f, 1.5f, 3.f, 20.f, 32.f}) {
    const float c = unitDistanceCode(d, 32.0f, 0.1f);
    EXPECT_GT(c, prev);
    EXPECT_EQ(c > 0.5f, d > 0.0f);
    prev = c;
  }
}

TEST(Guidance, ProceduralAndExemplarSidesAgree) {
  // A field whose threshold gives a disc; the procedural guidance and the exemplar guidance of
  // the same binary image have the same distance codes (same exact distance, same encoding).
  Grid<float> field(96, 96), ell(96, 96, 0.45f);
  for (int j = 0; j < 96; ++j)
    for (int i = 0; i < 96; ++i) field(i, j) = 1.0f - std::hypot(i - 48.0f, j - 48.0f) / 68.0f;
  const PercentileTable stats(field.data);
  const float T = thresholdValue(stats, 0.25);
  Binary b(96, 96);
  for (std::size_t k = 0; k < b.size(); ++k) b.data[k] = uint8_t(thresholdBinary(field.data[k], T));
  GuidanceParams p;
  p.nLabels = 4;
  p.chi = 0.9f;
  p.band = chiBand(stats, 0.25, 0.02);
  const Grid<GuidancePixel> g = proceduralGuidance(field, ell, jfaSignedDistance(b, {}), p);
  ExemplarGuidanceOptions eo;
  eo.majority = false;
  eo.labels.erode = false;
  const ExemplarGuidance ex = exemplarGuidance(b, eo);
  ASSERT_EQ(ex.labels.keptCount, 1);
  int sameCode = 0, band = 0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    sameCode += g.data[k].code == ex.guidance.data[k].code;
    band += g.data[k].chi == 0.0f;
    EXPECT_EQ(g.data[k].label, b.data[k] ? 2u : 0u);
    EXPECT_EQ(ex.guidance.data[k].label, b.data[k] ? 1u : 0u);
  }
  EXPECT_GE(sameCode, int(0.995 * g.size()));
  EXPECT_NEAR(band, 0.04 * g.size(), 0.005 * g.size());
  EXPECT_EQ(g(48, 48).chi, 0.9f);
}

TEST(Guidance, ExemplarCells) {
  const Binary s = loadStructure(kData / "exemplars/cells/structure.png");
  const ExemplarGuidance ex = exemplarGuidance(s);
  std::printf("[cells] %zu components, %d kept, nLabels %d\n", ex.labels.components.list.size(),
              ex.labels.keptCount, ex.labels.nLabels);
  EXPECT_GT(ex.labels.keptCount, 3);
  for (std::size_t k = 0; k < s.size(); ++k) {
    EXPECT_EQ(ex.guidance.data[k].code > 0.5f, ex.structure.data[k] != 0);
    if (!ex.structure.data[k]) {
      EXPECT_EQ(ex.guidance.data[k].label, 0u);
    }
  }
}

TEST(Guidance, RawThresholdEqualsReferenceBinary) {
  // REF's remap + percentile threshold (pptbf::binaryAt) is one raw threshold value.
  int files = 0;
  for (const char* name : {"cells/111357_seg_scrop_pptbf_params.txt", "maps/TexturesCom_RockMossy0052_2_M_seg_scrop_pptbf_params.txt",
                           "tilings/TexturesCom_FloorsPortuguese0052_S_seg_scrop_pptbf_params.txt"}) {
    const fs::path path = fs::path(SPT_SOURCE_DIR) / "presets" / name;
    if (!fs::exists(path)) continue;
    const spt::pptbf::Params params = spt::pptbf::loadParams(path);
    spt::pptbf::Window w;
    w.width = w.height = 64;
    w.scale = 400.0 / 64.0;
    std::vector<float> field = spt::pptbf::renderField(params, w);
    field[5] = NAN;
    field[6] = INFINITY;
    const spt::pptbf::ThresholdStats st = spt::pptbf::computeThresholdStats(field, params.threshold);
    const float T = rawThreshold(st);
    int fg = 0;
    for (float v : field) {
      ASSERT_EQ(spt::pptbf::binaryAt(v, st), thresholdBinary(v, T) != 0) << name << " v=" << v;
      fg += thresholdBinary(v, T);
    }
    for (float v : {T, std::nextafter(T, INFINITY), std::nextafter(T, -INFINITY), 0.0f, -1.0f, 1e30f})
      EXPECT_EQ(spt::pptbf::binaryAt(v, st), thresholdBinary(v, T) != 0) << v;
    EXPECT_GT(fg, 0);
    ++files;
  }
  EXPECT_GE(files, 1);
}

TEST(StructureMake, FileRoundTrip) {
  const fs::path out = fs::temp_directory_path() / ("spt-structure-" + std::to_string(::getpid()) + ".png");
  const MadeStructure made = makeStructureFile(kData / "exemplars/cc0/gravel.png", out, options(ThresholdMethod::Otsu, ForegroundClass::Minority, false, 1));
  const Binary back = readStructure(out);
  fs::remove(out);
  EXPECT_EQ(back.width, 512);
  EXPECT_EQ(back.data, made.structure.data);  // same orientation and values after the round trip
  const Binary rgba = readStructure(kData / "exemplars/asphalt/structure.png");
  EXPECT_EQ(rgba.width, 512);
  std::size_t fg = 0;
  for (uint8_t v : rgba.data) fg += v;
  EXPECT_GT(fg, 0u);
  EXPECT_LT(fg, rgba.size());
}
