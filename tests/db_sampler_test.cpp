// The structure database's sampler (estimator/sampler.h): deterministic per index whatever the
// call order, exact category shares per stratum block, valid parameters, the published files and
// their perturbations kept out, and a fingerprint that changes with any change of the output
// (which must come with a new kSamplerVersion).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "engine/io/presets.h"
#include "estimator/sampler.h"

using namespace spt;
using namespace spt::estimator;

namespace {

std::string key(const Sample& s) {
  char buf[96];
  std::snprintf(buf, sizeof buf, " %.17g %.17g %d %d", s.window.ox, s.window.oy, s.window.width, s.window.height);
  return s.params.toText() + buf;
}

uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

TEST(DbSampler, SameSampleForAnIndexWhateverTheCallOrder) {
  std::vector<uint64_t> idx;
  for (uint64_t i = 0; i < 600; ++i) idx.push_back(i * 7919 % 5000);
  std::vector<std::string> forward;
  for (uint64_t i : idx) forward.push_back(key(sampleAt(kDefaultSeed, i)));
  std::vector<size_t> order(idx.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  for (size_t k : order) EXPECT_EQ(key(sampleAt(kDefaultSeed, idx[k])), forward[k]) << "index " << idx[k];
  // Another seed gives other samples.
  int differ = 0;
  for (uint64_t i = 0; i < 50; ++i) differ += key(sampleAt(2, i)) != key(sampleAt(kDefaultSeed, i));
  EXPECT_EQ(differ, 50);
}

TEST(DbSampler, FingerprintOfTheFirstSamples) {
  // Changing what sampleAt returns changes every database's parameters: bump kSamplerVersion
  // (databases of the old version are then refused) and update this value.
  uint64_t h = 1469598103934665603ull;
  for (uint64_t i = 0; i < 200; ++i) h = fnv1a(key(sampleAt(kDefaultSeed, i)), h);
  EXPECT_EQ(kSamplerVersion, 1u);
  EXPECT_EQ(h, 1412449060181209062ull) << "sampler output changed: bump kSamplerVersion; new fingerprint " << h;
}

TEST(DbSampler, EveryStratumBlockHoldsEveryCategoryOnce) {
  for (uint64_t block : {0ull, 1ull, 77ull}) {
    std::map<std::tuple<int, int, int>, int> combos;
    std::map<int, int> tilings, mixtures, shapes;
    for (uint64_t r = 0; r < uint64_t(kStrataBlock); ++r) {
      const Sample s = sampleAt(kDefaultSeed, block * kStrataBlock + r);
      const auto& p = s.params;
      tilings[p.tilingType()]++;
      mixtures[p.featureMixture()]++;
      shapes[p.windowShape()]++;
      combos[{p.tilingType(), p.featureMixture(), p.windowShape()}]++;
      const auto allowed = allowedShapes(p.featureMixture());
      EXPECT_NE(std::find(allowed.begin(), allowed.end(), p.windowShape()), allowed.end());
    }
    ASSERT_EQ(tilings.size(), 18u);
    for (const auto& [t, n] : tilings) EXPECT_EQ(n, kStrataBlock / 18) << "tiling " << t;
    ASSERT_EQ(mixtures.size(), 6u);
    for (const auto& [m, n] : mixtures) EXPECT_EQ(n, kStrataBlock / 6) << "mixture " << m;
    ASSERT_EQ(shapes.size(), 4u);
    // Shape 0: 4 of the 6 mixtures, a quarter of their slots; shapes 1–3 get the rest evenly.
    EXPECT_EQ(shapes[0], kStrataBlock / 6);
    for (int s = 1; s < 4; ++s) EXPECT_EQ(shapes[s], (kStrataBlock - kStrataBlock / 6) / 3) << "shape " << s;
    // Every (tiling, mixture, allowed shape) combination occurs.
    EXPECT_EQ(combos.size(), size_t(18 * (4 * 4 + 2 * 3)));
  }
}

TEST(DbSampler, ParametersAreValidAndCoverTheRanges) {
  double minR = 1e9, maxR = 0, maxA0 = 0, maxAspect = 0;
  int turbulent = 0, rotated = 0, stretched = 0, attemptsAboveOne = 0;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    const Sample s = sampleAt(kDefaultSeed, uint64_t(i));
    EXPECT_NO_THROW(s.params.validate("sample"));
    const auto& p = s.params;
    minR = std::min(minR, double(p.resolution()));
    maxR = std::max(maxR, double(p.resolution()));
    maxA0 = std::max(maxA0, double(p.turbulenceAmplitude()));
    maxAspect = std::max(maxAspect, double(p.aspectRatio()));
    turbulent += p.turbulenceAmplitude() > 0;
    rotated += p.rotation() != 0;
    stretched += p.aspectRatio() != 1;
    attemptsAboveOne += s.attempts > 1;
    EXPECT_EQ(s.window.width, kImageSize);
    EXPECT_EQ(s.window.scale, 1.0);
    EXPECT_EQ(s.window.ox, std::floor(s.window.ox));
  }
  EXPECT_LE(minR, 7);
  EXPECT_GE(maxR, 135);
  EXPECT_GT(maxA0, 0.05);
  EXPECT_GT(maxAspect, 3.5);
  EXPECT_NEAR(double(turbulent) / n, 0.65, 0.05);
  EXPECT_NEAR(double(rotated) / n, 0.75, 0.05);
  EXPECT_NEAR(double(stretched) / n, 0.6, 0.05);
  EXPECT_EQ(attemptsAboveOne, 0);  // random draws are never near a published file in practice
}

TEST(DbSampler, PublishedFilesAndTheirPerturbationsAreRecognized) {
  std::mt19937 rng(3);
  int files = 0;
  for (const io::PresetEntry& e : io::presets()) {
    pptbf::Params p = pptbf::parseParams(e.text, e.name);
    ASSERT_TRUE(nearPublished(p).has_value()) << e.name;
    // Any resolution (the scale is free at estimation), and every parameter moved a little.
    p.p[2] = float(std::max(1, int(p.p[2]) * 2));
    p.p[5] *= 2.0f;  // the amplitude follows the cell size: still the same relative distortion
    std::uniform_real_distribution<float> jiggle(-0.02f, 0.02f);
    for (int i : {1, 10, 13, 17, 22, 24, 26}) p.p[size_t(i)] = std::clamp(p.p[size_t(i)] + jiggle(rng), 0.0f, 1.0f);
    EXPECT_TRUE(nearPublished(p).has_value()) << e.name << " perturbed";
    ++files;
  }
  EXPECT_EQ(files, 147);
  // A published file's mixture 0 → 5 (the same constant feature) is still that file.
  for (const io::PresetEntry& e : io::presets()) {
    pptbf::Params p = pptbf::parseParams(e.text, e.name);
    if (p.featureMixture() != 0) continue;
    p.p[15] = 5;
    EXPECT_TRUE(nearPublished(p).has_value()) << e.name;
    break;
  }
}

TEST(DbSampler, NoSampleIsNearAPublishedFile) {
  // The databases are judged on real structures the published files were fitted to: none of the
  // first 20000 samples is within the margin of one (the sampler redraws those that are).
  double closest = 1.0;
  for (uint64_t i = 0; i < 20000; ++i) {
    const Sample s = sampleAt(kDefaultSeed, i);
    const double d = publishedDistance(s.params);
    ASSERT_GE(d, kPublishedMargin) << "sample " << i;
    closest = std::min(closest, d);
  }
  RecordProperty("closest_published_distance", std::to_string(closest));
}

TEST(DbSampler, HeldOutWindowsDifferFromTheDatabaseWindow) {
  for (uint64_t i = 0; i < 100; ++i) {
    const pptbf::Window a = sampleAt(kDefaultSeed, i).window, b = windowAt(kDefaultSeed, i, 1);
    EXPECT_TRUE(a.ox != b.ox || a.oy != b.oy);
    EXPECT_EQ(windowAt(kDefaultSeed, i, 1).ox, b.ox);
  }
}
