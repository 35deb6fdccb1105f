#include "engine/synthesis/procedural_guidance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/sequence.h"

namespace spt::synthesis {

double quantizeScale(double s) {
  if (!(s > 0.0) || !std::isfinite(s)) throw std::invalid_argument("scale must be a positive number");
  return std::max(1.0, std::round(s / kScaleQuantum)) * kScaleQuantum;
}

glm::vec4 packGuidance(float d, const structure::GuidancePixel& g, int level, int nLabels, const CodeParams& code) {
  const float spacing = float(1 << level);
  const float a = (std::abs(d) - 0.5f) * spacing + 0.5f;
  const float m = std::pow(std::min(a / code.range, 1.0f), code.power);
  return glm::vec4(d > 0.0f ? m : -m, float(g.label) / float(nLabels), g.chi, 0.0f);
}

using gpu::PackPush;

struct ProceduralGuidance::Entry {
  Entry(vk::Context& ctx, vk::ComputePipeline& pack, const pptbf::Params& params, const ProceduralGuidanceSettings& s,
        const pptbf::BlendSide& sideA, const pptbf::BlendSide& sideB, int w, int h, const structure::JfaConfig& jfa)
      : pass(s.transition ? nullptr : std::make_unique<pptbf::PptbfPass>(ctx, w + 2 * structure::jfaPadding(jfa),
                                                                          h + 2 * structure::jfaPadding(jfa))),
        tpass(s.transition ? std::make_unique<pptbf::TransitionPass>(ctx, w + 2 * structure::jfaPadding(jfa),
                                                                     h + 2 * structure::jfaPadding(jfa))
                           : nullptr),
        pipe(ctx, tpass ? tpass->field() : pass->field(), tpass ? tpass->label() : pass->label(), w, h, jfa,
             tpass ? &tpass->transition() : nullptr),
        packed(ctx, size_t(w) * h * sizeof(glm::vec4)) {
    if (pass) pass->setParams(params);
    if (tpass) {
      tpass->setParams(params, s.to);
      tpass->setBlendSides(sideA, sideB);
    }
    set = pack.makeSet(vk::named({{gpu::kPackBindingDistance, &pipe.jumpFloodPass().distance()},
                                  {gpu::kPackBindingGuidance, &pipe.guidancePass().guidance()},
                                  {gpu::kPackBindingPacked, &packed}}));
  }
  std::unique_ptr<pptbf::PptbfPass> pass;
  std::unique_ptr<pptbf::TransitionPass> tpass;  // a transition: instead of pass
  structure::StructurePipeline pipe;
  vk::Buffer packed;
  VkDescriptorSet set = VK_NULL_HANDLE;
  vk::TrackedState<bool> rendered;  // the field holds the rect's PPTBF
  uint64_t lastUse = 0;
  size_t bytes = 0;
};

namespace {
void checkSettings(const ProceduralGuidanceSettings& s) {
  if (!(s.scale > 0.0) || std::abs(s.scale / kScaleQuantum - std::round(s.scale / kScaleQuantum)) > 1e-9)
    throw std::invalid_argument("procedural guidance: the scale must be a positive multiple of 1/512 (quantizeScale)");
  if (!(s.epsilon >= 0.0 && s.epsilon <= 0.5)) throw std::invalid_argument("procedural guidance: epsilon outside [0, 0.5]");
  if (!(s.chi >= 0.0f && s.chi <= 1.0f)) throw std::invalid_argument("procedural guidance: chi outside [0, 1]");
  if (s.nLabels < 1) throw std::invalid_argument("procedural guidance: nLabels must be >= 1");
  if (!(s.code.range > 0.0f) || !(s.code.power > 0.0f)) throw std::invalid_argument("procedural guidance: bad code parameters");
}
}  // namespace

ProceduralGuidance::ProceduralGuidance(vk::Context& ctx, const pptbf::Params& params,
                                       const ProceduralGuidanceSettings& settings)
    : ctx_(ctx), params_(params), settings_(settings) {
  checkSettings(settings_);
  pptbf::FieldRenderer renderer(ctx_);
  pptbf::FieldImage stats = renderer.render(params_, structure::referenceStatisticsWindow(), false);
  threshold_ = std::make_unique<structure::StructureThreshold>(std::move(stats.value), settings_.foregroundFraction);
  if (settings_.transition) {
    pptbf::FieldImage statsB = renderer.render(settings_.to, structure::referenceStatisticsWindow(), false);
    thresholdB_ = std::make_unique<structure::StructureThreshold>(std::move(statsB.value), settings_.foregroundFractionB);
  }
  pack_ = std::make_unique<vk::ComputePipeline>(
      ctx_, "synth_guidance_pack",
      std::vector<VkDescriptorType>(3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER), uint32_t(sizeof(PackPush)));
}

ProceduralGuidance::~ProceduralGuidance() = default;

void ProceduralGuidance::setForegroundFraction(double t) {
  threshold_->setForegroundFraction(t);
  settings_.foregroundFraction = t;
}
void ProceduralGuidance::setEpsilon(double e) {
  ProceduralGuidanceSettings s = settings_;
  s.epsilon = e;
  checkSettings(s);
  settings_ = s;
}
void ProceduralGuidance::setChi(float c) {
  ProceduralGuidanceSettings s = settings_;
  s.chi = c;
  checkSettings(s);
  settings_ = s;
}

structure::StructureSettings ProceduralGuidance::structureSettings() const {
  if (thresholdB_)
    return structure::makeTransitionSettings(*threshold_, *thresholdB_, settings_.epsilon, settings_.chi, settings_.nLabels);
  return structure::makeSettings(*threshold_, settings_.epsilon, settings_.chi, settings_.nLabels);
}

structure::JfaConfig ProceduralGuidance::levelJfa(int level) const {
  // The code saturates where (|d| − ½)·2^level + ½ ≥ range: distances from
  // ⌈(range − ½)/2^level + ½⌉ on all give code ±1, so the jump flood may stop there.
  structure::JfaConfig c = settings_.jfa;
  const double need = std::ceil((double(settings_.code.range) - 0.5) / double(int64_t(1) << level) + 0.5);
  c.clamp = std::min(c.clamp, std::max(1, int(need)));
  return c;
}

int ProceduralGuidance::pad(int level) const { return structure::jfaPadding(levelJfa(level)); }

pptbf::Window ProceduralGuidance::levelWindow(int level, const Rect& rect) const {
  const double sp = double(int64_t(1) << level), s = settings_.scale;
  pptbf::Window w;
  w.ox = (sp * rect.x0 + (sp - 1.0) / 2.0) * s;
  w.oy = (sp * rect.y0 + (sp - 1.0) / 2.0) * s;
  w.scale = sp * s;
  w.width = rect.w;
  w.height = rect.h;
  return w;
}

size_t ProceduralGuidance::entryBytes(int w, int h, int pad, bool transition) {
  // Per padded pixel: field, ℓ, miss list, binary, two seed words, distance (4 B each) and the
  // guidance pixel (16 B); per core pixel the packed vec4; plus the fixed caches (≈ 1.5 MB). A
  // transition adds t and the two sides' plain fields and ℓ (5 floats) and a PptbfPass per side.
  const size_t padded = size_t(w + 2 * pad) * size_t(h + 2 * pad);
  const size_t plain = padded * (7 * 4 + 16) + size_t(w) * h * 16 + (size_t(3) << 19);
  return transition ? plain + padded * 5 * 4 + 2 * (padded * 3 * 4 + (size_t(3) << 19)) : plain;
}

ProceduralGuidance::Entry& ProceduralGuidance::entry(int level, const Rect& rect) {
  const Key key{level, rect.x0, rect.y0, rect.w, rect.h};
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    const structure::JfaConfig jfa = levelJfa(level);
    const size_t bytes = entryBytes(rect.w, rect.h, structure::jfaPadding(jfa), settings_.transition);
    // Least recently used first; retired, since a pending sequence may still read them.
    while (!entries_.empty() && cachedBytes_ + bytes > settings_.cacheBytes) {
      auto lru = std::min_element(entries_.begin(), entries_.end(),
                                  [](const auto& a, const auto& b) { return a.second->lastUse < b.second->lastUse; });
      cachedBytes_ -= lru->second->bytes;
      ctx_.retire(std::move(lru->second));
      entries_.erase(lru);
    }
    const structure::StructureSettings ss = structureSettings();  // the scales the structure passes use
    auto e = std::make_unique<Entry>(ctx_, *pack_, params_, settings_, ss.sideA, ss.sideB, rect.w, rect.h, jfa);
    e->bytes = bytes;
    cachedBytes_ += bytes;
    it = entries_.emplace(key, std::move(e)).first;
  }
  it->second->lastUse = ++useClock_;
  return *it->second;
}

void ProceduralGuidance::record(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst) {
  recordSplit(seq, level, rect, dst, {}, 0);
}

vk::Sequence& ProceduralGuidance::recordSplit(vk::Sequence& first, int level, const Rect& rect, vk::Buffer& dst,
                                              const Split& split, long long partPixels) {
  if (level < 0 || level > 20 || rect.w <= 0 || rect.h <= 0)
    throw std::invalid_argument("procedural guidance: bad level or rectangle");
  const size_t bytes = size_t(rect.area()) * sizeof(glm::vec4);
  if (dst.size() < bytes) throw std::invalid_argument("procedural guidance: destination buffer too small");
  vk::Sequence* part = &first;
  Entry& e = entry(level, rect);
  if (!e.rendered.assumed()) {
    const pptbf::Window w = structure::paddedWindow(levelWindow(level, rect), e.pipe.pad());
    if (e.tpass) {
      const std::vector<float> t = pptbf::transitionField(settings_.map, w);
      e.tpass->record(*part, w, t);
    } else {
      // Bands of whole rows (the same commands as one record, split by rows: PptbfPass's row
      // ranges give the same pixels). A coarse level's pixel costs more (its windows have few
      // pixels per point-set key, so they skip the caches: ≈ 1.5 µs against 0.5 on lavapipe at
      // levels 3–5): weighted 1 + level/2.
      const double weight = 1.0 + 0.5 * level;
      const int rows = split && partPixels > 0
                           ? int(std::clamp<long long>((long long)(double(partPixels) / weight) / w.width, 8, w.height))
                           : w.height;
      for (int r0 = 0; r0 < w.height; r0 += rows) {
        if (r0 > 0) part = &split(*part);
        e.pass->record(*part, w, r0, std::min(r0 + rows, w.height));
      }
      // The structure passes (a dozen small dispatches: ≈ 6 ms on lavapipe at any size) in a
      // part of their own when the last band is already a part's worth.
      const long long lastBand = (long long)(w.height - (w.height - 1) / rows * rows) * w.width;
      if (split && partPixels > 0 && 2.0 * weight * double(lastBand) >= double(partPixels)) part = &split(*part);
    }
    e.pipe.invalidate();
    e.rendered.recorded(*part, true, false);  // the last band's sequence: rendered once it is submitted
    ++pptbfEvaluations_;
  }
  vk::Sequence& seq = *part;
  if (e.pipe.record(seq, structureSettings()) != 0) ++structureRecords_;
  const PackPush push{uint32_t(rect.w), uint32_t(rect.h), uint32_t(e.pipe.paddedWidth()), uint32_t(e.pipe.pad()),
                      float(1 << level), settings_.code.range, settings_.code.power, float(settings_.nLabels)};
  pack_->dispatch(seq, e.set, &push, vk::groupsFor(uint32_t(rect.w), 16), vk::groupsFor(uint32_t(rect.h), 16));
  vk::computeBarrier(seq);
  vk::beforeTransferWrite(seq);  // dst may still be read by earlier work
  vk::recordCopy(seq, e.packed, dst, bytes);
  vk::transferBarrier(seq);
  return seq;
}

std::vector<glm::vec4> ProceduralGuidance::read(int level, const Rect& rect) {
  vk::Buffer out(ctx_, size_t(rect.area()) * sizeof(glm::vec4));
  ctx_.submit([&](vk::Sequence& seq) { record(seq, level, rect, out); });
  std::vector<glm::vec4> v(size_t(rect.area()));
  vk::download(ctx_, out, v.data(), v.size() * sizeof(glm::vec4));
  return v;
}

std::vector<glm::vec4> ProceduralGuidance::readWindow(const Rect& rect, const Rect& window) {
  if (!rect.contains(window)) throw std::invalid_argument("procedural guidance: the window is not inside the rect");
  const std::vector<glm::vec4> g = read(0, rect);
  std::vector<glm::vec4> out(size_t(window.area()));
  for (int y = 0; y < window.h; ++y)
    for (int x = 0; x < window.w; ++x)
      out[size_t(y) * window.w + x] = g[size_t(window.y0 - rect.y0 + y) * rect.w + (window.x0 - rect.x0 + x)];
  return out;
}

}  // namespace spt::synthesis
