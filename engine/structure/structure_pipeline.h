#pragma once
// StructurePipeline: the procedural structure stage (docs/DESIGN.md §4) as one object.
//
//   PPTBF field + ℓ (device buffers, e.g. PptbfPass::field()/label())
//     → ThresholdPass (binary = field > T) → JumpFloodPass (signed distance) → GuidancePass
//       (distance code, label, χ)
//
// Window and padding. The pipeline is created for an OUTPUT (core) window of W×H pixels. It
// works on that window grown by pad = jfaPadding(config) pixels on every side (the padded
// window, (W + 2·pad) × (H + 2·pad)): the PPTBF must be evaluated on paddedWindow(window, pad),
// i.e. the same scale with the world origin shifted by −pad·scale on each axis, and the field
// buffers hold that padded window (index i + j·paddedWidth, j = 0 the bottom row). The outputs
// are the core [pad, pad + W) × [pad, pad + H). Because the jump flood of a pixel depends only
// on the binary structure within Chebyshev distance pad (jfa_reference.h) and the threshold
// value is the same for every window (below), the core of a window computed alone equals, bit
// for bit, the same window cut from any larger one whenever the PPTBF values agree (the PPTBF
// plane is seamless for windows whose origins differ by whole pixels at a scale that f32
// represents exactly, e.g. 1, 0.5, 2; see plane.h). Distances saturate at ±config.clamp
// pixels (32 by default): beyond that, |distance| = clamp exactly.
//
// Threshold value. One raw value T for every window: the PPTBF of the STATISTICS window
// (default referenceStatisticsWindow(): origin 0,0, 400×400, scale 1, the window the published
// thresholds were defined on) gives pptbf::ThresholdStats (REF's normalization and percentile,
// spec §7.2) and rawThreshold(stats) (threshold_reference.h) turns it into T, with
// (field > T) == pptbf::binaryAt(field, stats) for every value. StructureThreshold keeps the
// statistics field on the host, so a new foreground fraction costs a host recomputation and a
// re-run of threshold + jump flood + guidance, never a PPTBF evaluation.
//
// χ band, in percentile terms: with P = the fraction of the statistics sample ≤ T (the
// background fraction the threshold really gives there) and Q the lower empirical quantile of
// guidance_reference.h, the band is (Q(P − ε), Q(P + ε)]: about ε of the sample on each side of
// the threshold; χ = 0 there and the user's χ elsewhere. ε = 0 gives the empty band. (Centring on
// P rather than 1 − t keeps T inside the band when REF's percentile rule misses t.)
//
// Re-recording. record() records only what changed since the last SUBMITTED record(): a new
// threshold value → threshold + jump flood + guidance; only χ, band, label count or code power →
// guidance; nothing → nothing. It never evaluates the PPTBF — the pipeline has no access to it —
// so changing threshold, ε or χ re-runs only the passes after the field. After the field buffers
// were rewritten (new PPTBF window or parameters) call invalidate(): the next record() runs
// every pass. What the buffers hold is committed when the sequence is submitted
// (vk::TrackedState): a discarded sequence changes nothing, and while one recording is
// unsubmitted the next records every pass.
#include <cstdint>
#include <vector>

#include "engine/pptbf/normalize.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/transition.h"
#include "engine/structure/grid.h"
#include "engine/structure/guidance_pass.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/jfa_reference.h"
#include "engine/structure/jump_flood_pass.h"
#include "engine/structure/threshold_pass.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::structure {

// The reference window: origin 0,0, 400×400, scale 1.
pptbf::Window referenceStatisticsWindow();

// `window` grown by `pad` output pixels on every side (origin shifted by −pad·scale).
pptbf::Window paddedWindow(const pptbf::Window& window, int pad);

// The threshold value and χ band of the procedural side, from the statistics window's field.
class StructureThreshold {
 public:
  // statsField: the raw PPTBF values of the statistics window (index order i + j·W, as REF).
  // Throws std::invalid_argument when it holds no finite value.
  StructureThreshold(std::vector<float> statsField, double foregroundFraction,
                     pptbf::PercentileMode mode = pptbf::PercentileMode::Reference);

  // Host only (no PPTBF evaluation): recomputes the stats for another foreground fraction.
  void setForegroundFraction(double foregroundFraction);
  double foregroundFraction() const { return fraction_; }

  float value() const { return value_; }            // raw T: binary = field > T
  double backgroundRank() const { return rank_; }   // P: fraction of the sample ≤ T
  Band band(double epsilon) const;                  // (Q(P − ε), Q(P + ε)]
  const pptbf::ThresholdStats& stats() const { return stats_; }
  const std::vector<float>& field() const { return field_; }  // the statistics field
  const PercentileTable& table() const { return table_; }

 private:
  std::vector<float> field_;
  PercentileTable table_;
  pptbf::PercentileMode mode_;
  double fraction_ = 0.5;
  pptbf::ThresholdStats stats_{};
  float value_ = 0.0f;
  double rank_ = 0.0;
};

// Everything the passes after the field depend on.
struct StructureSettings {
  float threshold = 0.0f;   // raw T (StructureThreshold::value())
  Band band{};              // raw χ band (StructureThreshold::band(ε))
  float chi = 1.0f;         // the user's χ, in [0, 1]
  int nLabels = 1;          // N ≥ 1
  float codePower = 0.1f;   // FEATPOWER
  // A transition (a pipeline made with a t buffer; docs/transitions.md): side B's threshold and
  // band; pixel k uses pptbf::transitionBlend(A's, B's, t[k], sideA, sideB).
  bool transition = false;
  float thresholdB = 0.0f;
  Band bandB{};
  pptbf::BlendSide sideA{}, sideB{};  // the sides of pptbf::transitionBlend
  bool operator==(const StructureSettings& o) const {
    return threshold == o.threshold && band.lo == o.band.lo && band.hi == o.band.hi && chi == o.chi &&
           nLabels == o.nLabels && codePower == o.codePower && transition == o.transition &&
           thresholdB == o.thresholdB && bandB.lo == o.bandB.lo && bandB.hi == o.bandB.hi && sideA == o.sideA &&
           sideB == o.sideB;
  }
};
StructureSettings makeSettings(const StructureThreshold& threshold, double epsilon, float chi, int nLabels);
// The settings of a transition from A's threshold to B's; the sides' scales are
// pptbf::blendSide of their statistics fields (what TransitionPass::setBlendSides must be given too).
StructureSettings makeTransitionSettings(const StructureThreshold& a, const StructureThreshold& b, double epsilon,
                                         float chi, int nLabels);

// The core of the pipeline's outputs, on the host.
struct StructureMaps {
  Binary binary;                  // 1 = foreground
  Grid<float> distance;           // signed, pixels, + inside, |d| ≤ clamp
  Grid<GuidancePixel> guidance;   // code, χ, label (0 = background, else 1..N)
};

class StructurePipeline {
 public:
  enum Stage : unsigned { kNone = 0, kThreshold = 1, kJumpFlood = 2, kGuidance = 4, kAll = 7 };

  // field, label: (W + 2·pad) × (H + 2·pad) floats each (the padded window's PPTBF value and ℓ).
  // transition (optional): t per padded pixel (TransitionPass::transition()).
  StructurePipeline(vk::Context& ctx, const vk::Buffer& field, const vk::Buffer& label, int width,
                    int height, const JfaConfig& config = {}, const vk::Buffer* transition = nullptr);

  // Records the passes that changed (see above); returns the Stage bits recorded.
  unsigned record(vk::Sequence& seq, const StructureSettings& settings);
  // Records every pass regardless of what changed.
  unsigned recordAll(vk::Sequence& seq, const StructureSettings& settings);
  void invalidate() { state_.invalidate(); }
  // The guidance of the core alone from now on (its pad keeps what it held): for outputs that
  // show the core only (the viewer's tiles; the pad is there for the jump flood).
  void setGuidanceCoreOnly() { guidance_.setRect(pad_, pad_, pad_ + width_, pad_ + height_); }
  // What record(settings) would record now.
  unsigned pending(const StructureSettings& settings) const;

  // How many times each pass was recorded (for tests and benchmarks).
  int thresholdRecords() const { return thresholdRecords_; }
  int jumpFloodRecords() const { return jumpFloodRecords_; }
  int guidanceRecords() const { return guidanceRecords_; }

  int width() const { return width_; }      // core
  int height() const { return height_; }
  int pad() const { return pad_; }
  int paddedWidth() const { return width_ + 2 * pad_; }
  int paddedHeight() const { return height_ + 2 * pad_; }
  pptbf::Window pptbfWindow(const pptbf::Window& output) const { return paddedWindow(output, pad_); }
  const JfaConfig& config() const { return config_; }

  // The passes, for timing them separately; their buffers cover the padded window.
  const ThresholdPass& thresholdPass() const { return threshold_; }
  const JumpFloodPass& jumpFloodPass() const { return jfa_; }
  const GuidancePass& guidancePass() const { return guidance_; }
  GuidanceParams guidanceParams(const StructureSettings& s) const;

  // Downloads the padded outputs and returns their core (after the submission finished).
  StructureMaps readCore(vk::Context& ctx) const;

 private:
  int width_, height_, pad_;
  JfaConfig config_;
  bool hasTransition_ = false;
  ThresholdPass threshold_;
  JumpFloodPass jfa_;
  GuidancePass guidance_;
  vk::TrackedState<StructureSettings> state_;  // what the output buffers hold
  int thresholdRecords_ = 0, jumpFloodRecords_ = 0, guidanceRecords_ = 0;
};

}  // namespace spt::structure
