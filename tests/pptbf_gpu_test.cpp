// The GPU PPTBF (shaders/pptbf.comp through PptbfPass / FieldRenderer) on lavapipe, with the
// validation layer: the acceptance test against the reference implementation's images for all
// 147 published files, agreement with the C++ reference, seamless windows, tiles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/reference.h"
#include "engine/pptbf/warm_up.h"
#include "engine/io/presets.h"
#include "engine/vk/sequence.h"
#include "engine/vk/buffer.h"
#include "support/gpu_env.h"
#include "support/pptbf_fixtures.h"

using namespace spt;
using namespace spt::pptbf;

namespace {

// Files whose binary differs from REF's because of a documented fix (README, "Deliberate
// differences"): the h[100] read (Fur0005) and the periodic negative seed keys (the others).
const std::set<std::string> kChangedByFixes = {
    "lines/TexturesCom_Fur0005_1_M_seg_scrop",
    "cells/bark56_seg_scrop",
    "cells/TexturesCom_MetalBare0150_2_S_seg_scrop",
    "dots/TexturesCom_Snow0065_2_S_seg_scrop",
    "dots/TexturesCom_Snow0067_2_S_seg_scrop",
    "dots/animalskin_seg_scrop",
    "dots/hair4_324_seg_scrop",
};

struct Agreement {
  double binaryEqual = 0, fieldWithin1 = 0;
};

Agreement compareWithReference(const test::PresetFile& f, const FieldImage& img) {
  int W = 0, H = 0;
  std::vector<uint8_t> refField, refBinary;
  EXPECT_TRUE(test::loadGrey(f.field, W, H, refField)) << f.field;
  EXPECT_TRUE(test::loadGrey(f.binary, W, H, refBinary)) << f.binary;
  const Params params = loadParams(f.params);
  const ThresholdStats st = computeThresholdStats(img.value, params.threshold);
  size_t eqB = 0, eqF = 0;
  const size_t n = size_t(W) * H;
  for (size_t k = 0; k < n; ++k) {
    eqB += (binaryAt(img.value[k], st) ? 255 : 0) == refBinary[k];
    eqF += std::abs(int(fieldByte(img.value[k], st)) - int(refField[k])) <= 1;
  }
  return {100.0 * eqB / n, 100.0 * eqF / n};
}

std::string matchName(const std::string& name) { return kChangedByFixes.count(name) ? name : ""; }

}  // namespace

// Acceptance of the foundation issue: `spt render`'s engine (FieldRenderer, default options)
// reproduces REF's 400x400 images for the published files.
TEST(PptbfGpu, PublishedFilesMatchReferenceImages) {
  vk::Context& ctx = test::gpu();
  FieldRenderer renderer(ctx);
  const auto files = test::presetFiles();
  ASSERT_FALSE(files.empty());
  int atLeast999 = 0;
  std::vector<std::pair<double, std::string>> worst;
  std::printf("%-62s %10s %10s\n", "file", "binary %", "field±1 %");
  for (const auto& f : files) {
    const Params params = loadParams(f.params);
    const FieldImage img = renderer.render(params, Window{}, false);
    const Agreement a = compareWithReference(f, img);
    std::printf("%-62s %10.3f %10.3f\n", f.name.c_str(), a.binaryEqual, a.fieldWithin1);
    atLeast999 += a.binaryEqual >= 99.9;
    worst.emplace_back(a.binaryEqual, f.name);
    if (matchName(f.name).empty()) {
      EXPECT_GE(a.binaryEqual, 99.0) << f.name;
      EXPECT_GE(a.fieldWithin1, 99.0) << f.name;
    }
  }
  std::sort(worst.begin(), worst.end());
  std::printf("\n%d of %zu files have >= 99.9 %% of binary pixels equal; worst five:\n", atLeast999,
              files.size());
  for (size_t i = 0; i < std::min<size_t>(5, worst.size()); ++i)
    std::printf("  %-60s %.3f %%%s\n", worst[i].second.c_str(), worst[i].first,
                matchName(worst[i].second).empty() ? "" : "  (documented fix)");
  if (files.size() == 147) {
    EXPECT_GE(atLeast999, 140);
  }
  test::expectNoValidationErrors();
}

// With REF's own (undefined) negative-key conversion the files changed by that fix match too.
TEST(PptbfGpu, ReferenceNegativeKeysReproduceTheFilesChangedByTheFix) {
  vk::Context& ctx = test::gpu();
  FieldRenderer renderer(ctx);
  for (const auto& f : test::presetFiles()) {
    if (matchName(f.name).empty() || f.name.find("Fur0005") != std::string::npos) continue;
    const FieldImage img = renderer.render(loadParams(f.params), Window{}, false, {}, NegativeKeys::Reference);
    const Agreement a = compareWithReference(f, img);
    EXPECT_GE(a.binaryEqual, 99.9) << f.name;
    EXPECT_GE(a.fieldWithin1, 99.0) << f.name;
  }
  test::expectNoValidationErrors();
}

// GPU against the C++ reference on files covering every tiling, window shape and mixture.
TEST(PptbfGpu, AgreesWithCppReference) {
  vk::Context& ctx = test::gpu();
  FieldRenderer renderer(ctx);
  std::map<std::string, test::PresetFile> byKey;  // one file per (tiling, shape, mixture)
  for (const auto& f : test::presetFiles()) {
    const Params p = loadParams(f.params);
    const std::string key = std::to_string(p.tilingType()) + "/" + std::to_string(p.windowShape()) +
                            "/" + std::to_string(p.featureMixture());
    byKey.emplace(key, f);
  }
  double worstRel = 0;
  size_t total = 0, exact = 0, far = 0;
  const Window w{37.0, -12.0, 1.0, 96, 80};
  for (const auto& [key, f] : byKey) {
    const Params p = loadParams(f.params);
    const FieldImage gpu = renderer.render(p, w, true);
    std::vector<float> labels;
    RenderOptions o;
    const std::vector<float> cpu = renderField(p, w, &labels, o);
    float maxV = 0;
    for (float v : cpu) maxV = std::max(maxV, v);
    for (size_t k = 0; k < cpu.size(); ++k) {
      const double d = std::fabs(double(gpu.value[k]) - double(cpu[k]));
      const double rel = d / std::max(1e-6f, maxV);
      ++total;
      exact += gpu.value[k] == cpu[k];
      far += rel > 1e-3;
      worstRel = std::max(worstRel, rel);
    }
  }
  std::printf("GPU vs C++ reference: %zu files, %zu pixels, %.3f %% bit-exact, %.4f %% beyond 1e-3 of the max, worst %.3g\n",
              byKey.size(), total, 100.0 * exact / total, 100.0 * far / total, worstRel);
  // Tolerance: lavapipe's transcendentals differ from glibc's by a few ulp, which moves values by
  // ~1e-6 relative and, rarely, flips a discrete choice (cell border march, kernel count).
  EXPECT_LE(double(far) / total, 0.005);
  test::expectNoValidationErrors();
}

// A window rendered alone gives exactly the pixels of the same window cut from a larger one.
TEST(PptbfGpu, WindowsAreSeamlessCutsEvenFarFromTheOrigin) {
  vk::Context& ctx = test::gpu();
  FieldRenderer renderer(ctx);
  for (const char* name : {"cells/stones_seg_scrop", "grains/whiteash_seg_scrop",
                           "cells/TexturesCom_GravelCobble0027_2_S_seg_scrop"}) {
    const auto files = test::presetFiles();
    auto it = std::find_if(files.begin(), files.end(), [&](const auto& f) { return f.name == name; });
    if (it == files.end()) continue;
    const Params p = loadParams(it->params);
    const double cell = p.resolution();
    for (double ox : {0.0, -700.0, 1e6 * cell}) {
      for (double oy : {0.0, -1e6 * cell, 333.0}) {
        const Window big{ox, oy, 1.0, 160, 120};
        const Window small{ox + 50, oy + 30, 1.0, 64, 48};
        const FieldImage a = renderer.render(p, big, true);
        const FieldImage b = renderer.render(p, small, true);
        for (int j = 0; j < small.height; ++j)
          for (int i = 0; i < small.width; ++i) {
            ASSERT_EQ(b.value[i + j * small.width], a.value[(i + 50) + (j + 30) * big.width])
                << name << " at " << ox << "," << oy << " pixel " << i << "," << j;
            ASSERT_EQ(b.label[i + j * small.width], a.label[(i + 50) + (j + 30) * big.width]);
          }
        const test::FieldShape s = test::fieldShape(a.value, big.width, big.height);
        EXPECT_GT(s.variance, 1e-5) << name << " far window is constant at " << ox << "," << oy;
        EXPECT_GT(s.autocorr, 0.5) << name << " far window is noise at " << ox << "," << oy;
      }
    }
  }
  test::expectNoValidationErrors();
}

// Tiles of any size give the same pixels as one dispatch.
TEST(PptbfGpu, TilesGiveTheSamePixels) {
  vk::Context& ctx = test::gpu();
  const Params p = loadParams(test::presetFiles().front().params);
  const Window w{-20.0, 15.0, 1.5, 200, 136};
  PptbfPass pass(ctx, w.width, w.height);
  pass.setParams(p);
  std::vector<float> one(size_t(w.width) * w.height), tiled(one.size());
  vk::Buffer read(ctx, one.size() * sizeof(float), vk::MemoryUse::Readback);
  auto run = [&](std::vector<float>& out) {
    ctx.submit([&](vk::Sequence& cmd) {
      pass.record(cmd, w);
      vk::recordCopy(cmd, pass.field(), read, out.size() * sizeof(float));
      vk::transferBarrier(cmd);
    });
    std::copy_n(static_cast<const float*>(read.mapped()), out.size(), out.data());
  };
  pass.setTileSize(w.width, w.height);
  run(one);
  pass.setTileSize(24, 40);  // not multiples of the 8x8 work group, nor of the window
  run(tiled);
  EXPECT_EQ(one, tiled);
  test::expectNoValidationErrors();
}

// The per-key point-set cache (point_cache.h), the border cache and the passes specialized to
// the file (cache-only with its fix-up pass, in place) are a pure speed-up: with them and with
// the general shader alone, every tiling gives the same floats, in windows across block borders, far from the origin, rotated
// or not; and it really is used for ordinary windows (else this test would compare a path
// with itself).
TEST(PptbfGpu, PointSetCacheNeverChangesAPixel) {
  vk::Context& ctx = test::gpu();
  // One published file per tiling id, one with a cellular window (the border cache) where the
  // tiling has one.
  std::map<int, test::PresetFile> byTiling;
  for (const auto& f : test::presetFiles()) {
    const Params p = loadParams(f.params);
    auto it = byTiling.find(p.tilingType());
    if (it == byTiling.end()) byTiling.emplace(p.tilingType(), f);
    else if (p.windowBlend() != 0.0f && loadParams(it->second.params).windowBlend() == 0.0f) it->second = f;
  }
  ASSERT_GE(byTiling.size(), 10u);
  const int W = 72, H = 40;
  PptbfPass pass(ctx, W, H);
  vk::Buffer read(ctx, size_t(W) * H * 2 * sizeof(float), vk::MemoryUse::Readback);
  auto render = [&](const Window& w, bool cache, bool specialized = true) {
    pass.setPointCacheEnabled(cache, true);  // small windows: the caches would be skipped
    pass.setSpecialized(specialized);
    const size_t n = size_t(w.width) * w.height;
    ctx.submit([&](vk::Sequence& cmd) {
      pass.record(cmd, w);
      vk::recordCopy(cmd, pass.field(), read, n * sizeof(float));
      VkBufferCopy region{0, n * sizeof(float), n * sizeof(float)};
      vkCmdCopyBuffer(cmd, pass.label().handle(), read.handle(), 1, &region);
      vk::transferBarrier(cmd);
    });
    const float* p = static_cast<const float*>(read.mapped());
    return std::vector<float>(p, p + 2 * n);
  };
  int cached = 0, cases = 0, bordered = 0, cellular = 0, fixedUp = 0;
  for (const auto& [tiling, f] : byTiling) {
    const Params p = loadParams(f.params);
    pass.setParams(p);
    const double cell = p.resolution();
    const Window windows[] = {
        {0.0, 0.0, 400.0 / W, W, H},                 // the reference frame, squeezed
        {1024.0 - 30.0, -1024.0 - 20.0, 1.0, W, H},  // across a block corner, negative y
        {-3e5 * cell, 7e5 * cell, 0.75, W, H},       // far away
    };
    for (const Window& w : windows) {
      const std::vector<float> with = render(w, true);
      const bool used = pass.lastPointCache().used;
      const bool borders = pass.lastPointCache().borderEntries > 0;
      // The fix-up pass: the count, then (groups, 1, 1) per chunk of the list.
      std::vector<uint32_t> header(4 + 3 * 256);
      vk::download(ctx, pass.missList(), header.data(), header.size() * 4);
      uint32_t groups = 0;
      for (int c = 0; c < 256; ++c) groups += header[4 + 3 * c];
      fixedUp += header[0] > 0;
      EXPECT_EQ(groups, (header[0] + 63) / 64) << f.name;
      const std::vector<float> without = render(w, false, false);  // the general shader, in place
      ASSERT_EQ(with, without) << f.name << " (tiling " << tiling << ") at " << w.ox << "," << w.oy;
      ASSERT_EQ(render(w, false), without) << f.name << ": the specialized in-place pass differs";
      // The general mode with the caches: the shared general cache-only variant and its fix-up.
      ASSERT_EQ(render(w, true, false), without) << f.name << ": the general cache-only pass differs";
      EXPECT_TRUE(pass.lastPointCache().used) << f.name;
      cached += used;
      bordered += borders;
      // The border cache is for cellular windows of at most 32 sectors (2^nexp, nexp = arity).
      cellular += p.windowBlend() != 0.0f && int(p.windowArity() + 0.5f) <= 5;
      ++cases;
    }
  }
  EXPECT_EQ(cached, cases) << "the cache was skipped for ordinary windows";
  EXPECT_GE(cellular, 9) << "too few files with a cached cellular window to test the border cache";
  EXPECT_EQ(bordered, cellular) << "the border cache was skipped for files with a cellular window";
  // Pixels the caches miss (borders of a point or sector the key's samples did not see) are
  // computed by the fix-up pass; some windows here have them, so that path is compared too.
  EXPECT_GT(fixedUp, 0) << "no window exercised the fix-up pass";
  // Zoomed far out (more keys than the cache holds): no cache, the same pixels.
  const Params p = loadParams(byTiling.begin()->second.params);
  pass.setParams(p);
  const Window huge{0.0, 0.0, 150.0, W, H};
  const std::vector<float> a = render(huge, true);
  EXPECT_FALSE(pass.lastPointCache().used);
  EXPECT_EQ(a, render(huge, false, false));
  // Zoomed out so far that the block table outgrows its first buffer (5000 world units per
  // pixel: a block every few pixels): it grows, and a window cut from a wider one agrees.
  const Window vast{-3000.0, 7000.0, 5000.0, W, H};
  const std::vector<float> v = render(vast, true);
  const Window part{-3000.0 + 5000.0 * 10, 7000.0 + 5000.0 * 4, 5000.0, 24, 16};
  const std::vector<float> p2 = render(part, true);
  for (int j = 0; j < part.height; ++j)
    for (int i = 0; i < part.width; ++i)
      ASSERT_EQ(p2[i + j * part.width], v[(i + 10) + (j + 4) * W]) << "pixel " << i << "," << j;
  test::expectNoValidationErrors();
}

// After the warm-up (`spt presets warm`, which scripts/test.sh runs before the suite), a 400²
// render of every published file finds the specialized variants it wants compiled: none falls
// back to the general shader. (The warm-up once grouped the files by a cache-only variant with
// the border cache, so files whose borders are marched in place, e.g. waves/Ripples_seg_scrop,
// rendered with the general shader after it.) Recorded, not run: the choice is made at record.
TEST(PptbfGpu, WarmUpCoversTheVariantsOfEveryPublishedFile) {
  std::vector<Params> files;
  std::vector<std::string> names;
  for (const io::PresetEntry& p : io::presets()) {
    files.push_back(parseParams(p.text, p.name));
    names.push_back(p.name);
  }
  ASSERT_EQ(files.size(), 147u);
  const vk::ContextOptions options = vk::ContextOptions::fromEnvironment();
  warmUpPrograms(options, files, 2);
  vk::Context ctx(options);  // reads the warm list as the warm-up left it
  PptbfPass pass(ctx, 400, 400);
  int fallbacks = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    pass.setParams(files[i]);
    vk::Sequence seq(ctx);
    pass.record(seq, Window{0.0, 0.0, 1.0, 400, 400});
    EXPECT_FALSE(pass.lastUsedFallback()) << names[i] << " rendered with the general shader";
    fallbacks += pass.lastUsedFallback();
  }  // each sequence is discarded unsubmitted
  EXPECT_EQ(fallbacks, 0);
  test::expectNoValidationErrors();
}
