#include "engine/pptbf/pptbf_pass.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/vk/context.h"

namespace spt::pptbf {

struct PptbfPass::Impl {
  Impl(vk::Context& c, int w, int h)
      : ctx(c), maxW(w), maxH(h),
        uniforms(c, sizeof(gpu::Uniforms), vk::MemoryUse::Upload),
        tables(c, sizeof(gpu::Tables)),
        // Columns of a window: at most width + 1 blocks (+ 1 for rounding), rows likewise.
        blocks(c, size_t(w + h + 4) * sizeof(BlockEntry)),
        field(c, size_t(w) * h * sizeof(float)),
        label(c, size_t(w) * h * sizeof(float)),
        pipeline(c, "pptbf",
                 {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                 sizeof(gpu::Push)) {
    const gpu::Tables t = gpu::makeTables();
    vk::upload(c, tables, &t, sizeof t);
    set = pipeline.makeSet({&uniforms, &tables, &blocks, &field, &label});
  }
  vk::Context& ctx;
  int maxW, maxH;
  Params params{};
  bool haveParams = false;
  int forcedTileW = 0, forcedTileH = 0;
  vk::Buffer uniforms, tables, blocks, field, label;
  vk::ComputePipeline pipeline;
  VkDescriptorSet set;
};

PptbfPass::PptbfPass(vk::Context& ctx, int maxWidth, int maxHeight) {
  if (maxWidth < 1 || maxHeight < 1) throw std::invalid_argument("PptbfPass: empty size");
  impl_ = new Impl(ctx, maxWidth, maxHeight);
}

PptbfPass::~PptbfPass() { delete impl_; }

void PptbfPass::setParams(const Params& params, NegativeKeys keys) {
  const gpu::Uniforms u = gpu::makeUniforms(params, keys);
  std::memcpy(impl_->uniforms.mapped(), &u, sizeof u);
  impl_->params = params;
  impl_->haveParams = true;
}

int PptbfPass::tilePixels() const {
  // Keep each dispatch well under ~250 ms on lavapipe: relaxation tilings (ids 2, 3) cost
  // about 10x more per pixel than the others.
  const int tiling = impl_->haveParams ? impl_->params.tilingType() : 0;
  return (tiling == 2 || tiling == 3) ? 64 * 64 : 256 * 128;
}

void PptbfPass::record(VkCommandBuffer cmd, const Window& window, int rowBegin, int rowEnd) {
  Impl& m = *impl_;
  if (!m.haveParams) throw std::logic_error("PptbfPass::record before setParams");
  if (window.width > m.maxW || window.height > m.maxH)
    throw std::invalid_argument("PptbfPass: window larger than the pass was created for");
  if (rowEnd < 0 || rowEnd > window.height) rowEnd = window.height;
  if (rowBegin < 0) rowBegin = 0;
  if (rowBegin >= rowEnd) return;

  const PlaneBlocks blocks = makePlaneBlocks(m.params, window);
  std::vector<BlockEntry> table = blocks.columns;
  table.insert(table.end(), blocks.rows.begin(), blocks.rows.end());
  const size_t bytes = table.size() * sizeof(BlockEntry);
  if (bytes > m.blocks.size()) throw std::logic_error("PptbfPass: block table overflow");

  // Earlier dispatches in this command buffer may still read the block table.
  VkMemoryBarrier war{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  war.srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
  war.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                       0, 1, &war, 0, nullptr, 0, nullptr);
  // vkCmdUpdateBuffer copies the data into the command buffer (≤ 65536 bytes per call).
  for (size_t off = 0; off < bytes; off += 65536)
    vkCmdUpdateBuffer(cmd, m.blocks.handle(), off, std::min<size_t>(65536, bytes - off),
                      reinterpret_cast<const char*>(table.data()) + off);
  vk::transferBarrier(cmd);

  // Tiles: full-width bands when the window is narrow, else square-ish blocks.
  const int tileArea = tilePixels();
  int tileW = std::min(window.width, 256);
  int tileH = std::max(8, (tileArea / tileW) / 8 * 8);
  if (m.forcedTileW > 0 && m.forcedTileH > 0) {
    tileW = m.forcedTileW;
    tileH = m.forcedTileH;
  }
  for (int y = rowBegin; y < rowEnd; y += tileH) {
    const int h = std::min(tileH, rowEnd - y);
    for (int x = 0; x < window.width; x += tileW) {
      const int w = std::min(tileW, window.width - x);
      const gpu::Push push = gpu::makePush(blocks, window, x, y, w, h);
      m.pipeline.dispatch(cmd, m.set, &push, vk::groupsFor(uint32_t(w), gpu::kWorkgroupSize),
                          vk::groupsFor(uint32_t(h), gpu::kWorkgroupSize));
    }
  }
  vk::computeBarrier(cmd);
}

void PptbfPass::setTileSize(int width, int height) {
  impl_->forcedTileW = width;
  impl_->forcedTileH = height;
}

const vk::Buffer& PptbfPass::field() const { return impl_->field; }
const vk::Buffer& PptbfPass::label() const { return impl_->label; }
int PptbfPass::maxWidth() const { return impl_->maxW; }
int PptbfPass::maxHeight() const { return impl_->maxH; }
double PptbfPass::pipelineCreateMs() const { return impl_->pipeline.createMs(); }

}  // namespace spt::pptbf
