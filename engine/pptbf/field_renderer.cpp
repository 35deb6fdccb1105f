#include "engine/pptbf/field_renderer.h"

#include <algorithm>
#include <cstring>
#include <memory>

#include "engine/pptbf/pptbf_pass.h"
#include "engine/vk/buffer.h"
#include "engine/vk/timestamps.h"

namespace spt::pptbf {

struct FieldRenderer::Impl {
  std::unique_ptr<PptbfPass> pass;
  vk::Buffer readField, readLabel;
};

FieldRenderer::FieldRenderer(vk::Context& ctx) : ctx_(ctx), impl_(new Impl) {}
FieldRenderer::~FieldRenderer() { delete impl_; }

FieldImage FieldRenderer::render(const Params& params, const Window& window, bool withLabels,
                                 const Progress& progress, NegativeKeys keys) {
  const int W = window.width, H = window.height;
  Impl& m = *impl_;
  if (!m.pass || m.pass->maxWidth() < W || m.pass->maxHeight() < H) {
    m.pass.reset();
    m.pass = std::make_unique<PptbfPass>(ctx_, W, H);
  }
  const size_t bytes = size_t(W) * size_t(H) * sizeof(float);
  if (m.readField.size() < bytes) m.readField = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  if (withLabels && m.readLabel.size() < bytes)
    m.readLabel = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  m.pass->setParams(params, keys);

  // Row bands of about 2^20 pixels per submission: progress for large windows, and short
  // submissions. Every pixel depends only on its own world position, so bands are seamless.
  const int band = std::max(1, int((1 << 20) / std::max(1, W)));
  vk::Timestamps ts(ctx_, 2);
  deviceMs_ = 0;
  for (int r0 = 0; r0 < H; r0 += band) {
    const int r1 = std::min(H, r0 + band);
    const bool last = r1 == H;
    ctx_.submit([&](VkCommandBuffer cmd) {
      ts.reset(cmd);
      ts.write(cmd, 0);
      m.pass->record(cmd, window, r0, r1);
      ts.write(cmd, 1);
      if (last) {
        vk::recordCopy(cmd, m.pass->field(), m.readField, bytes);
        if (withLabels) vk::recordCopy(cmd, m.pass->label(), m.readLabel, bytes);
        vk::transferBarrier(cmd);
      }
    });
    deviceMs_ += ts.elapsedMs(0, 1);
    if (progress) progress(uint64_t(r1) * W, uint64_t(H) * W);
  }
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
