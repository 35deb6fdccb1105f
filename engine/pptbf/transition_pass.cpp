#include "engine/pptbf/transition_pass.h"

#include <algorithm>
#include <cmath>
#include <future>
#include <stdexcept>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/sequence.h"

namespace spt::pptbf {
namespace {
using namespace gpu;

struct Side {
  PPTBF_TRANSITION_SIDE_FIELDS(SPT_FIELD)
};
static_assert(sizeof(Side) == 48);
struct TransitionPush {
  PPTBF_TRANSITION_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(TransitionPush) == 16);

constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr int kTile = 64;                   // the side stages' tiles: one outside the band is skipped
constexpr size_t kMaxGeometryBytes = size_t(64) << 20;  // a record's rows go through the stages in bands of this
constexpr uint32_t kComposeGroups = 65535;  // compose dispatch: at most this many 64-pixel groups

}  // namespace

struct TransitionPass::Impl {
  Impl(vk::Context& c, int w, int h)
      : ctx(c), maxW(w), maxH(h),
        pairUniforms(c, 2 * sizeof(Uniforms)),
        sides(c, 2 * sizeof(Side)),
        t(c, size_t(w) * h * sizeof(float)),
        field(c, size_t(w) * h * sizeof(float)),
        label(c, size_t(w) * h * sizeof(float)),
        plainField(c, 2 * size_t(w) * h * sizeof(float)),
        plainLabel(c, 2 * size_t(w) * h * sizeof(float)),
        composePipe(c, "pptbf_transition",
                    vk::named({{kTransitionBindingT, kSB}, {kTransitionBindingPlainField, kSB},
                               {kTransitionBindingPlainLabel, kSB}, {kTransitionBindingBandField, kSB},
                               {kTransitionBindingBandLabel, kSB}, {kTransitionBindingField, kSB},
                               {kTransitionBindingLabel, kSB}}),
                    uint32_t(sizeof(TransitionPush))) {
    for (int s = 0; s < 2; ++s) side[s] = std::make_unique<PptbfPass>(c, w, h);
    composeSet = composePipe.makeSet(vk::named(
        {{kTransitionBindingT, &t}, {kTransitionBindingPlainField, &plainField},
         {kTransitionBindingPlainLabel, &plainLabel}, {kTransitionBindingBandField, &side[0]->field()},
         {kTransitionBindingBandLabel, &side[0]->label()}, {kTransitionBindingField, &field},
         {kTransitionBindingLabel, &label}}));
  }
  vk::Context& ctx;
  int maxW, maxH;
  vk::Buffer pairUniforms, sides, t, field, label, plainField, plainLabel;
  vk::Buffer geometry;  // kSideGeomWords per pixel of a band of rows, grown on demand
  // The sides' plain PPTBF where t is exactly 0 or 1 (made on first use), and the side stages
  // (shaders/pptbf_side.comp): side[0] runs A's geometry and blend stages, side[1] B's value stage.
  std::unique_ptr<PptbfPass> plain[2], side[2];
  vk::ComputePipeline composePipe;
  VkDescriptorSet composeSet = VK_NULL_HANDLE;
  Params a, b;
  NegativeKeys keys = NegativeKeys::Periodic;
  bool haveParams = false, blendEverywhere = false;
  BlendSide blend[2];
  int bandRowsOverride = 0;  // setSideOptions

  // Rows of one band of the stages (its geometry within kMaxGeometryBytes and the texel limit).
  int bandRows(int width) const {
    if (bandRowsOverride > 0) return bandRowsOverride;
    const size_t perRow = size_t(kSideGeomWords) * size_t(width);
    const size_t limit = std::min<size_t>(kMaxGeometryBytes / 4, ctx.limits().maxTexelBufferElements);
    return std::max(1, int(limit / perRow) / kTile * kTile);
  }
  void growGeometry(size_t bytes) {
    if (geometry.size() >= bytes) return;
    if (geometry.size() > 0) ctx.retire(std::move(geometry));
    geometry = vk::Buffer(ctx, bytes, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  }
};

TransitionPass::TransitionPass(vk::Context& ctx, int maxWidth, int maxHeight) {
  if (maxWidth < 1 || maxHeight < 1) throw std::invalid_argument("TransitionPass: empty size");
  impl_ = std::make_unique<Impl>(ctx, maxWidth, maxHeight);
}

TransitionPass::~TransitionPass() {
  vk::Context& ctx = impl_->ctx;
  ctx.retire(std::move(impl_));  // a pending sequence may still use its buffers and set
}

void TransitionPass::setParams(const Params& a, const Params& b, NegativeKeys keys) {
  impl_->a = a;
  impl_->b = b;
  impl_->keys = keys;
  impl_->haveParams = true;
}

void TransitionPass::setBlendEverywhere(bool on) { impl_->blendEverywhere = on; }

void TransitionPass::setSideOptions(bool pointCache, bool evenForFewPixels, PptbfPass::Variants variants,
                                    int bandRows) {
  if (bandRows < 0 || bandRows % kTile != 0)
    throw std::invalid_argument("TransitionPass::setSideOptions: bandRows must be a multiple of 64 (0: by memory)");
  impl_->bandRowsOverride = bandRows;
  for (auto& s : impl_->side) {
    s->setPointCacheEnabled(pointCache, evenForFewPixels);
    s->setVariants(variants);
  }
}

PptbfPass::PointCacheStats TransitionPass::sideCacheStats(int side) const {
  if (side != 0 && side != 1) throw std::invalid_argument("TransitionPass::sideCacheStats: side must be 0 or 1");
  return impl_->side[side]->lastPointCache();
}

void TransitionPass::setBlendSides(const BlendSide& a, const BlendSide& b) {
  for (const BlendSide& s : {a, b})
    if (!(s.below > 0.0f) || !(s.above > 0.0f) || !std::isfinite(s.below) || !std::isfinite(s.above) ||
        !std::isfinite(s.threshold))
      throw std::invalid_argument("TransitionPass: blend sides must be finite, their medians > 0");
  impl_->blend[0] = a;
  impl_->blend[1] = b;
}

void TransitionPass::record(VkCommandBuffer cmd, const Window& window, std::span<const float> t, int rowBegin,
                            int rowEnd) {
  Impl& m = *impl_;
  if (!m.haveParams) throw std::logic_error("TransitionPass::record before setParams");
  if (window.width > m.maxW || window.height > m.maxH)
    throw std::invalid_argument("TransitionPass: window larger than the pass was created for");
  if (t.size() != size_t(window.width) * window.height)
    throw std::invalid_argument("TransitionPass: t does not cover the window");
  if (rowEnd < 0 || rowEnd > window.height) rowEnd = window.height;
  rowBegin = std::max(rowBegin, 0);
  if (rowBegin >= rowEnd) return;

  const Params* ps[2] = {&m.a, &m.b};
  const Uniforms u[2] = {makeUniforms(m.a, m.keys), makeUniforms(m.b, m.keys)};
  Side sides[2]{};
  for (int s = 0; s < 2; ++s) {
    sides[s].aniso = ps[s]->featureAniso();
    sides[s].phase = ps[s]->featurePhaseRadians();
    sides[s].thickness = ps[s]->featureThickness();
    sides[s].blendThreshold = m.blend[s].threshold;
    sides[s].blendBelow = m.blend[s].below;
    sides[s].blendAbove = m.blend[s].above;
  }
  sides[0].everywhere = m.blendEverywhere ? 1 : 0;
  const size_t W = size_t(window.width);
  vk::recordUpdate(cmd, m.pairUniforms, u, sizeof u);
  vk::recordUpdate(cmd, m.t, t.data() + size_t(rowBegin) * W, size_t(rowEnd - rowBegin) * W * sizeof(float),
                   size_t(rowBegin) * W * sizeof(float));
  // One pass over t classifies the 64×64 tiles from rowBegin: bit 0 a pixel at t = 0 (A's plain
  // PPTBF is rendered there), bit 1 at t = 1 (B's), bit 2 strictly inside (0, 1) (the band's side
  // stages). Compose reads a plain side only where t is exactly its value.
  const int tilesPerRow = (window.width + kTile - 1) / kTile;
  const auto tileOf = [&](int x, int y) { return size_t((y - rowBegin) / kTile) * size_t(tilesPerRow) + size_t(x / kTile); };
  std::vector<uint8_t> tileKinds(size_t(tilesPerRow) * size_t((rowEnd - rowBegin + kTile - 1) / kTile),
                                 m.blendEverywhere ? 4 : 0);
  bool plainSide[2] = {false, false};
  if (!m.blendEverywhere)
    for (int y = rowBegin; y < rowEnd; ++y)
      for (int x = 0; x < window.width; ++x) {
        const float v = t[size_t(y) * W + size_t(x)];
        const uint8_t bit = v == 0.0f ? 1 : v == 1.0f ? 2 : 4;
        tileKinds[tileOf(x, y)] |= bit;
        if (bit < 4) plainSide[bit - 1] = true;
      }
  const size_t n = W * size_t(window.height), rowBytes = size_t(rowEnd - rowBegin) * W * sizeof(float),
               rowOffset = size_t(rowBegin) * W * sizeof(float);
  for (int s = 0; s < 2; ++s) {
    if (!plainSide[s]) continue;
    if (!m.plain[s]) m.plain[s] = std::make_unique<PptbfPass>(m.ctx, m.maxW, m.maxH);
    m.plain[s]->setParams(*ps[s], m.keys);
    m.plain[s]->record(cmd, window, rowBegin, rowEnd, [&, s](int x, int y, int w, int h) {
      for (int ty = (y - rowBegin) / kTile; ty <= (y + h - 1 - rowBegin) / kTile; ++ty)  // every tile it overlaps
        for (int tx = x / kTile; tx <= (x + w - 1) / kTile; ++tx)
          if (tileKinds[size_t(ty) * size_t(tilesPerRow) + size_t(tx)] >> s & 1) return true;
      return false;
    });
    vk::beforeTransferWrite(cmd);
    vk::recordCopy(cmd, m.plain[s]->field(), m.plainField, rowBytes, rowOffset, size_t(s) * n * sizeof(float) + rowOffset);
    vk::recordCopy(cmd, m.plain[s]->label(), m.plainLabel, rowBytes, rowOffset, size_t(s) * n * sizeof(float) + rowOffset);
  }
  if (plainSide[0] || plainSide[1]) vk::transferBarrier(cmd);

  // The band: the tiles with a pixel strictly inside (0, 1), through the three side stages (a
  // band's rows start at a multiple of kTile from rowBegin, so its tiles are tileKinds' tiles).
  const int rows = m.bandRows(window.width);
  const auto inBand = [&](int x, int y, int, int) { return (tileKinds[tileOf(x, y)] & 4) != 0; };
  for (int r0 = rowBegin; r0 < rowEnd; r0 += rows) {
    const int r1 = std::min(rowEnd, r0 + rows);
    bool any = false;
    for (int y = r0; y < r1 && !any; y += kTile)
      for (int x = 0; x < window.width && !any; x += kTile) any = inBand(x, y, 0, 0);
    if (!any) continue;
    const size_t bandPixels = W * size_t(r1 - r0);
    m.growGeometry(bandPixels * size_t(kSideGeomWords) * 4);
    sides[0].bandRow0 = r0;
    sides[0].bandPixels = int32_t(bandPixels);
    // One t over every pixel the stages compute (`--t`, `spt morph`): the sides cache their
    // cells' borders at it.
    float one = -1.0f;
    bool uniform = true;
    for (size_t i = size_t(r0) * W; i < size_t(r1) * W && uniform; ++i) {
      const float v = t[i];
      if (!m.blendEverywhere && (v == 0.0f || v == 1.0f)) continue;
      if (one < 0.0f) one = v;
      uniform = v == one;
    }
    sides[0].uniformT = uniform ? one : -1.0f;
    vk::recordUpdate(cmd, m.sides, sides, sizeof sides);
    const PptbfPass::SideBuffers buffers{&m.pairUniforms, &m.sides, &m.t, &m.geometry};
    for (int s = 0; s < 2; ++s) m.side[s]->setTransitionSide(s, m.a, m.b, buffers, m.keys, sides[0].uniformT);
    {  // Both sides' slowest pipelines at once (on lavapipe each takes 0.2 s of one core to create).
      static constexpr int kStagesA[] = {kSideStageGeometry, kSideStageBlend}, kStagesB[] = {kSideStageValue};
      auto b = std::async(std::launch::async, [&] { m.side[1]->prefetchTransitionStages(kStagesB); });
      m.side[0]->prefetchTransitionStages(kStagesA);
      b.get();
    }
    m.side[0]->recordTransitionStage(cmd, window, kSideStageGeometry, r0, r1, inBand, false);
    m.side[1]->recordTransitionStage(cmd, window, kSideStageValue, r0, r1, inBand, false);
    m.side[0]->recordTransitionStage(cmd, window, kSideStageBlend, r0, r1, inBand, true);
  }

  const uint32_t first = uint32_t(size_t(rowBegin) * W), count = uint32_t(size_t(rowEnd - rowBegin) * W);
  for (uint32_t done = 0; done < count; done += kComposeGroups * 64u) {
    TransitionPush push{int32_t(n), int32_t(first + done), int32_t(std::min(count - done, kComposeGroups * 64u)),
                        m.blendEverywhere ? 1 : 0};
    m.composePipe.dispatch(cmd, m.composeSet, &push, vk::groupsFor(uint32_t(push.count), 64));
  }
  vk::computeBarrier(cmd);
}

void evaluateTransitionInBands(vk::Context& ctx, TransitionPass& pass, const Window& window, std::span<const float> t,
                               const Progress& progress, const std::function<void(vk::Sequence&)>& afterLast) {
  const int W = window.width, H = window.height;
  const int band = std::max(1, int((1 << 19) / std::max(1, W)));
  for (int r0 = 0; r0 < H; r0 += band) {
    const int r1 = std::min(H, r0 + band);
    vk::Sequence seq(ctx);
    pass.record(seq, window, t, r0, r1);
    if (r1 == H && afterLast) afterLast(seq);
    seq.submit();
    seq.wait();
    if (progress) progress(uint64_t(r1) * W, uint64_t(H) * W);
  }
}

FieldImage TransitionRenderer::render(TransitionPass& pass, const Window& window, std::span<const float> t,
                                      bool withLabels, const Progress& progress) {
  const size_t n = size_t(window.width) * size_t(window.height), bytes = n * sizeof(float);
  if (readField_.size() < bytes) readField_ = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  if (withLabels && readLabel_.size() < bytes) readLabel_ = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  evaluateTransitionInBands(ctx_, pass, window, t, progress, [&](vk::Sequence& seq) {
    vk::recordCopy(seq, pass.field(), readField_, bytes);
    if (withLabels) vk::recordCopy(seq, pass.label(), readLabel_, bytes);
    vk::transferBarrier(seq);
  });
  FieldImage img;
  img.width = window.width;
  img.height = window.height;
  const float* f = static_cast<const float*>(readField_.mapped());
  img.value.assign(f, f + n);
  if (withLabels) {
    const float* l = static_cast<const float*>(readLabel_.mapped());
    img.label.assign(l, l + n);
  }
  return img;
}

const vk::Buffer& TransitionPass::field() const { return impl_->field; }
const vk::Buffer& TransitionPass::label() const { return impl_->label; }
const vk::Buffer& TransitionPass::transition() const { return impl_->t; }
int TransitionPass::maxWidth() const { return impl_->maxW; }
int TransitionPass::maxHeight() const { return impl_->maxH; }

}  // namespace spt::pptbf
