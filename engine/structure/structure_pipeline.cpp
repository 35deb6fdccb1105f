#include "engine/structure/structure_pipeline.h"

#include <cmath>
#include <stdexcept>

#include "engine/pptbf/transition.h"
#include "engine/structure/threshold_reference.h"

namespace spt::structure {

pptbf::Window referenceStatisticsWindow() { return pptbf::Window{0.0, 0.0, 1.0, 400, 400}; }

pptbf::Window paddedWindow(const pptbf::Window& w, int pad) {
  pptbf::Window p = w;
  p.ox = w.ox - double(pad) * w.scale;
  p.oy = w.oy - double(pad) * w.scale;
  p.width = w.width + 2 * pad;
  p.height = w.height + 2 * pad;
  return p;
}

StructureThreshold::StructureThreshold(std::vector<float> statsField, double foregroundFraction,
                                       pptbf::PercentileMode mode)
    : field_(std::move(statsField)), table_(field_), mode_(mode) {
  setForegroundFraction(foregroundFraction);
}

void StructureThreshold::setForegroundFraction(double t) {
  if (!(t >= 0.0 && t <= 1.0)) throw std::invalid_argument("StructureThreshold: foreground fraction outside [0, 1]");
  fraction_ = t;
  stats_ = pptbf::computeThresholdStats(field_, float(t), mode_);
  value_ = rawThreshold(stats_);
  rank_ = table_.rank(value_);
}

Band StructureThreshold::band(double epsilon) const {
  if (!(epsilon > 0.0)) return Band{value_, value_};
  return Band{table_.value(rank_ - epsilon), table_.value(rank_ + epsilon)};
}

StructureSettings makeSettings(const StructureThreshold& threshold, double epsilon, float chi, int nLabels) {
  StructureSettings s;
  s.threshold = threshold.value();
  s.band = threshold.band(epsilon);
  s.chi = chi;
  s.nLabels = nLabels;
  return s;
}

StructureSettings makeTransitionSettings(const StructureThreshold& a, const StructureThreshold& b, double epsilon,
                                         float chi, int nLabels) {
  StructureSettings s = makeSettings(a, epsilon, chi, nLabels);
  s.transition = true;
  s.thresholdB = b.value();
  s.bandB = b.band(epsilon);
  s.sideA = pptbf::blendSide(a.field(), a.value());
  s.sideB = pptbf::blendSide(b.field(), b.value());
  return s;
}

namespace {
int paddedSize(int n, int pad, const char* what) {
  if (n <= 0) throw std::invalid_argument(std::string("StructurePipeline: ") + what + " must be > 0");
  if (n + 2 * pad > kJfaMaxSize)
    throw std::invalid_argument(std::string("StructurePipeline: ") + what + " + padding exceeds " +
                                std::to_string(kJfaMaxSize));
  return n + 2 * pad;
}
}  // namespace

StructurePipeline::StructurePipeline(vk::Context& ctx, const vk::Buffer& field, const vk::Buffer& label,
                                     int width, int height, const JfaConfig& config, const vk::Buffer* transition)
    : width_(width),
      height_(height),
      pad_(jfaPadding(config)),
      config_(config),
      hasTransition_(transition != nullptr),
      threshold_(ctx, field, paddedSize(width, pad_, "width"), paddedSize(height, pad_, "height"), transition),
      jfa_(ctx, threshold_.binary(), width + 2 * pad_, height + 2 * pad_, config),
      guidance_(ctx, field, label, jfa_.distance(), width + 2 * pad_, height + 2 * pad_, transition) {}

GuidanceParams StructurePipeline::guidanceParams(const StructureSettings& s) const {
  GuidanceParams p;
  p.nLabels = s.nLabels;
  p.chi = s.chi;
  p.band = s.band;
  p.codeRange = float(config_.clamp);
  p.codePower = s.codePower;
  return p;
}

unsigned StructurePipeline::pending(const StructureSettings& s) const {
  const StructureSettings* last = state_.assumed();
  if (!last) return kAll;
  if (s.threshold != last->threshold && !(std::isnan(s.threshold) && std::isnan(last->threshold))) return kAll;
  if (s.transition != last->transition ||
      (s.transition && (s.thresholdB != last->thresholdB || !(s.sideA == last->sideA) || !(s.sideB == last->sideB))))
    return kAll;
  return s == *last ? kNone : kGuidance;
}

unsigned StructurePipeline::record(vk::Sequence& seq, const StructureSettings& s) {
  if (s.nLabels < 1) throw std::invalid_argument("StructurePipeline: nLabels < 1");
  if (s.transition && !hasTransition_) throw std::invalid_argument("StructurePipeline: transition settings without a t buffer");
  const unsigned stages = pending(s);
  if (stages & kThreshold) {
    if (s.transition)
      threshold_.recordTransition(seq, s.sideA, s.sideB);
    else
      threshold_.record(seq, s.threshold);
    ++thresholdRecords_;
  }
  if (stages & kJumpFlood) {
    jfa_.record(seq);
    ++jumpFloodRecords_;
  }
  if (stages & kGuidance) {
    guidance_.record(seq, guidanceParams(s), s.transition ? &s.bandB : nullptr, s.sideA, s.sideB);
    ++guidanceRecords_;
  }
  state_.recorded(seq, s, stages != kAll);
  return stages;
}

unsigned StructurePipeline::recordAll(vk::Sequence& seq, const StructureSettings& s) {
  invalidate();
  return record(seq, s);
}

StructureMaps StructurePipeline::readCore(vk::Context& ctx) const {
  const int PW = paddedWidth(), PH = paddedHeight();
  const std::size_t n = std::size_t(PW) * std::size_t(PH);
  std::vector<uint32_t> binary(n);
  std::vector<float> distance(n);
  std::vector<GuidancePixel> guidance(n);
  vk::download(ctx, threshold_.binary(), binary.data(), n * sizeof(uint32_t));
  vk::download(ctx, jfa_.distance(), distance.data(), n * sizeof(float));
  vk::download(ctx, guidance_.guidance(), guidance.data(), n * sizeof(GuidancePixel));
  StructureMaps m;
  m.binary = Binary(width_, height_);
  m.distance = Grid<float>(width_, height_);
  m.guidance = Grid<GuidancePixel>(width_, height_);
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i) {
      const std::size_t k = std::size_t(i + pad_) + std::size_t(j + pad_) * std::size_t(PW);
      m.binary(i, j) = binary[k] ? 1 : 0;
      m.distance(i, j) = distance[k];
      m.guidance(i, j) = guidance[k];
    }
  return m;
}

}  // namespace spt::structure
