#pragma once
// ProceduralGuidance: the target guidance straight from the PPTBF, on the device (issue 5).
//
// For level k and an absolute rect of level pixels it records, inside the synthesizer's command
// buffer:  PptbfPass over the rect grown by the jump-flood padding, at pixel size 2^k·s
//   → StructurePipeline (threshold → jump flood → χ band) → shaders/synth_guidance_pack.comp
//   → dst = vec4 {distanceCode ∈ [−1, 1], labelCode ∈ [0, 1], χ, 0} (guidance.h's contract).
// Nothing crosses to the host.
//
// Geometry. s = world units per FINEST output pixel. Level-k pixel (x, y) covers finest pixels
// [2^k x, 2^k x + 2^k) × …; it samples the PPTBF at the CENTRE of that block, world position
//   X = (2^k·x + (2^k − 1)/2)·s,  Y likewise,
// so every level sees the same structure, not one shifted by (2^k − 1)/2 finest pixels (at k = 0
// this is X = x·s, the window `spt render --origin x0·s,y0·s --scale s` renders). s must be a
// multiple of 1/512 world unit (quantizeScale): then every pixel position, at every level, is
// exact in f32, so the PPTBF values — and everything after them — depend only on absolute
// positions and windows agree bit for bit (PptbfPass's seamless condition).
//
// Threshold. One raw value T for every level and window: StructureThreshold over the PPTBF of
// the reference statistics window (origin 0, 400×400, scale 1; the window the published
// thresholds were defined on), rendered once at construction. χ band = StructureThreshold::band(ε).
//
// Distance code. The jump flood gives the signed distance d in LEVEL pixels (|d| ≥ 1, clamp 32).
// It is converted to finest pixels as  dF = sign(d)·((|d| − ½)·2^k + ½)  (the border lies half a
// pixel outside a border pixel's centre; dF = d at k = 0) and coded with the synthesis stage's
// distanceCode(dF, CodeParams) = sign·min(|dF|/range, 1)^power (guidance.h; range 32, power ½ by
// default). The exemplar side must use the SAME function on its full-resolution exact distance:
// exemplarGuidanceFromBinary(binary, sameCodeParams) (guidance.h). structure::distanceCode
// (guidance_reference.h) is the same family in [0, 1] (2·code − 1 = this code); the structure
// stage's own default power (FEATPOWER 0.1) is not used here: ½ keeps a usable gradient.
// Label code = label / N (0 = background, 1..N the PPTBF's cell labels); N = 1 (default) gives
// {0, 1} = exemplarGuidanceFromBinary's foreground flag.
//
// Re-runs. Per (level, rect) the passes and buffers are kept with the field they rendered, in a
// cache of at most settings.cacheBytes (least recently used entries are retired first; the one
// being recorded never is): the same rect again (a new χ, ε or threshold, or a second synthesis
// of the same window) re-records only what changed after the field (StructurePipeline::record)
// and never re-evaluates the PPTBF. Each rect has its own buffers, so the syntheses of several
// windows can be in flight at once; an evicted entry is retired through the Context (freed when
// no sequence can still use it). pptbfEvaluations() counts PPTBF passes recorded.
#include <glm/vec4.hpp>

#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/transition.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/synthesis/guidance.h"
#include "engine/vk/pipeline.h"

namespace spt::synthesis {

inline constexpr double kScaleQuantum = 1.0 / 512.0;
// s rounded to the nearest positive multiple of 1/512 (at least 1/512).
double quantizeScale(double s);

struct ProceduralGuidanceSettings {
  double scale = 1.0;               // s, world units per finest output pixel (quantized)
  double foregroundFraction = 0.5;  // the threshold t (a foreground fraction, spec §7.2)
  double epsilon = 0.0;             // χ band half-width, in sample fraction
  float chi = 1.0f;                 // the user's χ outside the band
  int nLabels = 1;
  CodeParams code{};                // range, power (band and chi fields unused)
  structure::JfaConfig jfa{};
  size_t cacheBytes = size_t(768) << 20;  // device memory of the rect cache (LRU)
  // A transition to structure B over `map` (docs/transitions.md): the PPTBF of every rect is the
  // interpolated one (TransitionPass), thresholded per pixel between A's and B's thresholds (B's
  // foreground fraction: foregroundFractionB), each from its own statistics window.
  bool transition = false;
  pptbf::Params to{};
  pptbf::TransitionMap map{};
  double foregroundFractionB = 0.5;
};

class ProceduralGuidance : public GuidanceSource {
 public:
  // Renders the statistics window (host readback, once). Throws std::invalid_argument for a
  // scale that is not a multiple of kScaleQuantum or settings out of range.
  ProceduralGuidance(vk::Context& ctx, const pptbf::Params& params, const ProceduralGuidanceSettings& settings);
  ~ProceduralGuidance() override;

  // Host-only changes; the next record() re-runs only the passes after the field.
  void setForegroundFraction(double t);
  void setEpsilon(double epsilon);
  void setChi(float chi);
  const ProceduralGuidanceSettings& settings() const { return settings_; }
  const structure::StructureThreshold& threshold() const { return *threshold_; }
  structure::StructureSettings structureSettings() const;

  void record(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst) override;
  // Cut: the PPTBF of a rect not rendered yet in bands of rows of about partPixels padded pixels
  // (PptbfPass's row ranges), the structure passes and the pack after the last band.
  vk::Sequence& recordSplit(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst, const Split& split,
                            long long partPixels) override;

  // Submits and downloads the guidance of one level's rect (rect.area() vec4, bottom-up).
  std::vector<glm::vec4> read(int level, const Rect& rect);
  // The finest level's guidance of `window` (w·h vec4, bottom-up), cut from `rect` ⊇ window, the
  // rect the synthesizer computes there (planLevels(window, …)[0].rect), so the values are the
  // ones the synthesis saw (the quality metrics' target).
  std::vector<glm::vec4> readWindow(const Rect& rect, const Rect& window);

  // The unpadded PPTBF window of a level's rect (see Geometry above).
  pptbf::Window levelWindow(int level, const Rect& rect) const;
  // The jump flood of a level: settings().jfa with its clamp lowered to where the level's
  // distance code saturates (coarse levels: 2^level finer pixels per level pixel), and the
  // padding it needs. Same codes as the full clamp; far fewer PPTBF pixels at coarse levels.
  structure::JfaConfig levelJfa(int level) const;
  int pad(int level) const;
  long long pptbfEvaluations() const { return pptbfEvaluations_; }
  long long structureRecords() const { return structureRecords_; }
  size_t cachedRects() const { return entries_.size(); }
  size_t cachedBytes() const { return cachedBytes_; }

 private:
  struct Entry;
  using Key = std::tuple<int, int, int, int, int>;  // level, x0, y0, w, h
  Entry& entry(int level, const Rect& rect);
  static size_t entryBytes(int w, int h, int pad, bool transition);

  vk::Context& ctx_;
  pptbf::Params params_;
  ProceduralGuidanceSettings settings_;
  std::unique_ptr<structure::StructureThreshold> threshold_, thresholdB_;
  std::unique_ptr<vk::ComputePipeline> pack_;
  std::map<Key, std::unique_ptr<Entry>> entries_;
  uint64_t useClock_ = 0;
  size_t cachedBytes_ = 0;
  long long pptbfEvaluations_ = 0, structureRecords_ = 0;
};

// The host mirror of the pack step (tests): one packed pixel from the pipeline's level outputs.
glm::vec4 packGuidance(float levelDistance, const structure::GuidancePixel& g, int level, int nLabels,
                       const CodeParams& code);

}  // namespace spt::synthesis
