#include "engine/pptbf/transition_pass.h"

#include <algorithm>
#include <cmath>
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
static_assert(sizeof(Side) == 56);
struct TransitionPush {
  PPTBF_TRANSITION_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(TransitionPush) == 40);

constexpr VkDescriptorType kTB = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr int kTileW = 64, kTileH = 64;  // pixels per dispatch (both sides run per pixel; band or copy-only)

}  // namespace

struct TransitionPass::Impl {
  Impl(vk::Context& c, int w, int h)
      : ctx(c), maxW(w), maxH(h),
        uniforms(c, 2 * sizeof(Uniforms)),
        tables(c, sizeof(Tables), vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        blocks(c, 2 * size_t(w + h + 4) * sizeof(BlockEntry), vk::MemoryUse::Device,
               VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        sides(c, 2 * sizeof(Side)),
        t(c, size_t(w) * h * sizeof(float)),
        field(c, size_t(w) * h * sizeof(float)),
        label(c, size_t(w) * h * sizeof(float)),
        plainField(c, 2 * size_t(w) * h * sizeof(float)),
        plainLabel(c, 2 * size_t(w) * h * sizeof(float)),
        blendPipe(makePipe(c, true)), copyPipe(makePipe(c, false)) {
    const Tables tb = makeTables();
    vk::upload(c, tables, &tb, sizeof tb);
    makeSet();
  }
  static vk::ComputePipeline makePipe(vk::Context& c, bool withBlend) {
    return vk::ComputePipeline(c, "pptbf_transition",
                               vk::named({{kPptbfBindingUniforms, kSB}, {kPptbfBindingTables, kTB},
                                          {kPptbfBindingBlocks, kTB}, {kPptbfBindingField, kSB},
                                          {kPptbfBindingLabel, kSB}, {kTransitionBindingT, kSB},
                                          {kTransitionBindingSides, kSB}, {kTransitionBindingPlainField, kSB},
                                          {kTransitionBindingPlainLabel, kSB}}),
                               uint32_t(sizeof(TransitionPush)), {withBlend ? 1u : 0u});
  }
  void makeSet() {
    const auto buffers = vk::named({{kPptbfBindingUniforms, &uniforms}, {kPptbfBindingTables, &tables},
                                    {kPptbfBindingBlocks, &blocks}, {kPptbfBindingField, &field},
                                    {kPptbfBindingLabel, &label}, {kTransitionBindingT, &t},
                                    {kTransitionBindingSides, &sides}, {kTransitionBindingPlainField, &plainField},
                                    {kTransitionBindingPlainLabel, &plainLabel}});
    blendSet = blendPipe.makeSet(buffers);
    copySet = copyPipe.makeSet(buffers);
  }
  vk::Context& ctx;
  int maxW, maxH;
  vk::Buffer uniforms, tables, blocks, sides, t, field, label, plainField, plainLabel;
  // The sides' plain PPTBF where t is exactly 0 or 1 (made on first use).
  std::unique_ptr<PptbfPass> plain[2];
  vk::ComputePipeline blendPipe, copyPipe;  // with the interpolation; copy only
  VkDescriptorSet blendSet = VK_NULL_HANDLE, copySet = VK_NULL_HANDLE;
  Params a, b;
  NegativeKeys keys = NegativeKeys::Periodic;
  bool haveParams = false, blendEverywhere = false;
  BlendSide blend[2];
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

  const Uniforms u[2] = {makeUniforms(m.a, m.keys), makeUniforms(m.b, m.keys)};
  const PlaneBlocks pb[2] = {makePlaneBlocks(m.a, window), makePlaneBlocks(m.b, window)};
  const Params* ps[2] = {&m.a, &m.b};
  std::vector<BlockEntry> table;
  Side sides[2]{};
  for (int s = 0; s < 2; ++s) {
    sides[s].oxl = pb[s].oxl;
    sides[s].oyl = pb[s].oyl;
    sides[s].scale = pb[s].scale;
    sides[s].columns = int32_t(table.size());
    table.insert(table.end(), pb[s].columns.begin(), pb[s].columns.end());
    sides[s].rows = int32_t(table.size());
    table.insert(table.end(), pb[s].rows.begin(), pb[s].rows.end());
    sides[s].periodX = pb[s].periodX;
    sides[s].periodY = pb[s].periodY;
    sides[s].aniso = ps[s]->featureAniso();
    sides[s].phase = ps[s]->featurePhaseRadians();
    sides[s].thickness = ps[s]->featureThickness();
    sides[s].blendThreshold = m.blend[s].threshold;
    sides[s].blendBelow = m.blend[s].below;
    sides[s].blendAbove = m.blend[s].above;
  }
  const size_t tableBytes = table.size() * sizeof(BlockEntry);
  vk::beforeTransferWrite(cmd);  // earlier readers of the buffers
  if (tableBytes > m.blocks.size()) {  // zoomed far out: more blocks than w + h + 4
    if (tableBytes * 2 / 4 > m.ctx.limits().maxTexelBufferElements)
      throw std::invalid_argument("TransitionPass: window too far zoomed out");
    m.ctx.retire(std::move(m.blocks));
    m.blocks = vk::Buffer(m.ctx, tableBytes * 2, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    m.makeSet();
  }
  vk::recordUpdate(cmd, m.uniforms, u, sizeof u);
  vk::recordUpdate(cmd, m.sides, sides, sizeof sides);
  vk::recordUpdate(cmd, m.blocks, table.data(), tableBytes);
  const size_t W = size_t(window.width);
  vk::recordUpdate(cmd, m.t, t.data() + size_t(rowBegin) * W, size_t(rowEnd - rowBegin) * W * sizeof(float),
                   size_t(rowBegin) * W * sizeof(float));
  // Rows with pixels at t = 0 (1): A's (B's) plain PPTBF by PptbfPass, copied beside the outputs.
  bool plainSide[2] = {false, false};
  if (!m.blendEverywhere)
    for (size_t k = size_t(rowBegin) * W; k < size_t(rowEnd) * W && !(plainSide[0] && plainSide[1]); ++k) {
      if (t[k] == 0.0f) plainSide[0] = true;
      if (t[k] == 1.0f) plainSide[1] = true;
    }
  const size_t n = W * size_t(window.height), rowBytes = size_t(rowEnd - rowBegin) * W * sizeof(float),
               rowOffset = size_t(rowBegin) * W * sizeof(float);
  for (int s = 0; s < 2; ++s) {
    if (!plainSide[s]) continue;
    if (!m.plain[s]) m.plain[s] = std::make_unique<PptbfPass>(m.ctx, m.maxW, m.maxH);
    m.plain[s]->setParams(*ps[s], m.keys);
    m.plain[s]->record(cmd, window, rowBegin, rowEnd);
    vk::beforeTransferWrite(cmd);
    vk::recordCopy(cmd, m.plain[s]->field(), m.plainField, rowBytes, rowOffset, size_t(s) * n * sizeof(float) + rowOffset);
    vk::recordCopy(cmd, m.plain[s]->label(), m.plainLabel, rowBytes, rowOffset, size_t(s) * n * sizeof(float) + rowOffset);
  }
  if (plainSide[0] || plainSide[1]) vk::transferBarrier(cmd);
  for (int y = rowBegin; y < rowEnd; y += kTileH)
    for (int x = 0; x < window.width; x += kTileW) {
      TransitionPush push{};
      push.width = window.width;
      push.height = window.height;
      push.tileX = x;
      push.tileY = y;
      push.tileW = std::min(kTileW, window.width - x);
      push.tileH = std::min(kTileH, rowEnd - y);
      push.blendEverywhere = m.blendEverywhere ? 1 : 0;
      // A tile without a pixel strictly inside (0, 1) only copies the plain fields.
      bool band = m.blendEverywhere;
      for (int yy = y; yy < y + push.tileH && !band; ++yy)
        for (int xx = x; xx < x + push.tileW && !band; ++xx) {
          const float v = t[size_t(yy) * W + size_t(xx)];
          band = v != 0.0f && v != 1.0f;
        }
      (band ? m.blendPipe : m.copyPipe)
          .dispatch(cmd, band ? m.blendSet : m.copySet, &push, vk::groupsFor(uint32_t(push.tileW), kPptbfWorkgroupSize),
                    vk::groupsFor(uint32_t(push.tileH), kPptbfWorkgroupSize));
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
