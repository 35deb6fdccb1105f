// Structure descriptors on the device (estimator/descriptor_pass.h, shaders/db_*.comp) = the plain
// C++ reference (estimator/descriptor.cpp) byte for byte, on random images of awkward sizes and on
// the database's own PPTBF binaries; and the descriptor tells scale, orientation, coverage and
// shape apart.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimator/descriptor.h"
#include "estimator/descriptor_pass.h"
#include "estimator/sampler.h"
#include "estimator/structure_batch.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::estimator;

namespace {

PackedImage randomImage(std::mt19937& rng, int w, int h, double p, int blob) {
  // Blobs of `blob` pixels so that long runs and correlations exist.
  std::vector<uint8_t> px(size_t(w) * h);
  std::bernoulli_distribution on(p);
  const int bw = (w + blob - 1) / blob, bh = (h + blob - 1) / blob;
  std::vector<uint8_t> cells(size_t(bw) * bh);
  for (auto& c : cells) c = on(rng);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) px[size_t(y) * w + x] = cells[size_t(y / blob) * bw + x / blob] ^ (on(rng) && on(rng));
  return packBinary(px, w, h);
}

double l2(const DescriptorDesign& d, const DescriptorValue& a, const DescriptorValue& b) {
  std::vector<float> fa(size_t(d.bytes())), fb(size_t(d.bytes()));
  d.toIndexSpace(a.bytes.data(), fa.data());
  d.toIndexSpace(b.bytes.data(), fb.data());
  double s = 0;
  for (size_t i = 0; i < fa.size(); ++i) s += double(fa[i] - fb[i]) * (fa[i] - fb[i]);
  return std::sqrt(s);
}

}  // namespace

TEST(DbDescriptor, ChordBins) {
  EXPECT_EQ(chordBin(1), 0);
  EXPECT_EQ(chordBin(2), 1);
  EXPECT_EQ(chordBin(3), 2);
  EXPECT_EQ(chordBin(5), 3);
  EXPECT_EQ(chordBin(6), 4);
  EXPECT_EQ(chordBin(16), 7);
  EXPECT_EQ(chordBin(63), 10);
  EXPECT_EQ(chordBin(64), 11);
  EXPECT_EQ(chordBin(1000), 11);
}

TEST(DbDescriptor, TilesCoverTheImage) {
  EXPECT_EQ(tilesFor(100, 90, 128).size(), 1u);
  const auto t = tilesFor(300, 128, 128);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].x0, 0);
  EXPECT_EQ(t[2].x0 + t[2].width, 300);
  EXPECT_EQ(tilesFor(2048, 2048, 128).size(), 256u);
}

TEST(DbDescriptor, DeviceEqualsReferenceOnRandomImages) {
  vk::Context& ctx = test::gpu();
  std::mt19937 rng(11);
  std::vector<PackedImage> images;
  // Widths off the 32-bit word grid, smaller than a tile, several tiles, one very thin.
  const std::pair<int, int> sizes[] = {{128, 128}, {77, 128}, {33, 40}, {300, 170}, {129, 257}, {31, 9}, {200, 64}};
  int k = 0;
  for (const auto& [w, h] : sizes) {
    images.push_back(randomImage(rng, w, h, 0.2 + 0.1 * (k % 7), 1 + k % 9));
    ++k;
  }
  images.push_back(packBinary(std::vector<uint8_t>(64 * 64, 0), 64, 64));  // empty
  images.push_back(packBinary(std::vector<uint8_t>(64 * 48, 1), 64, 48));  // full
  for (DescriptorId id : allDescriptors()) {
    const DescriptorDesign& d = descriptorDesign(id);
    const std::vector<DescriptorValue> dev = describeOnDevice(ctx, d, kImageSize, images);
    ASSERT_EQ(dev.size(), images.size());
    for (size_t i = 0; i < images.size(); ++i) {
      const DescriptorValue ref = referenceDescribe(d, images[i], kImageSize);
      EXPECT_EQ(dev[i].bytes, ref.bytes) << d.name << " image " << i;
      EXPECT_EQ(dev[i].foreground, ref.foreground) << d.name << " image " << i;
      EXPECT_EQ(dev[i].pixels, ref.pixels) << d.name << " image " << i;
    }
  }
  test::expectNoValidationErrors();
}

TEST(DbDescriptor, DeviceEqualsReferenceOnDatabaseStructures) {
  vk::Context& ctx = test::gpu();
  const DescriptorDesign& d = descriptorDesign(kDefaultDescriptor);
  std::vector<StructureItem> items;
  for (uint64_t i = 0; i < 12; ++i) {
    const Sample s = sampleAt(kDefaultSeed, i * 97);
    items.push_back({s.params, s.window});
  }
  StructureBatch sb(ctx, d, kImageSize, int(items.size()), {0.2f, 0.5f, 0.8f}, true);
  const StructureResult r = sb.run(items);
  ASSERT_EQ(r.descriptors.size(), items.size() * 3);
  ASSERT_EQ(r.binaries.size(), items.size() * 3);
  int nearLevel = 0;
  for (size_t i = 0; i < r.descriptors.size(); ++i) {
    const DescriptorValue ref = referenceDescribe(d, r.binaries[i], kImageSize);
    EXPECT_EQ(r.descriptors[i].bytes, ref.bytes) << "image " << i;
    EXPECT_EQ(r.descriptors[i].foreground, ref.foreground);
    const double level = (i % 3 == 0) ? 0.2 : (i % 3 == 1) ? 0.5 : 0.8;
    nearLevel += std::fabs(r.descriptors[i].coverage() - level) < 0.05;
  }
  // REF's percentile threshold puts most binaries near their foreground fraction.
  EXPECT_GE(nearLevel, int(r.descriptors.size()) * 2 / 3);
  test::expectNoValidationErrors();
}

TEST(DbDescriptor, TellsScaleOrientationCoverageAndShapeApart) {
  vk::Context& ctx = test::gpu();
  // A stretched, rotated structure (bricks) and its variations; "same" = the same parameters at
  // another place of the plane. Each variation must be farther than the same structure elsewhere.
  pptbf::Params base = sampleAt(kDefaultSeed, 0).params;
  base.p = {4, 0.1f, 12, 0.15f, 2.5f, 0, 0, 1, 1, 2, 0, 2, 0, 1, 1, 0, 2, 0, 0, 1, 1, 4, 0.2f, 0, 0, 1, 0, 0};
  auto with = [&](int i, float v) {
    pptbf::Params p = base;
    p.p[size_t(i)] = v;
    return p;
  };
  const pptbf::Window w0{1000, 2000, 1, kImageSize, kImageSize}, w1{53000, 9000, 1, kImageSize, kImageSize};
  std::vector<StructureItem> items = {{base, w0}, {base, w1}, {with(2, 24), w1}, {with(3, 0.65f), w1},
                                      {with(0, 6), w1}, {with(4, 1.0f), w1}};
  for (DescriptorId id : allDescriptors()) {
    const DescriptorDesign& d = descriptorDesign(id);
    StructureBatch sb(ctx, d, kImageSize, int(items.size()), {0.5f, 0.8f});
    const StructureResult r = sb.run(items);
    auto at = [&](size_t item, int level) { return r.descriptors[item * 2 + size_t(level)]; };
    const double same = l2(d, at(0, 0), at(1, 0));
    std::printf("%s: same %.3f, scale %.3f, rotation %.3f, coverage %.3f, tiling %.3f, stretch %.3f\n", d.name.c_str(), same,
                l2(d, at(0, 0), at(2, 0)), l2(d, at(0, 0), at(3, 0)), l2(d, at(0, 0), at(0, 1)), l2(d, at(0, 0), at(4, 0)),
                l2(d, at(0, 0), at(5, 0)));
    // Every design separates them; the default one by a wider margin.
    const double m = id == kDefaultDescriptor ? 2.5 : 1.5;
    EXPECT_GT(l2(d, at(0, 0), at(2, 0)), m * same) << d.name << ": scale ×2";
    EXPECT_GT(l2(d, at(0, 0), at(3, 0)), m * same) << d.name << ": rotated by π/2";
    EXPECT_GT(l2(d, at(0, 0), at(0, 1)), m * same) << d.name << ": coverage 50 % → 80 %";
    EXPECT_GT(l2(d, at(0, 0), at(4, 0)), m * same) << d.name << ": irregular cells";
    EXPECT_GT(l2(d, at(0, 0), at(5, 0)), m * same) << d.name << ": no X stretch";
  }
  test::expectNoValidationErrors();
}
