#include "engine/pptbf/field_renderer.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include "engine/pptbf/pptbf_pass.h"
#include "engine/vk/buffer.h"
#include "engine/vk/timestamps.h"

namespace spt::pptbf {

double evaluateInBands(vk::Context& ctx, PptbfPass& pass, const Window& window, const Progress& progress,
                       const std::function<void(vk::Sequence&)>& afterLast) {
  const int W = window.width, H = window.height;
  const int band = std::max(1, int((1 << 20) / std::max(1, W)));
  vk::Timestamps ts(ctx, 2);
  double ms = 0.0;
  for (int r0 = 0; r0 < H; r0 += band) {
    const int r1 = std::min(H, r0 + band);
    vk::Sequence seq(ctx);
    ts.reset(seq);
    ts.write(seq, 0);
    pass.record(seq, window, r0, r1);
    ts.write(seq, 1);
    if (r1 == H && afterLast) afterLast(seq);
    seq.submit();
    seq.wait();
    ms += ts.elapsedMs(0, 1);
    if (progress) progress(uint64_t(r1) * W, uint64_t(H) * W);
  }
  return ms;
}

struct FieldRenderer::Impl {
  std::unique_ptr<PptbfPass> pass;
  vk::Buffer readField, readLabel;
};

FieldRenderer::FieldRenderer(vk::Context& ctx) : ctx_(ctx), impl_(std::make_unique<Impl>()) {}
FieldRenderer::~FieldRenderer() = default;

PptbfPass* FieldRenderer::pass() { return impl_->pass.get(); }

FieldImage FieldRenderer::render(const Params& params, const Window& window, bool withLabels,
                                 const Progress& progress, NegativeKeys keys) {
  const int W = window.width, H = window.height;
  Impl& m = *impl_;
  if (!m.pass || m.pass->maxWidth() < W || m.pass->maxHeight() < H) m.pass = std::make_unique<PptbfPass>(ctx_, W, H);
  if (general_) m.pass->setVariants(PptbfPass::Variants::General);
  const size_t bytes = size_t(W) * size_t(H) * sizeof(float);
  if (m.readField.size() < bytes) m.readField = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  if (withLabels && m.readLabel.size() < bytes) m.readLabel = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  m.pass->setParams(params, keys);
  deviceMs_ = evaluateInBands(ctx_, *m.pass, window, progress, [&](vk::Sequence& seq) {
    vk::recordCopy(seq, m.pass->field(), m.readField, bytes);
    if (withLabels) vk::recordCopy(seq, m.pass->label(), m.readLabel, bytes);
    vk::transferBarrier(seq);
  });
  FieldImage img;
  img.width = W;
  img.height = H;
  img.value.resize(size_t(W) * H);
  std::memcpy(img.value.data(), m.readField.mapped(), bytes);
  if (withLabels) {
    img.label.resize(size_t(W) * H);
    std::memcpy(img.label.data(), m.readLabel.mapped(), bytes);
  }
  return img;
}

}  // namespace spt::pptbf
