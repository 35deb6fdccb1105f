#include "engine/synthesis/synthesizer.h"

#include <algorithm>
#include <stdexcept>

#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::synthesis {
namespace {

constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
// Read-only inputs of the hot kernels are uniform texel buffers (R32_UINT views): on lavapipe a
// texel fetch is one vector gather, a storage-buffer load a loop over the lanes.
constexpr VkDescriptorType kTB = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr VkBufferUsageFlags kTexelUsage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;

using gpu::CommitPush;
using gpu::CorrectPush;
using gpu::InitPush;
using gpu::LookupPush;
using gpu::UpsamplePush;

// A buffer for texel-buffer views: at most maxTexelBufferElements 4-byte texels.
vk::Buffer texelBuffer(vk::Context& ctx, size_t bytes, const char* what) {
  const uint64_t texels = (bytes + 3) / 4, limit = ctx.limits().maxTexelBufferElements;
  if (texels > limit)
    throw std::runtime_error(std::string("synthesis: ") + what + " needs " + std::to_string(texels) +
                             " texels, more than the device's maxTexelBufferElements (" + std::to_string(limit) + ")");
  return vk::Buffer(ctx, std::max<size_t>(bytes, 16), vk::MemoryUse::Device, kTexelUsage);
}

template <class T>
vk::Buffer deviceBuffer(vk::Context& ctx, const std::vector<T>& data, bool texel = false, const char* what = "") {
  vk::Buffer b = texel ? texelBuffer(ctx, data.size() * sizeof(T), what)
                       : vk::Buffer(ctx, std::max<size_t>(data.size() * sizeof(T), 16));
  if (!data.empty()) vk::upload(ctx, b, data.data(), data.size() * sizeof(T));
  return b;
}

// Two signed 16-bit values in one word (lo | hi << 16), unpacked by the kernels with
// bitfieldExtract. Appearance (|a| ≤ kAppClamp), projected neighbourhoods (|Ñ| ≤ ‖proj row‖·‖N‖
// ≤ 4101·10·kAppClamp / 4096 < 2^15) and guidance codes (|g| ≤ 1024) all fit.
uint32_t pack16(int32_t lo, int32_t hi) {
  if (lo < -32768 || lo > 32767 || hi < -32768 || hi > 32767)
    throw std::logic_error("synthesis: exemplar value outside 16 bits");
  return uint32_t(uint16_t(int16_t(lo))) | uint32_t(uint16_t(int16_t(hi))) << 16;
}
std::vector<uint32_t> packPairs(const std::vector<int32_t>& v) {
  std::vector<uint32_t> out(v.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) out[i] = pack16(v[2 * i], v[2 * i + 1]);
  return out;
}

constexpr const char* kPassKinds[] = {"guidance", "init", "upsample", "copy", "correct", "commit", "lookup"};
enum PassKind { kGuidancePass, kInitPass, kUpsamplePass, kCopyPass, kCorrectPass, kCommitPass, kLookupPass, kPassKindCount };

glm::ivec2 origin(const Rect& r) { return {r.x0, r.y0}; }
glm::ivec2 size(const Rect& r) { return {r.w, r.h}; }

}  // namespace

// One window's state: per level the coordinate map (state), the sub-pass scratch and the target
// guidance, with their descriptor sets; the outputs and their readback; the timestamps.
struct Synthesizer::Workspace::State {
  struct Level {
    size_t capacity = 0;  // pixels
    vk::Buffer state, scratch, guide;
    VkDescriptorSet initSet = VK_NULL_HANDLE, upSet = VK_NULL_HANDLE, jitterSet = VK_NULL_HANDLE,
                    correctSet = VK_NULL_HANDLE, commitSet = VK_NULL_HANDLE;
  };
  explicit State(Synthesizer& s) : syn(s), level(size_t(s.ex_->levels)) {}
  Synthesizer& syn;
  std::vector<Level> level;
  vk::Buffer outCoords, outMaps;
  size_t outCapacity = 0;
  vk::Buffer readCoords, readMaps, readGuide;  // host copies (readBack)
  VkDescriptorSet lookupSet = VK_NULL_HANDLE;
  uint64_t setsGeneration = 0;                 // the Synthesizer pipelines the sets were made for
  bool readMapsValid = false;
  Rect window, rect0;
  std::unique_ptr<vk::Timestamps> timestamps;  // one after every pass (see record())
  std::vector<int> tsKind;        // kind (index into kPassKinds) of the interval ending at query i
  std::vector<uint32_t> tsLevel;  // the queries of timings()' boundaries
  uint32_t tsCapacity = 0;

  // Grows the buffers to the plan; a replaced buffer is retired (a pending sequence may use it).
  void ensureCapacity(const std::vector<LevelPlan>& plan, const Rect& window);
  void makeSets();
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
  // Packed into 16-bit pairs (same order): app 2 words, nbh 4 words, eguide 1 word per pixel.
  app_ = deviceBuffer(ctx, packPairs(app), true, "the appearance stack");
  nbh_ = deviceBuffer(ctx, packPairs(nbh), true, "the neighbourhood stack");
  eguide_ = deviceBuffer(ctx, packPairs(eg), true, "the exemplar guidance");
  kcoh_ = deviceBuffer(ctx, kcoh, true, "the k-coherence sets");
  // Per level, the projection transposed for the RGBA32 texel buffer of synth_correct:
  // [(t·4 + c)·2 + h][j] = proj[k = 4h + j][t][c].
  for (const auto& L : ex.level) {
    std::vector<int32_t> tr(size_t(kNbhTaps) * kAppDims * kNbhDims);
    for (int t = 0; t < kNbhTaps; ++t)
      for (int c = 0; c < kAppDims; ++c)
        for (int k = 0; k < kNbhDims; ++k)
          tr[((size_t(t) * kAppDims + c) * 2 + k / 4) * 4 + k % 4] = L.proj[(size_t(k) * kNbhTaps + t) * kAppDims + c];
    projLevel_.push_back(deviceBuffer(ctx, tr, true, "a projection"));
  }
  maps_ = deviceBuffer(ctx, maps);
  using namespace gpu;
  init_ = std::make_unique<vk::ComputePipeline>(
      ctx, "synth_init", vk::named({{kInitBindingState, kSB}, {kInitBindingEGuide, kTB}, {kInitBindingTGuide, kTB}}),
      sizeof(InitPush));
  upsample_ = std::make_unique<vk::ComputePipeline>(
      ctx, "synth_upsample", vk::named({{kUpsampleBindingSrc, kSB}, {kUpsampleBindingDst, kSB}}), sizeof(UpsamplePush));
  makeCorrectPipeline();
  commit_ = std::make_unique<vk::ComputePipeline>(
      ctx, "synth_commit", vk::named({{kCommitBindingScratch, kSB}, {kCommitBindingState, kSB}}), sizeof(CommitPush));
  lookup_ = std::make_unique<vk::ComputePipeline>(
      ctx, "synth_lookup",
      vk::named({{kLookupBindingState, kSB}, {kLookupBindingMaps, kSB}, {kLookupBindingCoords, kSB},
                 {kLookupBindingOutMaps, kSB}}),
      sizeof(LookupPush));
  own_ = std::make_unique<Workspace>(*this);
}

Synthesizer::~Synthesizer() {
  // A pending sequence may still use the exemplar data and the pipelines' sets.
  own_.reset();
  for (vk::Buffer* b : {&app_, &nbh_, &eguide_, &maps_, &kcoh_}) ctx_.retire(std::move(*b));
  ctx_.retire(std::move(projLevel_));
  for (auto* p : {&init_, &upsample_, &correct_, &commit_, &lookup_}) ctx_.retire(std::move(*p));
}

int Synthesizer::kCount() const { return std::clamp(params_.kCoherence, 0, ex_->kCoherence); }

// synth_correct is specialized to the k-coherence count (its loop is compiled out at 0); a new
// count makes a new pipeline (the old one is retired with its sets), and every workspace makes
// its sets again from it.
void Synthesizer::makeCorrectPipeline() {
  if (correct_) ctx_.retire(std::move(correct_));
  correctK_ = kCount();
  using namespace gpu;
  std::vector<uint32_t> spec(1);
  spec[kCorrectSpecCount] = uint32_t(correctK_);
  correct_ = std::make_unique<vk::ComputePipeline>(
      ctx_, "synth_correct",
      vk::named({{kCorrectBindingState, kTB}, {kCorrectBindingScratch, kSB}, {kCorrectBindingApp, kTB},
                 {kCorrectBindingNbh, kTB}, {kCorrectBindingEGuide, kTB},
                 {kCorrectBindingProj, kTB}, {kCorrectBindingTGuide, kTB},
                 {kCorrectBindingKCoh, kTB}}),
      sizeof(CorrectPush), spec);
  // A pixel's words in one fetch (state, app: 2; nbh, tguide: 4).
  correct_->setTexelFormat(kCorrectBindingState, VK_FORMAT_R32G32_UINT);
  correct_->setTexelFormat(kCorrectBindingApp, VK_FORMAT_R32G32_UINT);
  correct_->setTexelFormat(kCorrectBindingNbh, VK_FORMAT_R32G32B32A32_UINT);
  correct_->setTexelFormat(kCorrectBindingTGuide, VK_FORMAT_R32G32B32A32_UINT);
  correct_->setTexelFormat(kCorrectBindingProj, VK_FORMAT_R32G32B32A32_UINT);
  ++pipelineGeneration_;
}

void Synthesizer::setParams(const Params& p) {
  if (p.initBlock != ex_->initBlock)
    throw std::invalid_argument("synthesis: init block " + std::to_string(p.initBlock) +
                                " differs from the exemplar analysis' " + std::to_string(ex_->initBlock));
  const bool passesOk = !p.passSchedule.empty() && std::all_of(p.passSchedule.begin(), p.passSchedule.end(),
                                                                [](int n) { return n >= 0 && n <= kMaxPasses; });
  if (p.initCandidates < 1 || p.randomSamples < 0 || p.randomRadius < 1 || !passesOk || p.kCoherence < 0)
    throw std::invalid_argument("synthesis: invalid parameters");
  params_ = p;
  params_.levels = ex_->levels;
}

// ---- Workspace ----

Synthesizer::Workspace::Workspace(Synthesizer& syn) : s_(std::make_unique<State>(syn)) {}
Synthesizer::Workspace::~Workspace() {
  // Its buffers may still be read by a pending sequence: hand them to the Context.
  s_->syn.ctx_.retire(std::move(s_));
}
const vk::Buffer& Synthesizer::Workspace::coords() const { return s_->outCoords; }
const vk::Buffer& Synthesizer::Workspace::maps() const { return s_->outMaps; }
const vk::Buffer& Synthesizer::Workspace::finestGuidance() const { return s_->level[0].guide; }
const Rect& Synthesizer::Workspace::window() const { return s_->window; }
const Rect& Synthesizer::Workspace::finestRect() const { return s_->rect0; }

SynthesisResult Synthesizer::Workspace::result() const {
  const State& st = *s_;
  if (!st.readCoords.valid()) throw std::logic_error("synthesis: no window was recorded with readBack");
  SynthesisResult res;
  res.window = st.window;
  const size_t wn = size_t(st.window.area());
  const auto* c = static_cast<const glm::ivec2*>(st.readCoords.mapped());
  res.coords.assign(c, c + wn);
  if (st.readMapsValid) {
    const auto* m = static_cast<const glm::vec4*>(st.readMaps.mapped());
    for (size_t k = 0; k < st.syn.ex_->maps.size(); ++k) res.maps.emplace_back(m + k * wn, m + (k + 1) * wn);
  }
  return res;
}

std::vector<glm::vec4> Synthesizer::Workspace::guidanceResult() const {
  const State& st = *s_;
  if (!st.readGuide.valid()) throw std::logic_error("synthesis: no window was recorded with readBack");
  const auto* g = static_cast<const glm::vec4*>(st.readGuide.mapped());
  return std::vector<glm::vec4>(g, g + size_t(st.rect0.area()));
}

std::vector<double> Synthesizer::Workspace::timings() const {
  const State& st = *s_;
  std::vector<double> t;
  if (!st.timestamps || !st.timestamps->supported() || st.tsLevel.empty()) return t;
  for (size_t i = 0; i + 1 < st.tsLevel.size(); ++i) t.push_back(st.timestamps->elapsedMs(st.tsLevel[i], st.tsLevel[i + 1]));
  return t;
}

std::vector<std::pair<const char*, double>> Synthesizer::Workspace::passTimings() const {
  const State& st = *s_;
  std::vector<std::pair<const char*, double>> t;
  if (!st.timestamps || !st.timestamps->supported() || st.tsKind.empty()) return t;
  for (const char* k : kPassKinds) t.push_back({k, 0.0});
  for (size_t i = 1; i < st.tsKind.size(); ++i)
    t[size_t(st.tsKind[i])].second += st.timestamps->elapsedMs(uint32_t(i - 1), uint32_t(i));
  return t;
}

void Synthesizer::Workspace::State::ensureCapacity(const std::vector<LevelPlan>& plan, const Rect& win) {
  vk::Context& ctx = syn.ctx_;
  bool changed = setsGeneration != syn.pipelineGeneration_;
  for (size_t k = 0; k < plan.size(); ++k) {
    Level& L = level[k];
    const size_t need = size_t(plan[k].rect.area());
    if (need <= L.capacity) continue;
    const size_t cap = need + need / 4;
    // Written as storage buffers, read as texel buffers by synth_correct / synth_init.
    ctx.retire(std::move(L.state));
    ctx.retire(std::move(L.scratch));
    ctx.retire(std::move(L.guide));
    L.state = texelBuffer(ctx, cap * sizeof(glm::ivec2), "a level's state");
    L.scratch = vk::Buffer(ctx, cap * sizeof(glm::ivec2));
    L.guide = texelBuffer(ctx, cap * sizeof(glm::vec4), "a level's guidance");
    L.capacity = cap;
    changed = true;
  }
  const size_t wn = size_t(win.area());
  if (wn > outCapacity) {
    outCapacity = wn;
    ctx.retire(std::move(outCoords));
    ctx.retire(std::move(outMaps));
    outCoords = vk::Buffer(ctx, wn * sizeof(glm::ivec2));
    outMaps = vk::Buffer(ctx, std::max<size_t>(1, syn.ex_->maps.size()) * wn * sizeof(glm::vec4));
    changed = true;
  }
  if (changed) makeSets();
}

// New sets over the current buffers (a set a pending sequence uses is never rewritten).
void Synthesizer::Workspace::State::makeSets() {
  for (size_t k = 0; k < level.size(); ++k) {
    Level& L = level[k];
    if (!L.state.valid()) continue;
    using namespace gpu;
    L.initSet = syn.init_->makeSet(
        vk::named({{kInitBindingState, &L.state}, {kInitBindingEGuide, &syn.eguide_}, {kInitBindingTGuide, &L.guide}}));
    L.jitterSet = syn.upsample_->makeSet(vk::named({{kUpsampleBindingSrc, &L.state}, {kUpsampleBindingDst, &L.scratch}}));
    if (k + 1 < level.size() && level[k + 1].state.valid())
      L.upSet = syn.upsample_->makeSet(
          vk::named({{kUpsampleBindingSrc, &level[k + 1].state}, {kUpsampleBindingDst, &L.state}}));
    L.correctSet = syn.correct_->makeSet(vk::named(
        {{kCorrectBindingState, &L.state}, {kCorrectBindingScratch, &L.scratch}, {kCorrectBindingApp, &syn.app_},
         {kCorrectBindingNbh, &syn.nbh_}, {kCorrectBindingEGuide, &syn.eguide_}, {kCorrectBindingProj, &syn.projLevel_[k]},
         {kCorrectBindingTGuide, &L.guide}, {kCorrectBindingKCoh, &syn.kcoh_}}));
    L.commitSet = syn.commit_->makeSet(vk::named({{kCommitBindingScratch, &L.scratch}, {kCommitBindingState, &L.state}}));
  }
  if (level[0].state.valid() && outCoords.valid())
    lookupSet = syn.lookup_->makeSet(vk::named({{gpu::kLookupBindingState, &level[0].state},
                                                {gpu::kLookupBindingMaps, &syn.maps_},
                                                {gpu::kLookupBindingCoords, &outCoords},
                                                {gpu::kLookupBindingOutMaps, &outMaps}}));
  setsGeneration = syn.pipelineGeneration_;
}

namespace {
// A correction sub-pass (two dispatches and their barriers) costs about this many PPTBF pixels on
// its own on lavapipe (≈ 1.3 ms at a coarse level's few thousand pixels), whatever its size.
constexpr double kSubPassOverhead = 3000.0;
}  // namespace

void Synthesizer::record(vk::Sequence& first, const Rect& window, GuidanceSource& guidance, Workspace& wsp,
                         bool readBack, bool withMaps, const Split& split, long long partPixels) {
  vk::Sequence* part = &first;  // the sequence being recorded (a new one after each split)
  auto seq = [&]() -> vk::Sequence& { return *part; };
  auto cut = [&] {
    if (split) part = &split(*part);
  };
  Workspace::State& ws = *wsp.s_;
  const ExemplarAnalysis& ex = *ex_;
  const auto plan = planLevels(window, params_, ex.levels);
  if (kCount() != correctK_) makeCorrectPipeline();
  ws.ensureCapacity(plan, window);
  ws.window = window;
  ws.rect0 = plan[0].rect;
  const glm::ivec2 exSize(ex.width, ex.height);
  const Params& p = params_;
  // A timestamp after every pass: 2 + (init, jitter, copy) + an upsample per finer level + 8 per
  // correction pass + the lookup.
  uint32_t need = 2 + 3 + uint32_t(ex.levels - 1) + 1;
  for (const LevelPlan& pl : plan) need += 8 * uint32_t(pl.passes);
  if (!ws.timestamps || need > ws.tsCapacity) {
    if (ws.timestamps) ctx_.retire(std::move(ws.timestamps));
    ws.timestamps = std::make_unique<vk::Timestamps>(ctx_, need);
    ws.tsCapacity = need;
  }
  vk::Timestamps& timestamps = *ws.timestamps;
  const bool ts = timestamps.supported();
  ws.tsKind.clear();
  ws.tsLevel.clear();
  auto stamp = [&](PassKind kind) {
    if (!ts) return;
    timestamps.write(seq(), uint32_t(ws.tsKind.size()));
    ws.tsKind.push_back(int(kind));
  };
  // Earlier work on this workspace's buffers (a previous window's passes and copies) first.
  vk::beforeTransferWrite(seq());
  vk::computeBarrier(seq());
  if (ts) timestamps.reset(seq());
  ws.tsLevel.push_back(0);
  stamp(kGuidancePass);
  const bool fine = split && partPixels > 0;  // cuts inside a level too
  for (int k = ex.levels - 1; k >= 0; --k) {
    if (fine)
      part = &guidance.recordSplit(seq(), k, plan[k].rect, ws.level[k].guide,
                                   [&](vk::Sequence& s) -> vk::Sequence& { return *(part = &split(s)); }, partPixels);
    else
      guidance.record(seq(), k, plan[k].rect, ws.level[k].guide);
    if (k > 0) cut();
  }
  vk::computeBarrier(seq());
  stamp(kGuidancePass);
  ws.tsLevel.push_back(uint32_t(ws.tsKind.size()) - 1);

  for (int k = ex.levels - 1; k >= 0; --k) {
    cut();
    Workspace::State::Level& L = ws.level[k];
    const LevelPlan& pl = plan[k];
    const Rect& r = pl.rect;
    const uint32_t gx = vk::groupsFor(uint32_t(r.w), 8), gy = vk::groupsFor(uint32_t(r.h), 8);
    const ValidRange v = validRange(k, ex.width, ex.height);
    const struct { glm::ivec2 lo, hi; } vr{{v.x0, v.y0}, {v.x1, v.y1}};
    const int strict = p.validRegion ? 1 : 0;
    if (k == ex.levels - 1) {
      InitPush ip{origin(r), size(r), exSize, vr.lo, vr.hi, k, pl.spacing, p.initBlock, p.initCandidates,
                  p.seed, p.guidanceQ(), p.lambdaQ(), strict};
      const uint32_t blocks = uint32_t((r.w / p.initBlock) * (r.h / p.initBlock));
      init_->dispatch(seq(), L.initSet, &ip, vk::groupsFor(blocks, 64));
      vk::computeBarrier(seq());
      stamp(kInitPass);
      // Jitter of the initialization: state → scratch, copied back (src and dst stay distinct).
      UpsamplePush up{origin(r), size(r), origin(r), size(r), exSize, vr.lo, vr.hi, k, pl.spacing, 0, p.seed, p.jitterQ(k),
                      strict};
      upsample_->dispatch(seq(), L.jitterSet, &up, gx, gy);
      vk::computeBarrier(seq());
      stamp(kUpsamplePass);
      vk::recordCopy(seq(), L.scratch, L.state, size_t(r.area()) * sizeof(glm::ivec2));
      vk::transferBarrier(seq());
      stamp(kCopyPass);
    } else {
      const Rect& pr = plan[k + 1].rect;
      UpsamplePush up{origin(r), size(r), origin(pr), size(pr), exSize, vr.lo, vr.hi, k, pl.spacing, 1, p.seed,
                      p.jitterQ(k), strict};
      upsample_->dispatch(seq(), L.upSet, &up, gx, gy);
      vk::computeBarrier(seq());
      stamp(kUpsamplePass);
    }
    double partWork = 0;  // PPTBF-pixel equivalents recorded since the last cut
    for (int pass = 0; pass < pl.passes; ++pass)
      for (int sub = 0; sub < kSubPasses; ++sub) {
        if (fine && partWork >= double(partPixels)) {
          cut();
          partWork = 0;
        }
        const glm::ivec2 par(kParityOrder[sub].x, kParityOrder[sub].y);
        const Rect& wr = pl.work[size_t(pass * kSubPasses + sub)];
        CorrectPush cp{origin(r), size(r), exSize, par, vr.lo, vr.hi, origin(wr), size(wr), k, pl.spacing, p.seed, pass,
                       strict, p.randomSamples, p.randomRadius, p.guidanceQ(k, ex.levels), p.lambdaQ(), p.penaltyQ(),
                       ex.kCoherence, p.kPenaltyQ(), p.coherenceQ(), p.signQ(k)};
        const uint32_t cx = vk::groupsFor(uint32_t(wr.w + 1) / 2, 8), cy = vk::groupsFor(uint32_t(wr.h + 1) / 2, 8);
        correct_->dispatch(seq(), L.correctSet, &cp, cx, cy);
        vk::computeBarrier(seq());
        stamp(kCorrectPass);
        CommitPush mp{origin(r), size(r), par, origin(wr), size(wr)};
        commit_->dispatch(seq(), L.commitSet, &mp, cx, cy);
        vk::computeBarrier(seq());
        stamp(kCommitPass);
        partWork += 0.45 * double(wr.area()) / 4.0 + kSubPassOverhead;
      }
    ws.tsLevel.push_back(uint32_t(ws.tsKind.size()) - 1);
  }
  // The lookup's set follows the workspace's buffers (made with the other sets).
  LookupPush lp{origin(plan[0].rect), size(plan[0].rect), origin(window), size(window), exSize,
                int(ex.maps.size())};
  lookup_->dispatch(seq(), ws.lookupSet, &lp, vk::groupsFor(uint32_t(window.w), 8), vk::groupsFor(uint32_t(window.h), 8));
  vk::computeBarrier(seq());
  stamp(kLookupPass);
  ws.tsLevel.push_back(uint32_t(ws.tsKind.size()) - 1);
  if (!ts) ws.tsLevel.clear();

  if (readBack) {
    const size_t wn = size_t(window.area()), gn = size_t(plan[0].rect.area());
    auto ensure = [&](vk::Buffer& b, size_t bytes) {
      if (b.size() >= bytes) return;
      ctx_.retire(std::move(b));
      b = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
    };
    ensure(ws.readCoords, wn * sizeof(glm::ivec2));
    ensure(ws.readGuide, gn * sizeof(glm::vec4));
    vk::recordCopy(seq(), ws.outCoords, ws.readCoords, wn * sizeof(glm::ivec2));
    vk::recordCopy(seq(), ws.level[0].guide, ws.readGuide, gn * sizeof(glm::vec4));
    ws.readMapsValid = withMaps && !ex.maps.empty();
    if (ws.readMapsValid) {
      ensure(ws.readMaps, ex.maps.size() * wn * sizeof(glm::vec4));
      vk::recordCopy(seq(), ws.outMaps, ws.readMaps, ex.maps.size() * wn * sizeof(glm::vec4));
    }
    vk::transferBarrier(seq());
  }
}

SynthesisResult Synthesizer::synthesize(const Rect& window, GuidanceSource& guidance, bool withMaps) {
  vk::Sequence seq(ctx_);
  record(seq, window, guidance, *own_, true, withMaps);
  seq.submit();
  seq.wait();
  return own_->result();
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
