// Transitions between two PPTBFs (engine/pptbf/transition.h, transition_pass.h;
// docs/transitions.md): the t = 0 / t = 1 identities against the plain renders, bit for bit;
// the device against the C++ reference; continuity in t; the integer-parameter rules; seamless
// windows with a transition map, also far from the origin; the transition maps themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "engine/io/presets.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/transition.h"
#include "engine/pptbf/transition_pass.h"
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
