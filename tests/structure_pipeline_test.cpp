// The procedural structure stage end to end on the GPU (PptbfPass → StructurePipeline) and the
// exemplar side (ExemplarStructure + cache), under the validation layer:
//   * a window computed alone equals the same window cut from a larger one (binary, distance,
//     labels, χ, guidance: bit for bit), also across a block border and at scale 0.5;
//   * the distance agrees with the exact EDT within the JFA's error, up to the clamp;
//   * changing χ, ε or the threshold re-runs only the passes after the field (the PPTBF buffers
//     are not written) and gives exactly the outputs of a fresh full run;
//   * the exemplar analysis of the asphalt and cells structures, and its cache.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/io/image_io.h"
#include "engine/io/presets.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/structure/edt_reference.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/structure_make.h"
#include "engine/structure/structure_pipeline.h"
#include "support/temp_dir.h"
#include "support/gpu_env.h"

namespace fs = std::filesystem;
using namespace spt;
using namespace spt::structure;

namespace {

fs::path dataDir() { return fs::path(SPT_TEST_DATA_DIR); }

fs::path tempDir() { return spt::test::freshTempDir("spt-structure-pipeline-test"); }

pptbf::Params preset(const char* name) {
  const io::PresetEntry* e = io::findPreset(name);
  if (!e) throw std::runtime_error(std::string("no preset ") + name);
  return pptbf::parseParams(e->text, name);
}

std::vector<float> download(vk::Context& ctx, const vk::Buffer& b, std::size_t n) {
  std::vector<float> v(n);
  vk::download(ctx, b, v.data(), n * sizeof(float));
  return v;
}

// The structure stage of one output window: PPTBF on the padded window, then the pipeline.
struct WindowRun {
  StructureMaps maps;
  std::vector<float> paddedField;
};

WindowRun runWindow(vk::Context& ctx, pptbf::PptbfPass& pass, const StructureThreshold& threshold,
              const pptbf::Window& window, double epsilon, float chi, int nLabels) {
  StructurePipeline pipeline(ctx, pass.field(), pass.label(), window.width, window.height);
  const pptbf::Window padded = pipeline.pptbfWindow(window);
  EXPECT_EQ(padded.width, window.width + 2 * pipeline.pad());
  const StructureSettings s = makeSettings(threshold, epsilon, chi, nLabels);
  ctx.submit([&](vk::Sequence& cmd) {
    pass.record(cmd, padded);
    EXPECT_EQ(pipeline.record(cmd, s), unsigned(StructurePipeline::kAll));
  });
  WindowRun r;
  r.maps = pipeline.readCore(ctx);
  r.paddedField = download(ctx, pass.field(), std::size_t(padded.width) * padded.height);
  return r;
}

StructureThreshold statsThreshold(vk::Context& ctx, pptbf::PptbfPass& pass, double t) {
  const pptbf::Window w = referenceStatisticsWindow();
  ctx.submit([&](vk::Sequence& cmd) { pass.record(cmd, w); });
  return StructureThreshold(download(ctx, pass.field(), std::size_t(w.width) * w.height), t);
}

bool sameGuidance(const GuidancePixel& a, const GuidancePixel& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(StructurePipeline, PaddingAndWindowGeometry) {
  EXPECT_EQ(jfaPadding(JfaConfig{}), 38);  // 16+8+4+2+1 + 4+2+1
  const pptbf::Window w{10.0, -3.0, 0.5, 64, 32};
  const pptbf::Window p = paddedWindow(w, 70);
  EXPECT_EQ(p.ox, 10.0 - 35.0);
  EXPECT_EQ(p.oy, -3.0 - 35.0);
  EXPECT_EQ(p.scale, 0.5);
  EXPECT_EQ(p.width, 204);
  EXPECT_EQ(p.height, 172);
  const pptbf::Window r = referenceStatisticsWindow();
  EXPECT_EQ(r.ox, 0.0);
  EXPECT_EQ(r.oy, 0.0);
  EXPECT_EQ(r.scale, 1.0);
  EXPECT_EQ(r.width, 400);
  EXPECT_EQ(r.height, 400);
}

TEST(StructurePipeline, WindowAloneEqualsTheSameWindowCutFromALargerOne) {
  vk::Context& ctx = test::gpu();
  struct Case {
    const char* preset;
    pptbf::Window big;
    int dx, dy, w, h;  // the small window inside the big one, in output pixels
  };
  const std::vector<Case> cases = {
      {"cells/stones_seg_scrop", {960.0, -40.0, 1.0, 150, 110}, 41, 23, 70, 52},  // crosses x = 1024
      {"cells/stones_seg_scrop", {-20.5, 13.0, 0.5, 120, 96}, 17, 30, 64, 40},
      {"lines/phasor_seg_scrop", {0.0, 0.0, 2.0, 128, 100}, 50, 9, 48, 60},
  };
  pptbf::PptbfPass pass(ctx, 400, 400);
  for (const Case& c : cases) {
    pass.setParams(preset(c.preset));
    const StructureThreshold threshold = statsThreshold(ctx, pass, preset(c.preset).threshold);
    const pptbf::Window small{c.big.ox + c.dx * c.big.scale, c.big.oy + c.dy * c.big.scale, c.big.scale, c.w, c.h};
    const WindowRun big = runWindow(ctx, pass, threshold, c.big, 0.05, 0.8f, 5);
    const WindowRun alone = runWindow(ctx, pass, threshold, small, 0.05, 0.8f, 5);
    std::size_t fg = 0, band = 0, border = 0;
    for (int j = 0; j < c.h; ++j)
      for (int i = 0; i < c.w; ++i) {
        const int bi = i + c.dx, bj = j + c.dy;
        ASSERT_EQ(alone.maps.binary(i, j), big.maps.binary(bi, bj)) << c.preset << " " << i << "," << j;
        ASSERT_EQ(alone.maps.distance(i, j), big.maps.distance(bi, bj)) << c.preset << " " << i << "," << j;
        ASSERT_TRUE(sameGuidance(alone.maps.guidance(i, j), big.maps.guidance(bi, bj))) << i << "," << j;
        fg += alone.maps.binary(i, j);
        band += alone.maps.guidance(i, j).chi == 0.0f;
        border += std::fabs(alone.maps.distance(i, j)) == 1.0f;
      }
    std::printf("%s scale %g: %dx%d inside %dx%d: %.1f %% foreground, %.1f %% in the chi band, %zu border pixels\n",
                c.preset, c.big.scale, c.w, c.h, c.big.width, c.big.height, 100.0 * fg / (c.w * c.h),
                100.0 * band / (c.w * c.h), border);
    EXPECT_GT(fg, 0u);
    EXPECT_LT(fg, std::size_t(c.w * c.h));
    EXPECT_GT(border, 0u);  // the window really contains structure borders
  }
  test::expectNoValidationErrors();
}

TEST(StructurePipeline, OutputsAgreeWithTheReferenceDefinitions) {
  vk::Context& ctx = test::gpu();
  const pptbf::Params params = preset("cells/stones_seg_scrop");
  pptbf::PptbfPass pass(ctx, 400, 400);
  pass.setParams(params);
  const StructureThreshold threshold = statsThreshold(ctx, pass, params.threshold);
  const pptbf::Window window{100.0, 50.0, 1.0, 160, 130};
  const int nLabels = 7;
  const WindowRun run = runWindow(ctx, pass, threshold, window, 0.04, 0.6f, nLabels);
  const int pad = jfaPadding(JfaConfig{});
  const int PW = window.width + 2 * pad, PH = window.height + 2 * pad;
  std::vector<float> ell = download(ctx, pass.label(), std::size_t(PW) * PH);
  // Binary: REF's threshold semantics (binaryAt with the statistics window's stats), every pixel.
  Binary padded(PW, PH);
  for (int j = 0; j < PH; ++j)
    for (int i = 0; i < PW; ++i) padded(i, j) = pptbf::binaryAt(run.paddedField[i + j * PW], threshold.stats()) ? 1 : 0;
  const Grid<float> exact = signedDistance(padded, 32.0f);
  const Band band = threshold.band(0.04);
  double maxErr = 0.0;
  std::size_t exactCount = 0, n = 0;
  for (int j = 0; j < window.height; ++j)
    for (int i = 0; i < window.width; ++i) {
      const std::size_t k = std::size_t(i + pad) + std::size_t(j + pad) * PW;
      ASSERT_EQ(run.maps.binary(i, j), padded(i + pad, j + pad)) << i << "," << j;
      const float d = run.maps.distance(i, j), e = exact(i + pad, j + pad);
      ASSERT_EQ(d > 0.0f, e > 0.0f);
      ASSERT_GE(std::fabs(d), 1.0f);
      ASSERT_LE(std::fabs(d), 32.0f);
      maxErr = std::max(maxErr, double(std::fabs(d - e)));
      exactCount += std::fabs(d - e) < 1e-5f;
      ++n;
      const GuidancePixel& g = run.maps.guidance(i, j);
      ASSERT_EQ(g.label, d > 0.0f ? labelFromValue(ell[k], nLabels) : 0u);
      ASSERT_EQ(g.chi, guidanceChi(run.paddedField[k], band.lo, band.hi, 0.6f));
      ASSERT_NEAR(g.code, unitDistanceCode(d, 32.0f, 0.1f), 2e-5f);
    }
  std::printf("distance vs exact EDT (clamp 32): max error %.3f px, %.4f %% exact\n", maxErr, 100.0 * exactCount / n);
  EXPECT_LE(maxErr, 0.5);
  // The band: about ε of the statistics sample on each side of the threshold.
  const PercentileTable& table = threshold.table();
  const double inBand = table.rank(band.hi) - table.rank(band.lo);
  EXPECT_NEAR(inBand, 0.08, 0.01);
  EXPECT_TRUE(band.lo <= threshold.value() && threshold.value() <= band.hi);
  // The threshold gives about the file's foreground fraction on the statistics window.
  EXPECT_NEAR(1.0 - threshold.backgroundRank(), params.threshold, 0.03);
  test::expectNoValidationErrors();
}

TEST(StructurePipeline, ChiEpsilonThresholdChangesDoNotReevaluateThePptbf) {
  vk::Context& ctx = test::gpu();
  const pptbf::Params params = preset("cells/stones_seg_scrop");
  const pptbf::Window window{0.0, 0.0, 1.0, 120, 90};
  pptbf::PptbfPass pass(ctx, 400, 400);
  pass.setParams(params);
  StructureThreshold threshold = statsThreshold(ctx, pass, params.threshold);
  StructurePipeline pipeline(ctx, pass.field(), pass.label(), window.width, window.height);
  const pptbf::Window padded = pipeline.pptbfWindow(window);
  const std::size_t n = std::size_t(padded.width) * padded.height;
  // The PPTBF runs exactly once, here.
  ctx.submit([&](vk::Sequence& cmd) { pass.record(cmd, padded); });
  const std::vector<float> field0 = download(ctx, pass.field(), n), label0 = download(ctx, pass.label(), n);

  auto expectSameAsFresh = [&](const StructureSettings& s, const char* what) {
    const StructureMaps updated = pipeline.readCore(ctx);
    StructurePipeline fresh(ctx, pass.field(), pass.label(), window.width, window.height);
    ctx.submit([&](vk::Sequence& cmd) { EXPECT_EQ(fresh.recordAll(cmd, s), unsigned(StructurePipeline::kAll)); });
    const StructureMaps full = fresh.readCore(ctx);
    EXPECT_EQ(updated.binary.data, full.binary.data) << what;
    EXPECT_EQ(updated.distance.data, full.distance.data) << what;
    EXPECT_EQ(updated.guidance.size(), full.guidance.size());
    if (updated.guidance.size() == full.guidance.size()) {
      EXPECT_EQ(std::memcmp(updated.guidance.data.data(), full.guidance.data.data(),
                            full.guidance.size() * sizeof(GuidancePixel)), 0) << what;
    }
    // The PPTBF buffers were not written.
    EXPECT_EQ(download(ctx, pass.field(), n), field0) << what;
    EXPECT_EQ(download(ctx, pass.label(), n), label0) << what;
    return updated;
  };
  auto update = [&](const StructureSettings& s) {
    unsigned stages = 0;
    ctx.submit([&](vk::Sequence& cmd) { stages = pipeline.record(cmd, s); });
    return stages;
  };

  StructureSettings s = makeSettings(threshold, 0.05, 1.0f, 6);
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kAll));
  const StructureMaps first = expectSameAsFresh(s, "initial");
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kNone));  // nothing changed: nothing recorded

  s.chi = 0.3f;  // χ: guidance only
  EXPECT_EQ(pipeline.pending(s), unsigned(StructurePipeline::kGuidance));
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kGuidance));
  const StructureMaps chi = expectSameAsFresh(s, "chi");
  EXPECT_EQ(chi.distance.data, first.distance.data);

  s = makeSettings(threshold, 0.15, 0.3f, 6);  // ε: guidance only, a wider band
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kGuidance));
  const StructureMaps eps = expectSameAsFresh(s, "epsilon");
  std::size_t band1 = 0, band2 = 0;
  for (std::size_t k = 0; k < eps.guidance.size(); ++k) {
    band1 += chi.guidance.data[k].chi == 0.0f;
    band2 += eps.guidance.data[k].chi == 0.0f;
  }
  EXPECT_GT(band2, band1);

  s.nLabels = 3;  // label count: guidance only
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kGuidance));
  expectSameAsFresh(s, "labels");

  threshold.setForegroundFraction(0.35);  // threshold: host stats, then threshold + JFA + guidance
  s = makeSettings(threshold, 0.15, 0.3f, 3);
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kAll));
  const StructureMaps thr = expectSameAsFresh(s, "threshold");
  EXPECT_NE(thr.binary.data, first.binary.data);
  EXPECT_EQ(pipeline.thresholdRecords(), 2);
  EXPECT_EQ(pipeline.jumpFloodRecords(), 2);
  EXPECT_EQ(pipeline.guidanceRecords(), 5);

  pipeline.invalidate();  // new field content: everything again
  EXPECT_EQ(update(s), unsigned(StructurePipeline::kAll));
  test::expectNoValidationErrors();
}

// ---- exemplar side -----------------------------------------------------------------------------

TEST(ExemplarStructure, AsphaltAndCellsStructures) {
  for (const char* name : {"asphalt", "cells"}) {
    const fs::path file = dataDir() / "exemplars" / name / "structure.png";
    const Binary input = loadBinaryStructure(file);
    const ExemplarStructure a = analyzeExemplarStructure(input);
    const ExemplarGuidance& r = a.result;
    EXPECT_EQ(r.structure.data, majority3x3(input).data);
    EXPECT_EQ(r.distance.data, signedDistance(r.structure, 32.0f).data);  // exact EDT
    EXPECT_GT(r.labels.keptCount, 0);
    EXPECT_EQ(r.labels.nLabels, r.labels.keptCount);  // nLabels = 0: one label per kept component
    EXPECT_LE(std::size_t(r.labels.keptCount), r.labels.components.list.size());
    std::size_t labelled = 0;
    for (std::size_t k = 0; k < r.structure.size(); ++k) {
      const uint32_t l = r.guidance.data[k].label;
      ASSERT_EQ(l, r.labels.label.data[k]);
      ASSERT_LE(l, uint32_t(r.labels.nLabels));
      if (!r.structure.data[k]) {
        ASSERT_EQ(l, 0u);
      }
      labelled += l != 0;
      ASSERT_EQ(r.guidance.data[k].chi, 1.0f);
      ASSERT_EQ(r.guidance.data[k].code > 0.5f, r.structure.data[k] != 0);
    }
    std::printf("%s: %dx%d, %.1f %% foreground, %zu components, %d kept, %.1f %% of the foreground labelled\n", name,
                r.structure.width, r.structure.height, 100.0 * a.foregroundFraction, r.labels.components.list.size(),
                r.labels.keptCount, 100.0 * labelled / std::max<double>(1.0, a.foregroundFraction * r.structure.size()));
    EXPECT_GT(a.foregroundFraction, 0.05);
    EXPECT_LT(a.foregroundFraction, 0.95);
    // The size filter of spec §9.4 (components.h): every kept component passes it.
    for (std::size_t c = 0; c < r.labels.components.list.size(); ++c)
      EXPECT_EQ(r.labels.kept[c], keptBySizeFilter(r.labels.components.list[c], r.structure.width,
                                                   r.structure.height, ComponentFilter{}));
    // N given: labels quantized into 1..N.
    ExemplarGuidanceOptions o;
    o.labels.nLabels = 4;
    const ExemplarStructure q = analyzeExemplarStructure(input, o);
    EXPECT_EQ(q.result.labels.nLabels, 4);
    for (uint32_t l : q.result.labels.label.data) ASSERT_LE(l, 4u);
  }
}

TEST(ExemplarStructure, CacheInMemoryAndOnDisk) {
  const fs::path src = dataDir() / "exemplars" / "cells" / "structure.png";
  const fs::path dir = tempDir() / "cache";
  ExemplarGuidanceOptions options;
  std::shared_ptr<const ExemplarStructure> a;
  {
    ExemplarStructureCache cache(dir);
    a = cache.analyze(src, options);
    EXPECT_EQ(cache.counters().misses, 1);
    EXPECT_EQ(cache.analyze(src, options).get(), a.get());  // memory hit: the same object
    EXPECT_EQ(cache.counters().memoryHits, 1);
    // The same bytes under another name: the key is the content.
    const fs::path copy = tempDir() / "copy.png";
    fs::copy_file(src, copy, fs::copy_options::overwrite_existing);
    EXPECT_EQ(cache.analyze(copy, options).get(), a.get());
    EXPECT_EQ(cache.counters().memoryHits, 2);
    // Other options: another key.
    ExemplarGuidanceOptions other = options;
    other.labels.nLabels = 3;
    EXPECT_NE(cache.analyze(src, other)->key, a->key);
    EXPECT_EQ(cache.counters().misses, 2);
    EXPECT_TRUE(fs::exists(cache.diskPath(a->key)));
  }
  ExemplarStructureCache fresh(dir);
  const auto b = fresh.analyze(src, options);
  EXPECT_EQ(fresh.counters().diskHits, 1);
  EXPECT_EQ(fresh.counters().misses, 0);
  EXPECT_EQ(b->key, a->key);
  EXPECT_EQ(b->result.structure.data, a->result.structure.data);
  EXPECT_EQ(b->result.distance.data, a->result.distance.data);
  EXPECT_EQ(b->result.labels.label.data, a->result.labels.label.data);
  EXPECT_EQ(b->result.labels.components.id.data, a->result.labels.components.id.data);
  EXPECT_EQ(b->result.labels.kept, a->result.labels.kept);
  EXPECT_EQ(b->result.labels.nLabels, a->result.labels.nLabels);
  EXPECT_EQ(b->foregroundFraction, a->foregroundFraction);
  EXPECT_EQ(std::memcmp(b->result.guidance.data.data(), a->result.guidance.data.data(),
                        a->result.guidance.size() * sizeof(GuidancePixel)), 0);
  // A damaged cache file is ignored and rewritten.
  const fs::path file = fresh.diskPath(a->key);
  fs::resize_file(file, fs::file_size(file) / 2);
  EXPECT_EQ(readAnalysisFile(file, a->key), nullptr);
  ExemplarStructureCache third(dir);
  EXPECT_EQ(third.analyze(src, options)->result.distance.data, a->result.distance.data);
  EXPECT_EQ(third.counters().misses, 1);
  EXPECT_NE(readAnalysisFile(file, a->key), nullptr);
  EXPECT_EQ(readAnalysisFile(file, "0000000000000000"), nullptr);  // another key
}

TEST(ExemplarStructure, RejectsImagesOfTheWrongKind) {
  auto image = [](int w, int h, int c, int bits, float v) {
    io::Image img;
    img.width = w, img.height = h, img.channels = c, img.bitsPerChannel = bits;
    img.pixels.assign(std::size_t(w) * h * c, v);
    return img;
  };
  auto expectError = [](const io::Image& img, const std::string& needle) {
    try {
      binaryStructureFromImage(img, "x.png");
      ADD_FAILURE() << "accepted, expected: " << needle;
    } catch (const StructureImageError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  io::Image ok = image(32, 32, 1, 8, 0.0f);
  for (int k = 0; k < 300; ++k) ok.pixels[k] = 1.0f;
  EXPECT_NO_THROW(binaryStructureFromImage(ok, "ok.png"));
  io::Image sixteen = ok;
  sixteen.bitsPerChannel = 16;
  expectError(sixteen, "8-bit");
  expectError(image(1, 1, 1, 8, 1.0f), "smaller");
  expectError(image(20000, 8, 1, 8, 0.0f), "larger");
  io::Image grey = ok;
  for (std::size_t k = 0; k < grey.pixels.size(); k += 3) grey.pixels[k] = 0.5f;
  expectError(grey, "not a binary structure");
  io::Image alpha = image(32, 32, 4, 8, 1.0f);
  for (std::size_t k = 0; k < 500; ++k) alpha.pixels[k * 4 + 3] = 0.0f;
  expectError(alpha, "alpha");
  expectError(image(32, 32, 3, 8, 0.0f), "no foreground");
  expectError(image(32, 32, 3, 8, 1.0f), "no background");
  // A few anti-aliased pixels are fine.
  io::Image aa = ok;
  for (int k = 300; k < 310; ++k) aa.pixels[k] = 0.5f;
  EXPECT_NO_THROW(binaryStructureFromImage(aa, "aa.png"));
}
