#include "engine/pptbf/pptbf_pass.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/point_cache.h"
#include "engine/vk/context.h"

namespace spt::pptbf {
namespace {

// Point-set cache capacity: blocks of a window with a rectangle each, and slots (≈ 1 KB each).
// Windows beyond either (zoomed far out) compute distribute() per pixel, as without the cache.
constexpr size_t kMaxCacheBlocks = 4096;
size_t cacheSlots(int w, int h) { return std::clamp<size_t>(size_t(w) * h / 16, 1024, 16384); }
constexpr int kCellsPerDispatch = 1024;  // keys per pre-pass dispatch (relaxation: ≈ 50 µs each)

}  // namespace

struct PptbfPass::Impl {
  Impl(vk::Context& c, int w, int h)
      : ctx(c), maxW(w), maxH(h),
        uniforms(c, sizeof(gpu::Uniforms), vk::MemoryUse::Upload),
        tables(c, sizeof(gpu::Tables), vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        // Columns of a window: at most width + 1 blocks (+ 1 for rounding), rows likewise.
        blocks(c, size_t(w + h + 4) * sizeof(BlockEntry), vk::MemoryUse::Device,
               VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        field(c, size_t(w) * h * sizeof(float)),
        label(c, size_t(w) * h * sizeof(float)),
        cellRects(c, kMaxCacheBlocks * sizeof(CellRect), vk::MemoryUse::Device,
                  VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        slotCapacity(cacheSlots(w, h)),
        pointSets(c, slotCapacity * kPointSlotFloats * sizeof(float), vk::MemoryUse::Device,
                  VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        pipeline(c, "pptbf",
                 {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                  VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                  VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                  VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER},
                 sizeof(gpu::Push)),
        cells(c, "pptbf_cells",
              {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
               VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
              sizeof(gpu::CellsPush)) {
    const gpu::Tables t = gpu::makeTables();
    vk::upload(c, tables, &t, sizeof t);
    set = pipeline.makeSet({&uniforms, &tables, &blocks, &field, &label, &cellRects, &pointSets});
    cellsSet = cells.makeSet({&uniforms, &tables, &pointSets});
  }
  vk::Context& ctx;
  int maxW, maxH;
  Params params{};
  gpu::Uniforms u{};
  bool haveParams = false;
  bool cacheEnabled = true;
  int forcedTileW = 0, forcedTileH = 0;
  vk::Buffer uniforms, tables, blocks, field, label, cellRects;
  size_t slotCapacity;
  vk::Buffer pointSets;
  vk::ComputePipeline pipeline, cells;
  VkDescriptorSet set, cellsSet;
  PointCacheStats lastCache{};

  // Zoomed far out (a world block per few pixels), the table indexed by block needs more
  // entries than w + h + 4: a bigger buffer and a new descriptor set; the old ones stay alive
  // (retired) because commands recorded earlier may still use them.
  std::vector<vk::Buffer> retired;
  void growBlockTable(size_t bytes) {
    if (bytes * 2 / 4 > ctx.limits().maxTexelBufferElements)
      throw std::invalid_argument("PptbfPass: window too far zoomed out (" + std::to_string(bytes / sizeof(BlockEntry)) +
                                  " plane blocks across it; use a smaller --scale or size)");
    retired.push_back(std::move(blocks));
    blocks = vk::Buffer(ctx, bytes * 2, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    set = pipeline.makeSet({&uniforms, &tables, &blocks, &field, &label, &cellRects, &pointSets});
  }

  // Fills the point-set cache for rows [rowBegin, rowEnd); returns whether it is used.
  bool recordPointCache(VkCommandBuffer cmd, const PlaneBlocks& blocks, const Window& window, int rowBegin,
                        int rowEnd);
};

bool PptbfPass::Impl::recordPointCache(VkCommandBuffer cmd, const PlaneBlocks& pb, const Window& window,
                                       int rowBegin, int rowEnd) {
  lastCache = {};
  const size_t nblocks = pb.columns.size() * pb.rows.size();
  if (!cacheEnabled || nblocks > kMaxCacheBlocks) return false;
  const PointCachePlan plan = planPointCache(u, pb, window, rowBegin, rowEnd);
  lastCache.slots = plan.slots;
  if (plan.slots == 0 || size_t(plan.slots) > slotCapacity) return false;
  const size_t bytes = plan.rects.size() * sizeof(CellRect);
  for (size_t off = 0; off < bytes; off += 65536)
    vkCmdUpdateBuffer(cmd, cellRects.handle(), off, std::min<size_t>(65536, bytes - off),
                      reinterpret_cast<const char*>(plan.rects.data()) + off);
  vk::transferBarrier(cmd);
  const int S2 = plan.subdivision * plan.subdivision;
  for (const CellRect& r : plan.rects) {
    const int keys = r.w * r.h * S2;
    for (int first = 0; first < keys; first += kCellsPerDispatch) {
      gpu::CellsPush push{r.ix0, r.iy0, r.w, r.h, r.base, plan.subdivision, first,
                          std::min(kCellsPerDispatch, keys - first)};
      cells.dispatch(cmd, cellsSet, &push, vk::groupsFor(uint32_t(push.count), 64));
    }
  }
  vk::computeBarrier(cmd);
  lastCache.used = true;
  return true;
}

PptbfPass::PptbfPass(vk::Context& ctx, int maxWidth, int maxHeight) {
  if (maxWidth < 1 || maxHeight < 1) throw std::invalid_argument("PptbfPass: empty size");
  impl_ = new Impl(ctx, maxWidth, maxHeight);
}

PptbfPass::~PptbfPass() { delete impl_; }

void PptbfPass::setParams(const Params& params, NegativeKeys keys) {
  const gpu::Uniforms u = gpu::makeUniforms(params, keys);
  std::memcpy(impl_->uniforms.mapped(), &u, sizeof u);
  impl_->u = u;
  impl_->params = params;
  impl_->haveParams = true;
}

int PptbfPass::tilePixels() const {
  // Keep each dispatch well under ~250 ms on lavapipe: relaxation tilings (ids 2, 3) cost
  // about 10x more per pixel than the others.
  const int tiling = impl_->haveParams ? impl_->params.tilingType() : 0;
  return (tiling == 2 || tiling == 3) ? 128 * 128 : 256 * 128;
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
  if (bytes > m.blocks.size()) m.growBlockTable(bytes);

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
  // Earlier dispatches may still read the point sets that the pre-pass rewrites.
  vk::computeBarrier(cmd);
  const bool useCache = m.recordPointCache(cmd, blocks, window, rowBegin, rowEnd);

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
      gpu::Push push = gpu::makePush(blocks, window, x, y, w, h);
      push.useCache = useCache ? 1 : 0;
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
void PptbfPass::setPointCacheEnabled(bool enabled) { impl_->cacheEnabled = enabled; }
PptbfPass::PointCacheStats PptbfPass::lastPointCache() const { return impl_->lastCache; }

}  // namespace spt::pptbf
