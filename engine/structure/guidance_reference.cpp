#include "engine/structure/guidance_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/structure/edt_reference.h"
#include "engine/structure/structure_make.h"

namespace spt::structure {

PercentileTable::PercentileTable(std::vector<float> sample) {
  sample.erase(std::remove_if(sample.begin(), sample.end(), [](float v) { return !std::isfinite(v); }),
               sample.end());
  std::sort(sample.begin(), sample.end());
  if (sample.empty()) throw std::invalid_argument("PercentileTable: no finite value");
  sorted_ = std::move(sample);
}

float PercentileTable::value(double q) const {
  const std::size_t n = sorted_.size();
  if (!(q > 0.0)) return -std::numeric_limits<float>::infinity();
  if (q >= 1.0) return sorted_.back();
  const double k = std::ceil(q * double(n)) - 1.0;
  return sorted_[std::size_t(std::clamp(k, 0.0, double(n - 1)))];
}

double PercentileTable::rank(float v) const {
  return double(std::upper_bound(sorted_.begin(), sorted_.end(), v) - sorted_.begin()) /
         double(sorted_.size());
}

float thresholdValue(const PercentileTable& stats, double t) { return stats.value(1.0 - t); }

Band chiBand(const PercentileTable& stats, double t, double epsilon) {
  const double P = 1.0 - t;
  if (!(epsilon > 0.0)) {
    const float T = stats.value(P);
    return Band{T, T};
  }
  return Band{stats.value(P - epsilon), stats.value(P + epsilon)};
}

uint32_t thresholdBinary(float field, float threshold) { return field > threshold ? 1u : 0u; }

uint32_t labelFromValue(float ell, int nLabels) {
  const float l = ell > 0.0f ? ell : 0.0f;  // also NaN → 0
  const float scaled = float(nLabels) * l;
  const uint32_t k = scaled < float(nLabels) ? uint32_t(scaled) : uint32_t(nLabels - 1);
  return 1u + k;
}

uint32_t guidanceLabel(bool foreground, float ell, int nLabels) {
  return foreground ? labelFromValue(ell, nLabels) : 0u;
}

float signedDistanceCode(float d, float range, float power) {
  const float m = std::pow(std::min(std::fabs(d) / range, 1.0f), power);
  return d > 0.0f ? m : -m;
}

// 0.5 + 0.5·(−s) is 0.5 − 0.5·s exactly, so this is the shader's unitDistanceCode bit for bit.
float unitDistanceCode(float d, float range, float power) { return 0.5f + 0.5f * signedDistanceCode(d, range, power); }

float guidanceChi(float field, float bandLo, float bandHi, float chi) {
  return (bandLo < field && field <= bandHi) ? 0.0f : chi;
}

GuidancePixel guidancePixel(float field, float ell, float sd, const GuidanceParams& p) {
  GuidancePixel g;
  g.code = unitDistanceCode(sd, p.codeRange, p.codePower);
  g.chi = guidanceChi(field, p.band.lo, p.band.hi, p.chi);
  g.label = guidanceLabel(sd > 0.0f, ell, p.nLabels);
  return g;
}

Grid<uint32_t> thresholdGrid(const Grid<float>& field, float threshold) {
  Grid<uint32_t> out(field.width, field.height);
  for (std::size_t k = 0; k < out.size(); ++k) out.data[k] = thresholdBinary(field.data[k], threshold);
  return out;
}

Grid<GuidancePixel> proceduralGuidance(const Grid<float>& field, const Grid<float>& ell,
                                       const Grid<float>& sd, const GuidanceParams& p) {
  if (p.nLabels < 1) throw std::invalid_argument("proceduralGuidance: nLabels < 1");
  Grid<GuidancePixel> out(field.width, field.height);
  for (std::size_t k = 0; k < out.size(); ++k)
    out.data[k] = guidancePixel(field.data[k], ell.data[k], sd.data[k], p);
  return out;
}

ExemplarGuidance exemplarGuidance(const Binary& structure, const ExemplarGuidanceOptions& o) {
  ExemplarGuidance out;
  out.structure = o.majority ? majority3x3(structure) : structure;
  out.distance = signedDistance(out.structure, o.codeRange);
  out.labels = exemplarLabels(out.structure, o.labels);
  out.guidance = Grid<GuidancePixel>(structure.width, structure.height);
  for (std::size_t k = 0; k < out.guidance.size(); ++k) {
    GuidancePixel& g = out.guidance.data[k];
    g.code = unitDistanceCode(out.distance.data[k], o.codeRange, o.codePower);
    g.chi = 1.0f;
    g.label = out.labels.label.data[k];
  }
  return out;
}

}  // namespace spt::structure
