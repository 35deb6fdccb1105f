#pragma once
// TransitionPass: the PPTBF of the pair (A, B) at a per-pixel t on the GPU
// (shaders/pptbf_transition.comp; the rules: docs/transitions.md). Created once for a maximum
// window size; owns the t buffer, the output buffers, the side stages' geometry buffer, two
// PptbfPasses for the plain renders (where t is exactly 0 (1) a pixel is A's (B's) plain PPTBF,
// rendered over the 64×64 tiles with such pixels) and two in transition side mode: over the 64×64 tiles
// with a pixel strictly inside (0, 1), A's geometry, B's value and A's value blended with B's,
// each stage with its side's point-set cache and specialized variants (PptbfPass
// recordTransitionStage; shaders/pptbf_side.comp); a compose pass assembles the output. Like PptbfPass, the parameters, window and t travel inside the command
// buffer, and every record() starts with a barrier against earlier work on the buffers, so
// sequences may be in flight together (each must consume the outputs before the next overwrites).
#include <functional>
#include <memory>
#include <span>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"
#include "engine/pptbf/transition.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::pptbf {

class TransitionPass {
 public:
  TransitionPass(vk::Context& ctx, int maxWidth, int maxHeight);
  ~TransitionPass();
  TransitionPass(const TransitionPass&) = delete;
  TransitionPass& operator=(const TransitionPass&) = delete;

  void setParams(const Params& a, const Params& b, NegativeKeys keys = NegativeKeys::Periodic);
  // The sides of transitionBlend (transition.h, blendSide of their statistics fields), the same
  // the structure passes get (StructureSettings::sideA/B). Default: a plain mix.
  void setBlendSides(const BlendSide& a, const BlendSide& b);
  // Tests: evaluate the interpolation even where t is exactly 0 or 1 (default: the plain PPTBF of
  // A or B there, from the sides' PptbfPass: the same pixels, at the cost of one optimized side).
  void setBlendEverywhere(bool on);
  // The sides' point-set caches and shader variants (PptbfPass options; defaults: the cache for
  // windows with enough pixels per key, specialized variants) and the rows of one band of the side
  // stages (0: as many as 64 MB of geometry hold), for tests and benchmarks: the pixels are the
  // same either way.
  void setSideOptions(bool pointCache, bool evenForFewPixels, PptbfPass::Variants variants, int bandRows = 0);
  // The point-set and border caches side `side` (0 = A, 1 = B) filled in the last band of the
  // last record() (tests: a band of one t caches the cellular borders, a map marches them).
  PptbfPass::PointCacheStats sideCacheStats(int side) const;
  // Fills field(), label() and transition() for `window`; t holds width·height values in [0, 1]
  // (transitionField), index i + j·width. Rows [rowBegin, rowEnd) only (rowEnd < 0: to the top).
  void record(VkCommandBuffer cmd, const Window& window, std::span<const float> t, int rowBegin = 0, int rowEnd = -1);

  const vk::Buffer& field() const;       // f32 PPTBF value
  const vk::Buffer& label() const;       // f32 ℓ
  const vk::Buffer& transition() const;  // f32 t (as given; the structure passes read it)
  int maxWidth() const;
  int maxHeight() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Evaluates `window` through `pass` (its parameters set) into pass.field()/label() in row bands
// of about 2^19 pixels (both sides run: half of evaluateInBands' band), one submission each;
// `afterLast` records into the last band's sequence (a readback, the passes that consume it).
void evaluateTransitionInBands(vk::Context& ctx, TransitionPass& pass, const Window& window, std::span<const float> t,
                               const Progress& progress = {},
                               const std::function<void(vk::Sequence&)>& afterLast = {});

// The host side of a transition render, as FieldRenderer: keeps its readback buffers, so a caller
// that renders many windows (spt morph's frames) allocates them once.
class TransitionRenderer {
 public:
  explicit TransitionRenderer(vk::Context& ctx) : ctx_(ctx) {}
  FieldImage render(TransitionPass& pass, const Window& window, std::span<const float> t, bool withLabels,
                    const Progress& progress = {});

 private:
  vk::Context& ctx_;
  vk::Buffer readField_, readLabel_;
};

}  // namespace spt::pptbf
