// Transitions between two PPTBFs (engine/pptbf/transition.h, transition_pass.h;
// docs/transitions.md): the t = 0 / t = 1 identities against the plain renders, bit for bit;
// the device against the C++ reference; continuity in t; the integer-parameter rules; seamless
// windows with a transition map, also far from the origin; the transition maps themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <span>

#include "engine/io/presets.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/transition.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/vk/buffer.h"
#include "engine/vk/sequence.h"
#include "support/gpu_env.h"

using namespace spt;
using namespace spt::pptbf;

namespace {

Params preset(const char* name) {
  const io::PresetEntry* e = io::findPreset(name);
  EXPECT_NE(e, nullptr) << name;
  return parseParams(e->text, name);
}

struct GpuOut {
  std::vector<float> value, label;
};

GpuOut renderGpu(TransitionPass& pass, const Window& w, const std::vector<float>& t) {
  vk::Context& ctx = test::gpu();
  const size_t n = size_t(w.width) * w.height;
  vk::Buffer rf(ctx, n * 4, vk::MemoryUse::Readback), rl(ctx, n * 4, vk::MemoryUse::Readback);
  vk::Sequence seq(ctx);
  pass.record(seq, w, t);
  vk::recordCopy(seq, pass.field(), rf, n * 4);
  vk::recordCopy(seq, pass.label(), rl, n * 4);
  vk::transferBarrier(seq);
  seq.submit();
  seq.wait();
  GpuOut o;
  o.value.assign(static_cast<const float*>(rf.mapped()), static_cast<const float*>(rf.mapped()) + n);
  o.label.assign(static_cast<const float*>(rl.mapped()), static_cast<const float*>(rl.mapped()) + n);
  return o;
}

std::vector<float> plainGpu(const Params& p, const Window& w, std::vector<float>* labels = nullptr) {
  FieldRenderer r(test::gpu());
  FieldImage img = r.render(p, w, labels != nullptr);
  if (labels) *labels = img.label;
  return img.value;
}

size_t countDifferent(const std::vector<float>& a, const std::vector<float>& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += !(a[i] == b[i]);
  return n;
}

// Pairs that change every kind of switch: tiling, window shape, mixture, J, cellular window.
struct Pair {
  const char* a;
  const char* b;
};
const Pair kPairs[] = {
    {"cells/stones_seg_scrop", "grains/whiteash_seg_scrop"},
    {"lines/phasor_seg_scrop", "dots/TexturesCom_MetalRivets0059_1_S_seg_scrop"},
};

}  // namespace

TEST(Transition, AtZeroAndOneItEqualsThePlainRendersBitForBit) {
  vk::Context& ctx = test::gpu();
  for (const Pair& pr : kPairs) {
    const Params a = preset(pr.a), b = preset(pr.b);
    const Window w{-37.0, 211.0, 1.0, 48, 40};
    std::vector<float> la, lb;
    const std::vector<float> fa = plainGpu(a, w, &la), fb = plainGpu(b, w, &lb);
    TransitionPass pass(ctx, 64, 64);
    pass.setParams(a, b);
    for (bool blend : {false, true}) {
      pass.setBlendEverywhere(blend);
      const GpuOut g0 = renderGpu(pass, w, std::vector<float>(size_t(w.width) * w.height, 0.0f));
      const GpuOut g1 = renderGpu(pass, w, std::vector<float>(size_t(w.width) * w.height, 1.0f));
      EXPECT_EQ(countDifferent(g0.value, fa), 0u) << pr.a << " blend " << blend;
      EXPECT_EQ(countDifferent(g0.label, la), 0u) << pr.a << " blend " << blend;
      EXPECT_EQ(countDifferent(g1.value, fb), 0u) << pr.b << " blend " << blend;
      EXPECT_EQ(countDifferent(g1.label, lb), 0u) << pr.b << " blend " << blend;
    }
    // The reference's interpolation (never a shortcut) reduces to the plain reference too.
    const std::vector<float> ra = renderField(a, w), rb = renderField(b, w);
    const size_t n = size_t(w.width) * w.height;
    EXPECT_EQ(countDifferent(renderTransitionField(a, b, w, std::vector<float>(n, 0.0f)), ra), 0u) << pr.a;
    EXPECT_EQ(countDifferent(renderTransitionField(a, b, w, std::vector<float>(n, 1.0f)), rb), 0u) << pr.b;
  }
  test::expectNoValidationErrors();
}

// Between the ends the device follows the C++ reference: exactly where A and B share the
// parameters behind the host-derived constants, else within the device's exp/cos/sin rounding
// (|Δ| ≤ 1e-4·max(1, |ref|) on at least 99.5 % of the pixels: a rank or cell decision at an
// isolated pixel may go the other way).
TEST(Transition, DeviceFollowsTheReferenceAcrossALinearMap) {
  vk::Context& ctx = test::gpu();
  for (const Pair& pr : kPairs) {
    const Params a = preset(pr.a), b = preset(pr.b);
    const Window w{100.0, -60.0, 1.5, 56, 40};
    TransitionMap map = parseTransition("linear:100,0,184,0");
    const std::vector<float> t = transitionField(map, w);
    TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(a, b);
    const GpuOut g = renderGpu(pass, w, t);
    std::vector<float> rl;
    const std::vector<float> r = renderTransitionField(a, b, w, t, &rl);
    size_t off = 0, labelsOff = 0, mid = 0;
    for (size_t i = 0; i < r.size(); ++i) {
      off += !(std::fabs(g.value[i] - r[i]) <= 1e-4f * std::max(1.0f, std::fabs(r[i])));
      labelsOff += !(g.label[i] == rl[i]);
      mid += t[i] > 0.0f && t[i] < 1.0f;
    }
    EXPECT_GT(mid, r.size() / 2) << "the map must put most pixels inside the band";
    EXPECT_LE(off, r.size() / 200) << pr.a << " → " << pr.b;
    EXPECT_LE(labelsOff, r.size() / 200) << pr.a << " → " << pr.b;
  }
  test::expectNoValidationErrors();
}

// The side stages' options change no pixel: the per-side point-set caches (forced, off), the
// specialized against the general variants, and the rows cut into several bands; across a map
// (borders marched in place) and at one t over the window (borders from the sides' border caches).
TEST(Transition, SideCachesVariantsAndBandsChangeNoPixel) {
  vk::Context& ctx = test::gpu();
  const Params a = preset(kPairs[0].a), b = preset(kPairs[0].b);  // cellular : not cellular
  const Window w{-75.0, 40.0, 1.0, 160, 136};
  const std::vector<float> linear = transitionField(parseTransition("linear:-90,0,110,0"), w);
  size_t mid = 0;
  for (float v : linear) mid += v > 0.0f && v < 1.0f;
  ASSERT_GT(mid, linear.size() / 2);
  using V = PptbfPass::Variants;
  struct Case {
    const char* name;
    bool cache, forced;
    V variants;
    int bandRows;
  };
  const Case cases[] = {{"cache forced", true, true, V::SpecializedAlways, 0},
                        {"no cache", false, false, V::SpecializedAlways, 0},
                        {"general, cache forced", true, true, V::General, 0},
                        {"bands of 64 rows", true, true, V::SpecializedAlways, 64}};
  for (const std::vector<float>& t : {linear, std::vector<float>(linear.size(), 0.37f)}) {
    const bool one = t.front() == t.back();
    TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(a, b);
    const GpuOut base = renderGpu(pass, w, t);  // defaults
    for (const Case& c : cases) {
      pass.setSideOptions(c.cache, c.forced, c.variants, c.bandRows);
      const GpuOut g = renderGpu(pass, w, t);
      EXPECT_EQ(countDifferent(g.value, base.value), 0u) << c.name << (one ? ", one t" : ", linear map");
      EXPECT_EQ(countDifferent(g.label, base.label), 0u) << c.name << (one ? ", one t" : ", linear map");
      if (c.cache && c.bandRows == 0)  // each side's cells have borders (A's own, B's ω(t) ≠ 0)
        for (int s = 0; s < 2; ++s) {
          EXPECT_TRUE(pass.sideCacheStats(s).used) << c.name << " side " << s;
          EXPECT_EQ(pass.sideCacheStats(s).borderEntries > 0, one) << c.name << " side " << s;
        }
    }
    if (one) {  // and the reference, as DeviceFollowsTheReferenceAcrossALinearMap
      const std::vector<float> r = renderTransitionField(a, b, w, t);
      size_t off = 0;
      for (size_t i = 0; i < r.size(); ++i)
        off += !(std::fabs(base.value[i] - r[i]) <= 1e-4f * std::max(1.0f, std::fabs(r[i])));
      EXPECT_LE(off, r.size() / 200);
    }
    EXPECT_THROW(pass.setSideOptions(true, false, V::Specialized, 100), std::invalid_argument);
  }
  test::expectNoValidationErrors();
}

// A map whose 64×64 tiles are all A, all B, all band or a mix: the plain sides are rendered only
// over the tiles holding their t (PptbfPass::record's filter), and the output equals, bit for
// bit, the interpolation evaluated at every pixel (which is A at t = 0 and B at t = 1, above) and
// the plain renders where t is 0 or 1.
TEST(Transition, PlainSidesOnlyWhereTheirTIsChangeNoPixel) {
  vk::Context& ctx = test::gpu();
  for (const Pair& pr : kPairs) {
    const Params a = preset(pr.a), b = preset(pr.b);
    const Window w{-300.0, 500.0, 1.0, 320, 200};
    const std::vector<float> t = transitionField(parseTransition("radial:-250,560,40,90"), w);
    // The map leaves tiles with no pixel of A, tiles with no pixel of B, and tiles of both.
    int noA = 0, noB = 0, both = 0;
    for (int ty = 0; ty < w.height; ty += 64)
      for (int tx = 0; tx < w.width; tx += 64) {
        bool hasA = false, hasB = false;
        for (int y = ty; y < std::min(ty + 64, w.height); ++y)
          for (int x = tx; x < std::min(tx + 64, w.width); ++x) {
            const float v = t[size_t(y) * w.width + x];
            hasA = hasA || v == 0.0f;
            hasB = hasB || v == 1.0f;
          }
        noA += !hasA;
        noB += !hasB;
        both += hasA && hasB;
      }
    ASSERT_GT(noA, 0);
    ASSERT_GT(noB, 0);
    ASSERT_GT(both, 0);
    TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(a, b);
    const GpuOut g = renderGpu(pass, w, t);
    pass.setBlendEverywhere(true);
    const GpuOut all = renderGpu(pass, w, t);
    EXPECT_EQ(countDifferent(g.value, all.value), 0u) << pr.a << " → " << pr.b;
    EXPECT_EQ(countDifferent(g.label, all.label), 0u) << pr.a << " → " << pr.b;
    std::vector<float> la, lb;
    const std::vector<float> fa = plainGpu(a, w, &la), fb = plainGpu(b, w, &lb);
    size_t ends = 0, off = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      if (t[i] != 0.0f && t[i] != 1.0f) continue;
      ++ends;
      const bool isA = t[i] == 0.0f;
      off += !(g.value[i] == (isA ? fa[i] : fb[i])) || !(g.label[i] == (isA ? la[i] : lb[i]));
    }
    EXPECT_GT(ends, t.size() / 2);
    EXPECT_EQ(off, 0u) << pr.a << " → " << pr.b;
  }
  test::expectNoValidationErrors();
}

namespace {

// |f(t + δ) − f(t)| per pixel for a uniform t, and the field's range at t.
std::vector<double> changes(TransitionPass& pass, const Window& w, float t, float dt, double* range) {
  const size_t n = size_t(w.width) * w.height;
  const GpuOut g0 = renderGpu(pass, w, std::vector<float>(n, t));
  const GpuOut g1 = renderGpu(pass, w, std::vector<float>(n, t + dt));
  float lo = g0.value[0], hi = g0.value[0];
  for (float v : g0.value) lo = std::min(lo, v), hi = std::max(hi, v);
  *range = hi - lo;
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = std::fabs(double(g1.value[i]) - g0.value[i]);
  return d;
}
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x / double(v.size());
  return s;
}

}  // namespace

// Continuity in t (docs/transitions.md states the bound): a step of δ = 1/256 moves the field by
// a mean that shrinks with δ (a quarter of the step: at most 0.45× the mean change of δ = 1/64,
// linear is 0.25×; a jump in t would keep it near 1×), and at most 1 % of the pixels jump (move
// by over 5 % of the range within the small step, as much as over the large one). The pairs change the tiling (the interpolated nearest distance), the window shape and
// the cellular window, and every float but the jitter: the published PPTBF itself jumps as its
// jitter passes some values (whiteash: at 0.1125 a whole cell at once), which a transition through
// that jitter inherits (documented there).
TEST(Transition, SmallStepsOfTMakeSmallChanges) {
  vk::Context& ctx = test::gpu();
  const Params stones = preset("cells/stones_seg_scrop"), ash = preset("grains/whiteash_seg_scrop");
  Params ashTiled = ash, stonesShaped = stones, ashFloats = ash;
  ashTiled.p[0] = 4;                               // another tiling
  stonesShaped.p[0] = 6, stonesShaped.p[8] = 2;    // another tiling and window shape
  stonesShaped.p[13] = 0.3f;                       // and a weaker cellular window
  for (int k : {10, 12, 14, 17, 21, 22, 24, 25, 26, 27}) ashFloats.p[k] = stones.p[k];  // floats of stones
  ashFloats.p[11] = 2.6f, ashFloats.p[16] = 1.5f;  // and non-L2 norms
  const std::pair<Params, Params> pairs[] = {{ash, ashTiled}, {stones, stonesShaped}, {ash, ashFloats}};
  for (const auto& [a, b] : pairs) {
    const Window w{20.0, 30.0, 1.0, 64, 48};
    TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(a, b);
    for (float t : {0.0f, 0.3f, 0.5f, 0.9f}) {
      double range = 0;
      const std::vector<double> big = changes(pass, w, t, 1.0f / 64, &range), small = changes(pass, w, t, 1.0f / 256, &range);
      // A jump inside [t, t + δ/4] moves a pixel as much over δ/4 as over δ; a smooth change 4×
      // less. Jumps: over 5 % of the range within δ/4 and more than 0.8× the change over δ.
      size_t jumps = 0;
      for (size_t i = 0; i < big.size(); ++i) jumps += small[i] > 0.05 * range && small[i] > 0.8 * big[i];
      std::printf("continuity pair %d t %.2f: mean step %.3g (1/64) %.3g (1/256), ratio %.3f, jumps %zu of %zu\n",
                  int(&a - &pairs[0].first) / 2, t, mean(big), mean(small), mean(small) / mean(big), jumps, big.size());
      EXPECT_GT(mean(big), 0.0) << " t " << t;
      EXPECT_LE(mean(small), 0.45 * mean(big)) << &a - &pairs[0].first << " t " << t;
      EXPECT_LE(jumps, big.size() / 100) << &a - &pairs[0].first << " t " << t;
    }
  }
  test::expectNoValidationErrors();
}

// The integer rules. J and the mixture only change how the kernels' amplitudes are made: with
// everything else shared the windows are the same on both sides, so the interpolated field is
// exactly (1 − t)·A + t·B (the surplus kernels fade linearly). A tiling change interpolates the
// ordered distances instead: the field then is neither side nor their cross-fade.
TEST(Transition, KernelCountAndMixtureChangesFadeAmplitudesLinearly) {
  vk::Context& ctx = test::gpu();
  const Params a = preset("grains/whiteash_seg_scrop");
  Params moreKernels = a, otherMixture = a;
  moreKernels.p[19] = 2, moreKernels.p[20] = 9;   // J from 0..12 → 2..9
  otherMixture.p[15] = a.p[15] == 2 ? 1 : 2;      // Gabor sum ↔ random Gabor
  const Window w{-300.0, 500.0, 1.0, 40, 32};
  const size_t n = size_t(w.width) * w.height;
  for (const Params& b : {moreKernels, otherMixture}) {
    const std::vector<float> fa = renderField(a, w), fb = renderField(b, w);
    const std::vector<float> ga = plainGpu(a, w), gb = plainGpu(b, w);  // the device's own plain fields
    TransitionPass pass(ctx, w.width, w.height);
    pass.setParams(a, b);
    for (float t : {0.25f, 0.5f, 0.8f}) {
      const std::vector<float> r = renderTransitionField(a, b, w, std::vector<float>(n, t));
      const GpuOut g = renderGpu(pass, w, std::vector<float>(n, t));
      size_t off = 0, offGpu = 0, differs = 0;
      for (size_t i = 0; i < n; ++i) {
        const float fade = fa[i] == fb[i] ? fa[i] : (fa[i] * (1.0f - t)) + (fb[i] * t);
        off += !(r[i] == fade);
        const float fadeGpu = ga[i] == gb[i] ? ga[i] : (ga[i] * (1.0f - t)) + (gb[i] * t);
        offGpu += !(g.value[i] == fadeGpu);
        differs += fa[i] != fb[i];
      }
      EXPECT_GT(differs, n / 4) << "A and B must differ";
      EXPECT_EQ(off, 0u) << "t " << t;
      EXPECT_EQ(offGpu, 0u) << "t " << t;
    }
  }
  Params otherTiling = a;
  otherTiling.p[0] = 4;  // → a regular tiling with a row shift
  const std::vector<float> fa = renderField(a, w), fb = renderField(otherTiling, w);
  const std::vector<float> r = renderTransitionField(a, otherTiling, w, std::vector<float>(n, 0.5f));
  size_t notFade = 0;
  for (size_t i = 0; i < n; ++i) notFade += std::fabs(r[i] - 0.5f * (fa[i] + fb[i])) > 1e-3f;
  EXPECT_GT(notFade, n / 4);
  test::expectNoValidationErrors();
}

// A window with a transition rendered alone equals the same window cut from a larger render,
// near the origin and 3.7e6 world units away (the map is evaluated at f64 positions).
TEST(Transition, WindowsWithATransitionAreSeamless) {
  vk::Context& ctx = test::gpu();
  const Params a = preset(kPairs[0].a), b = preset(kPairs[0].b);
  for (double far : {0.0, 3.7e6}) {
    const TransitionMap map = parseTransition("radial:" + std::to_string(far + 40.0) + ",60,10,70");
    const Window big{far, 0.0, 1.0, 96, 80};
    const Window part{far + 32.0, 24.0, 1.0, 40, 36};
    TransitionPass pass(ctx, big.width, big.height);
    pass.setParams(a, b);
    const GpuOut gb = renderGpu(pass, big, transitionField(map, big));
    const GpuOut gp = renderGpu(pass, part, transitionField(map, part));
    size_t off = 0, mid = 0;
    const std::vector<float> tp = transitionField(map, part);
    for (int j = 0; j < part.height; ++j)
      for (int i = 0; i < part.width; ++i) {
        const size_t k = size_t(j) * part.width + i, kb = size_t(j + 24) * big.width + (i + 32);
        off += !(gp.value[k] == gb.value[kb]) || !(gp.label[k] == gb.label[kb]);
        mid += tp[k] > 0.0f && tp[k] < 1.0f;
      }
    EXPECT_GT(mid, tp.size() / 3);
    EXPECT_EQ(off, 0u) << "origin " << far;
  }
  test::expectNoValidationErrors();
}

TEST(TransitionMap, SpecsAndTheirValues) {
  const TransitionMap lin = parseTransition("linear:0,0,100,0");
  EXPECT_EQ(lin.at(-5, 3), 0.0);
  EXPECT_DOUBLE_EQ(lin.at(25, 40), 0.25);
  EXPECT_EQ(lin.at(150, 0), 1.0);
  const TransitionMap rad = parseTransition("radial:10,10,5,15");
  EXPECT_EQ(rad.at(12, 10), 0.0);
  EXPECT_DOUBLE_EQ(rad.at(20, 10), 0.5);
  EXPECT_EQ(rad.at(40, 10), 1.0);
  EXPECT_DOUBLE_EQ(constantTransition(0.75).at(1e9, -3), 0.75);
  for (const char* bad : {"linear:0,0,0,0", "radial:0,0,5,5", "radial:0,0,-1,5", "linear:1,2,3", "linear:a,1,2,3",
                          "spiral:1,2,3,4", "image:/nonexistent.png:0,0,10,10", "linear:0,0,inf,1"})
    EXPECT_THROW(parseTransition(bad), TransitionError) << bad;
  EXPECT_THROW(constantTransition(1.5), TransitionError);
  EXPECT_THROW(constantTransition(-0.1), TransitionError);
  EXPECT_THROW(constantTransition(std::nan("")), TransitionError);
}

TEST(TransitionBlend, EndsAreExactAndTheBinaryFollowsTheMixedMargins) {
  const BlendSide a{0.4f, 0.1f, 0.3f}, b{2.0f, 1.5f, 0.5f};
  for (float va : {0.0f, 0.35f, 0.4f, 0.9f})
    for (float vb : {0.2f, 1.9f, 2.0f, 4.0f}) {
      EXPECT_EQ(transitionBlend(va, vb, 0.0f, a, b), va);
      EXPECT_EQ(transitionBlend(va, vb, 1.0f, a, b), vb);
      for (float t : {0.1f, 0.5f, 0.9f}) {
        // Foreground of the blend (value > the blended threshold) ⟺ the mixed margins are > 0.
        const float ma = (va - a.threshold) / (va >= a.threshold ? a.above : a.below);
        const float mb = (vb - b.threshold) / (vb >= b.threshold ? b.above : b.below);
        const float m = (1.0f - t) * ma + t * mb;
        const float T = transitionBlend(a.threshold, b.threshold, t, a, b);
        if (std::fabs(m) > 1e-4f) {
          EXPECT_EQ(transitionBlend(va, vb, t, a, b) > T, m > 0.0f) << va << " " << vb << " " << t;
        }
        // Continuous in t near the ends.
        EXPECT_NEAR(transitionBlend(va, vb, 1e-6f, a, b), va, 1e-4f);
        EXPECT_NEAR(transitionBlend(va, vb, 1.0f - 1e-6f, a, b), vb, 1e-4f);
      }
    }
  // The default sides: the plain mix, exactly.
  EXPECT_EQ(transitionBlend(0.3f, 0.7f, 0.25f, {}, {}), (0.3f * 0.75f) + (0.7f * 0.25f));
  // blendSide: the medians of the distances below and above the threshold.
  const std::vector<float> f{0.0f, 0.1f, 0.2f, 0.5f, 0.6f, 0.9f, NAN};
  const BlendSide s = blendSide(f, 0.4f);
  EXPECT_EQ(s.threshold, 0.4f);
  EXPECT_FLOAT_EQ(s.below, 0.3f);  // distances 0.4, 0.3, 0.2
  EXPECT_FLOAT_EQ(s.above, 0.2f);  // distances 0.1, 0.2, 0.5
}

// The structure passes threshold a transition per pixel: binary = field > the blended threshold
// and χ = 0 exactly inside the blended band, against the host computed from the same buffers.
TEST(Transition, StructurePassesThresholdPerPixel) {
  vk::Context& ctx = test::gpu();
  const Params a = preset(kPairs[0].a), b = preset(kPairs[0].b);
  const structure::StructureThreshold thA(renderField(a, structure::referenceStatisticsWindow()), a.threshold);
  const structure::StructureThreshold thB(renderField(b, structure::referenceStatisticsWindow()), b.threshold);
  const structure::StructureSettings s = structure::makeTransitionSettings(thA, thB, 0.05, 1.0f, 4);
  structure::JfaConfig jfa;
  jfa.clamp = 8;
  const int pad = structure::jfaPadding(jfa);
  const Window core{0.0, 0.0, 1.0, 64, 48};
  const Window w = structure::paddedWindow(core, pad);
  const std::vector<float> t = transitionField(parseTransition("linear:0,0,64,0"), w);
  TransitionPass pass(ctx, w.width, w.height);
  pass.setParams(a, b);
  pass.setBlendSides(s.sideA, s.sideB);
  structure::StructurePipeline pipe(ctx, pass.field(), pass.label(), core.width, core.height, jfa, &pass.transition());
  ctx.submit([&](vk::Sequence& seq) {
    pass.record(seq, w, t);
    pipe.record(seq, s);
  });
  const structure::StructureMaps maps = pipe.readCore(ctx);
  std::vector<float> field(size_t(w.width) * w.height);
  vk::download(ctx, pass.field(), field.data(), field.size() * sizeof(float));
  size_t off = 0, chiOff = 0;
  for (int j = 0; j < core.height; ++j)
    for (int i = 0; i < core.width; ++i) {
      const size_t k = size_t(j + pad) * w.width + size_t(i + pad);
      const float T = transitionBlend(s.threshold, s.thresholdB, t[k], s.sideA, s.sideB);
      off += (field[k] > T) != bool(maps.binary(i, j));
      const float lo = transitionBlend(s.band.lo, s.bandB.lo, t[k], s.sideA, s.sideB);
      const float hi = transitionBlend(s.band.hi, s.bandB.hi, t[k], s.sideA, s.sideB);
      chiOff += ((lo < field[k] && field[k] <= hi) ? 0.0f : 1.0f) != maps.guidance(i, j).chi;
    }
  EXPECT_EQ(off, 0u);
  EXPECT_EQ(chiOff, 0u);
  test::expectNoValidationErrors();
}
