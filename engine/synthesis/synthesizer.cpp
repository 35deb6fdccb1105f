#include "engine/synthesis/synthesizer.h"

#include <algorithm>
#include <stdexcept>

#include "engine/vk/context.h"

namespace spt::synthesis {
namespace {

constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;

struct InitPush {
  glm::ivec2 origin, size, exSize;
  int level, spacing, block, candidates;
  uint32_t seed;
  int guidanceQ, lambdaQ;
};
struct UpsamplePush {
  glm::ivec2 origin, size, srcOrigin, srcSize, exSize;
  int level, spacing, upsample;
  uint32_t seed;
  int jitterQ;
};
struct CorrectPush {
  glm::ivec2 origin, size, exSize, parity;
  int level, spacing;
  uint32_t seed;
  int pass, randomSamples, randomRadius, guidanceQ, lambdaQ, penaltyQ;
  int kCount, kStride, kPenaltyQ;
};
struct CommitPush {
  glm::ivec2 origin, size, parity;
};
struct LookupPush {
  glm::ivec2 origin, size, window, windowSize, exSize;
  int nMaps;
};

template <class T>
vk::Buffer deviceBuffer(vk::Context& ctx, const std::vector<T>& data) {
  vk::Buffer b(ctx, std::max<size_t>(data.size() * sizeof(T), 16));
  if (!data.empty()) vk::upload(ctx, b, data.data(), data.size() * sizeof(T));
  return b;
}

glm::ivec2 origin(const Rect& r) { return {r.x0, r.y0}; }
glm::ivec2 size(const Rect& r) { return {r.w, r.h}; }

}  // namespace

struct Synthesizer::Level {
  size_t capacity = 0;  // pixels
  vk::Buffer state, scratch, guide;
  VkDescriptorSet initSet = VK_NULL_HANDLE, upSet = VK_NULL_HANDLE, jitterSet = VK_NULL_HANDLE,
                  correctSet = VK_NULL_HANDLE, commitSet = VK_NULL_HANDLE;
};

glm::ivec2 fileCoordinate(glm::ivec2 u, int exemplarHeight) { return {u.x, exemplarHeight - 1 - u.y}; }

Synthesizer::Synthesizer(vk::Context& ctx, std::shared_ptr<const ExemplarAnalysis> exemplar, Params params)
    : ctx_(ctx), ex_(std::move(exemplar)) {
  if (!ex_) throw std::invalid_argument("synthesis: no exemplar analysis");
  setParams(params);
  const ExemplarAnalysis& ex = *ex_;
  std::vector<int32_t> app, nbh, eg;
  std::vector<uint32_t> kcoh;
  for (const auto& L : ex.level) {
    kcoh.insert(kcoh.end(), L.kcoh.begin(), L.kcoh.end());
    app.insert(app.end(), L.app.begin(), L.app.end());
    nbh.insert(nbh.end(), L.nbh.begin(), L.nbh.end());
    eg.insert(eg.end(), L.guide.begin(), L.guide.end());
  }
  std::vector<float> maps;
  for (const auto& m : ex.maps) maps.insert(maps.end(), m.rgba.begin(), m.rgba.end());
  app_ = deviceBuffer(ctx, app);
  nbh_ = deviceBuffer(ctx, nbh);
  eguide_ = deviceBuffer(ctx, eg);
  kcoh_ = deviceBuffer(ctx, kcoh);
  // Per level, the projection transposed for the uniform buffer of synth_correct:
  // [(t·4 + c)·2 + h][j] = proj[k = 4h + j][t][c].
  for (const auto& L : ex.level) {
    std::vector<int32_t> tr(size_t(kNbhTaps) * kAppDims * kNbhDims);
    for (int t = 0; t < kNbhTaps; ++t)
      for (int c = 0; c < kAppDims; ++c)
        for (int k = 0; k < kNbhDims; ++k)
          tr[((size_t(t) * kAppDims + c) * 2 + k / 4) * 4 + k % 4] = L.proj[(size_t(k) * kNbhTaps + t) * kAppDims + c];
    projLevel_.push_back(deviceBuffer(ctx, tr));
  }
  maps_ = deviceBuffer(ctx, maps);
  init_ = std::make_unique<vk::ComputePipeline>(ctx, "synth_init", std::vector{kSB, kSB, kSB}, sizeof(InitPush));
  upsample_ = std::make_unique<vk::ComputePipeline>(ctx, "synth_upsample", std::vector{kSB, kSB}, sizeof(UpsamplePush));
  correct_ = std::make_unique<vk::ComputePipeline>(ctx, "synth_correct",
                                                   std::vector{kSB, kSB, kSB, kSB, kSB, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, kSB, kSB},
                                                   sizeof(CorrectPush));
  commit_ = std::make_unique<vk::ComputePipeline>(ctx, "synth_commit", std::vector{kSB, kSB}, sizeof(CommitPush));
  lookup_ = std::make_unique<vk::ComputePipeline>(ctx, "synth_lookup", std::vector{kSB, kSB, kSB, kSB}, sizeof(LookupPush));
  for (int k = 0; k < ex.levels; ++k) level_.push_back(std::make_unique<Level>());
  timestamps_ = std::make_unique<vk::Timestamps>(ctx, uint32_t(ex.levels + 3));
}

std::vector<double> Synthesizer::lastTimings() const {
  std::vector<double> t;
  if (!timestamps_->supported()) return t;
  for (int i = 0; i < ex_->levels + 2; ++i) t.push_back(timestamps_->elapsedMs(uint32_t(i), uint32_t(i + 1)));
  return t;
}

Synthesizer::~Synthesizer() = default;

void Synthesizer::setParams(const Params& p) {
  if (p.initBlock != ex_->initBlock)
    throw std::invalid_argument("synthesis: init block " + std::to_string(p.initBlock) +
                                " differs from the exemplar analysis' " + std::to_string(ex_->initBlock));
  if (p.initCandidates < 1 || p.randomSamples < 0 || p.randomRadius < 1 || p.passesCoarse < 0 ||
      p.passesFinest < 0 || p.kCoherence < 0)
    throw std::invalid_argument("synthesis: invalid parameters");
  params_ = p;
  params_.levels = ex_->levels;
}

void Synthesizer::ensureCapacity(const std::vector<LevelPlan>& plan, const Rect& window) {
  bool changed = false;
  for (size_t k = 0; k < plan.size(); ++k) {
    Level& L = *level_[k];
    const size_t need = size_t(plan[k].rect.area());
    if (need <= L.capacity) continue;
    const size_t cap = need + need / 4;
    L.state = vk::Buffer(ctx_, cap * sizeof(glm::ivec2));
    L.scratch = vk::Buffer(ctx_, cap * sizeof(glm::ivec2));
    L.guide = vk::Buffer(ctx_, cap * sizeof(glm::vec4));
    L.capacity = cap;
    changed = true;
  }
  const size_t wn = size_t(window.area());
  if (wn > outCapacity_) {
    outCapacity_ = wn;
    outCoords_ = vk::Buffer(ctx_, wn * sizeof(glm::ivec2));
    outMaps_ = vk::Buffer(ctx_, std::max<size_t>(1, ex_->maps.size()) * wn * sizeof(glm::vec4));
    changed = true;
  }
  if (changed) bindSets();
}

void Synthesizer::bindSets() {
  auto set = [](vk::ComputePipeline& p, VkDescriptorSet& s, const std::vector<const vk::Buffer*>& b) {
    if (s == VK_NULL_HANDLE) s = p.makeSet(b);
    else p.updateSet(s, b);
  };
  for (size_t k = 0; k < level_.size(); ++k) {
    Level& L = *level_[k];
    if (!L.state.valid()) continue;
    set(*init_, L.initSet, {&L.state, &eguide_, &L.guide});
    set(*upsample_, L.jitterSet, {&L.state, &L.scratch});
    if (k + 1 < level_.size() && level_[k + 1]->state.valid())
      set(*upsample_, L.upSet, {&level_[k + 1]->state, &L.state});
    set(*correct_, L.correctSet, {&L.state, &L.scratch, &app_, &nbh_, &eguide_, &projLevel_[k], &L.guide, &kcoh_});
    set(*commit_, L.commitSet, {&L.scratch, &L.state});
  }
  if (level_[0]->state.valid() && outCoords_.valid())
    set(*lookup_, lookupSet_, {&level_[0]->state, &maps_, &outCoords_, &outMaps_});
}

void Synthesizer::record(VkCommandBuffer cmd, const Rect& window, GuidanceSource& guidance) {
  const ExemplarAnalysis& ex = *ex_;
  const auto plan = planLevels(window, params_, ex.levels);
  ensureCapacity(plan, window);
  const glm::ivec2 exSize(ex.width, ex.height);
  const Params& p = params_;
  const bool ts = timestamps_->supported();
  uint32_t tsIndex = 0;
  if (ts) {
    timestamps_->reset(cmd);
    timestamps_->write(cmd, tsIndex++);
  }
  for (int k = ex.levels - 1; k >= 0; --k) guidance.record(cmd, k, plan[k].rect, level_[k]->guide);
  vk::computeBarrier(cmd);
  if (ts) timestamps_->write(cmd, tsIndex++);

  for (int k = ex.levels - 1; k >= 0; --k) {
    Level& L = *level_[k];
    const LevelPlan& pl = plan[k];
    const Rect& r = pl.rect;
    const uint32_t gx = vk::groupsFor(uint32_t(r.w), 8), gy = vk::groupsFor(uint32_t(r.h), 8);
    if (k == ex.levels - 1) {
      InitPush ip{origin(r), size(r), exSize, k, pl.spacing, p.initBlock, p.initCandidates,
                  p.seed, p.guidanceQ(), p.lambdaQ()};
      const uint32_t blocks = uint32_t((r.w / p.initBlock) * (r.h / p.initBlock));
      init_->dispatch(cmd, L.initSet, &ip, vk::groupsFor(blocks, 64));
      vk::computeBarrier(cmd);
      // Jitter of the initialization: state → scratch, copied back (src and dst stay distinct).
      UpsamplePush up{origin(r), size(r), origin(r), size(r), exSize, k, pl.spacing, 0, p.seed, p.jitterQ(k)};
      upsample_->dispatch(cmd, L.jitterSet, &up, gx, gy);
      vk::computeBarrier(cmd);
      vk::recordCopy(cmd, L.scratch, L.state, size_t(r.area()) * sizeof(glm::ivec2));
      vk::transferBarrier(cmd);
    } else {
      const Rect& pr = plan[k + 1].rect;
      UpsamplePush up{origin(r), size(r), origin(pr), size(pr), exSize, k, pl.spacing, 1, p.seed, p.jitterQ(k)};
      upsample_->dispatch(cmd, L.upSet, &up, gx, gy);
      vk::computeBarrier(cmd);
    }
    for (int pass = 0; pass < pl.passes; ++pass)
      for (const glm::ivec2 par : {glm::ivec2(0, 0), glm::ivec2(1, 1), glm::ivec2(0, 1), glm::ivec2(1, 0)}) {
        CorrectPush cp{origin(r), size(r), exSize, par, k, pl.spacing, p.seed, pass,
                       p.randomSamples, p.randomRadius, p.guidanceQ(k, ex.levels), p.lambdaQ(), p.penaltyQ(),
                       std::clamp(p.kCoherence, 0, ex.kCoherence), ex.kCoherence, p.kPenaltyQ()};
        const uint32_t cx = vk::groupsFor(uint32_t(r.w + 1) / 2, 8), cy = vk::groupsFor(uint32_t(r.h + 1) / 2, 8);
        correct_->dispatch(cmd, L.correctSet, &cp, cx, cy);
        vk::computeBarrier(cmd);
        CommitPush mp{origin(r), size(r), par};
        commit_->dispatch(cmd, L.commitSet, &mp, cx, cy);
        vk::computeBarrier(cmd);
      }
    if (ts) timestamps_->write(cmd, tsIndex++);
  }
  LookupPush lp{origin(plan[0].rect), size(plan[0].rect), origin(window), size(window), exSize,
                int(ex.maps.size())};
  lookup_->dispatch(cmd, lookupSet_, &lp, vk::groupsFor(uint32_t(window.w), 8),
                    vk::groupsFor(uint32_t(window.h), 8));
  vk::computeBarrier(cmd);
  if (ts) timestamps_->write(cmd, tsIndex++);
}

SynthesisResult Synthesizer::synthesize(const Rect& window, GuidanceSource& guidance, bool withMaps) {
  ctx_.submit([&](VkCommandBuffer cmd) { record(cmd, window, guidance); });
  SynthesisResult res;
  res.window = window;
  const size_t wn = size_t(window.area());
  res.coords.resize(wn);
  vk::download(ctx_, outCoords_, res.coords.data(), wn * sizeof(glm::ivec2));
  if (withMaps) {
    std::vector<glm::vec4> all(wn * ex_->maps.size());
    if (!all.empty()) vk::download(ctx_, outMaps_, all.data(), all.size() * sizeof(glm::vec4));
    for (size_t m = 0; m < ex_->maps.size(); ++m)
      res.maps.emplace_back(all.begin() + m * wn, all.begin() + (m + 1) * wn);
  }
  return res;
}

void Synthesizer::synthesizeTiled(const Rect& window, int tile, GuidanceSource& guidance,
                                  const std::function<void(const SynthesisResult&)>& sink, bool withMaps) {
  if (tile < 1) throw std::invalid_argument("synthesis: tile size must be positive");
  for (int y = 0; y < window.h; y += tile)
    for (int x = 0; x < window.w; x += tile) {
      const Rect t{window.x0 + x, window.y0 + y, std::min(tile, window.w - x), std::min(tile, window.h - y)};
      sink(synthesize(t, guidance, withMaps));
    }
}

}  // namespace spt::synthesis
