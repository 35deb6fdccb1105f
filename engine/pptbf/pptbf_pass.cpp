#include "engine/pptbf/pptbf_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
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
// Border cache (shaders/pptbf_borders.comp): 32 bytes per (slot, point, sector). Windows that
// would need more compute the borders per pixel, as without it.
constexpr size_t kMaxBorderBytes = size_t(128) << 20;
constexpr int kBordersPerDispatch = 1 << 15;  // invocations per border dispatch (most leave at k ≥ pN)
constexpr int kBorderEntryBytes = 8 * sizeof(float);
// Sector masks have 32 bits (pptbf_point_cache.glsl); files with 2^nexp > 32 sectors (Δα < 11°)
// march their borders in place: a point inside a key needs all its sectors, which costs more
// than the pixels' own marches at the sizes users render.
constexpr int kMaxBorderSectors = 33;
// Pixels per key below which the point-set cache, or the border cache, is not filled: a key
// costs about as much as a few pixels (its P set and 81 candidate samples), its borders about
// 64 border marches (≈ 4 candidates × 4 sectors × 4), i.e. the marches of ≈ 21 pixels.
constexpr int64_t kMinPixelsPerKey = 4;
constexpr int64_t kMinPixelsPerBorderKey = 32;
// Miss list (shaders/pptbf.comp binding 8): count, then one VkDispatchIndirectCommand per chunk
// of the list, so that no fix-up dispatch computes more pixels than a tile.
constexpr int kFixupChunks = 256;  // kFixupChunks (GLSL)
constexpr size_t kMissHeaderBytes = 16 + 12 * kFixupChunks;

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
        // Header (indirect dispatch, count) and one index per pixel of the largest window.
        misses(c, kMissHeaderBytes + size_t(w) * h * sizeof(uint32_t), vk::MemoryUse::Device,
               VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT),
        cellRects(c, kMaxCacheBlocks * sizeof(CellRect), vk::MemoryUse::Device,
                  VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        slotCapacity(cacheSlots(w, h)),
        pointSets(c, slotCapacity * kPointSlotFloats * sizeof(float), vk::MemoryUse::Device,
                  VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        cells(c, "pptbf_cells",
              {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
               VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
              sizeof(gpu::CellsPush)),
        bordersPipe(c, "pptbf_borders",
                    {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                     VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                    sizeof(gpu::BordersPush)),
        // Grown on demand (growBorders); a small one first so that binding 7 is always valid.
        borders(c, 64 * kBorderEntryBytes, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT) {
    const gpu::Tables t = gpu::makeTables();
    vk::upload(c, tables, &t, sizeof t);
    makeSets();
    cellsSet = cells.makeSet({&uniforms, &tables, &pointSets});
  }
  vk::Context& ctx;
  int maxW, maxH;
  Params params{};
  gpu::Uniforms u{};
  bool haveParams = false;
  bool cacheEnabled = true;
  bool cacheForced = false;  // fill the caches even for windows with few pixels per key (tests)
  bool specialize = true;    // main passes specialized to the file (else the general shader, tests)
  int forcedTileW = 0, forcedTileH = 0;
  vk::Buffer uniforms, tables, blocks, field, label, misses, cellRects;
  size_t slotCapacity;
  vk::Buffer pointSets;
  vk::ComputePipeline cells, bordersPipe;
  vk::Buffer borders;
  VkDescriptorSet cellsSet, bordersSet;

  // Variants of shaders/pptbf.comp (its specialization constants), made when first needed and
  // shared through the Context (vk::ComputeProgram). The main passes are specialized to the
  // file's switches: cache-only where the caches are filled, else in place; the in-place one
  // also runs the cache-only pass's fix-up lists. The general shader, which reads the switches
  // from the uniforms, runs only with setSpecialized(false) (tests compare against it).
  struct Variant {
    bool cacheOnly = false, cellular = true;
    int32_t mixture = -1, shape = -1;  // −1: from the uniforms
    bool l2 = false;                   // the window and feature norms are both 2
    int32_t freq = -1;                 // −1: from the uniforms; 0: frequency 0; 1: not 0
    bool borderCache = true;           // cache-only: the border cache is filled (else marched in place)
    bool inPlace = false;              // no cache is read
    uint32_t key() const {
      return uint32_t(cacheOnly) | uint32_t(cellular) << 1 | uint32_t(mixture + 1) << 2 | uint32_t(shape + 1) << 6 |
             uint32_t(l2) << 10 | uint32_t(freq + 1) << 11 | uint32_t(borderCache) << 13 | uint32_t(inPlace) << 14;
    }
    std::vector<uint32_t> specConstants() const {
      return {cacheOnly, cellular, uint32_t(mixture), uint32_t(shape), l2, uint32_t(freq), borderCache, inPlace};
    }
  };
  // The file's switches folded in; cache-only (else in place, for windows that fill no cache).
  Variant specializedFor(const gpu::Uniforms& v, bool cacheOnly) const {
    Variant r;
    r.cacheOnly = cacheOnly;
    r.inPlace = !cacheOnly;
    r.borderCache = false;
    r.cellular = v.wblend != 0.0f;
    if (v.mixture >= 0 && v.mixture <= 5) r.mixture = v.mixture;
    if (v.shape >= 0 && v.shape <= 3) r.shape = v.shape;
    r.l2 = v.wnorm == 2.0f && v.fnorm == 2.0f;
    r.freq = v.freq != 0 ? 1 : 0;
    return r;
  }
  struct Pipeline {
    std::unique_ptr<vk::ComputePipeline> pipe;
    VkDescriptorSet set = VK_NULL_HANDLE;
  };
  std::map<uint32_t, Pipeline> variants;
  Pipeline& variant(const Variant& v) {
    Pipeline& p = variants[v.key()];
    if (!p.pipe) {
      p.pipe = std::make_unique<vk::ComputePipeline>(
          ctx, "pptbf",
          std::vector<VkDescriptorType>{VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                        VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                        VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                        VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                        VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
          uint32_t(sizeof(gpu::Push)), v.specConstants());
      p.set = makeMainSet(*p.pipe);
    }
    return p;
  }
  VkDescriptorSet makeMainSet(vk::ComputePipeline& pipe) {
    return pipe.makeSet({&uniforms, &tables, &blocks, &field, &label, &cellRects, &pointSets, &borders, &misses});
  }
  PointCacheStats lastCache{};
  int borderPoints = 0, borderSectors = 0;  // of the last recordPointCache (0: no border cache)
  // The miss list's header as each cache-only pass starts it: count 0, then (0, 1, 1) per chunk.
  const std::vector<uint32_t> missHeaderReset = [] {
    std::vector<uint32_t> h(kMissHeaderBytes / 4, 1u);
    h[0] = 0;
    for (int c = 0; c < kFixupChunks; ++c) h[4 + 3 * c] = 0;
    return h;
  }();

  void makeSets() {
    for (auto& [key, p] : variants) p.set = makeMainSet(*p.pipe);
    bordersSet = bordersPipe.makeSet({&uniforms, &tables, &pointSets, &borders});
  }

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
    makeSets();
  }
  // The border cache grows the same way (its size follows the window's keys and the file's sectors).
  void growBorders(size_t bytes) {
    retired.push_back(std::move(borders));
    borders = vk::Buffer(ctx, bytes, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    makeSets();
  }
  void recordBorders(VkCommandBuffer cmd, int64_t slots, int64_t pixels);
  // Δα = 2π / 2^nexp: sectors fm = ⌊φ / Δα⌋ ∈ [0, 2^nexp] (φ may round up to 2π).
  int borderSectorCount() const { return int(std::lround(2.0 * 3.14159265358979 / double(u.dalpha))) + 1; }

  // Fills the point-set cache for rows [rowBegin, rowEnd); returns whether it is used.
  bool recordPointCache(VkCommandBuffer cmd, const PlaneBlocks& blocks, const Window& window, int rowBegin,
                        int rowEnd);
};

bool PptbfPass::Impl::recordPointCache(VkCommandBuffer cmd, const PlaneBlocks& pb, const Window& window,
                                       int rowBegin, int rowEnd) {
  lastCache = {};
  borderPoints = borderSectors = 0;
  const size_t nblocks = pb.columns.size() * pb.rows.size();
  if (!cacheEnabled || nblocks > kMaxCacheBlocks) return false;
  const PointCachePlan plan = planPointCache(u, pb, window, rowBegin, rowEnd);
  lastCache.slots = plan.slots;
  if (plan.slots == 0 || size_t(plan.slots) > slotCapacity) return false;
  // A key's pre-pass work (its P set, its candidates, their borders) pays only when enough
  // pixels share it: coarse pyramid levels cover the same keys with 4^L fewer pixels.
  const int64_t pixels = int64_t(window.width) * (rowEnd - rowBegin);
  if (!cacheForced && pixels < kMinPixelsPerKey * plan.slots) return false;
  // A cellular window whose borders would be marched in place: the point sets alone save no time
  // there (measured at 18-62 pixels per key on four cellular files, ±5 %), and the in-place
  // variant, which the fix-up pass needs anyway, spares a third JIT-compiled variant.
  if (!cacheForced && u.wblend != 0.0f && pixels < kMinPixelsPerBorderKey * plan.slots &&
      borderSectorCount() <= kMaxBorderSectors)
    return false;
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
  recordBorders(cmd, plan.slots, pixels);
  return true;
}

void PptbfPass::Impl::recordBorders(VkCommandBuffer cmd, int64_t slots, int64_t pixels) {
  borderPoints = borderSectors = 0;
  if (u.wblend == 0.0f) return;  // no cellular window: no border is ever asked for
  const int sectors = borderSectorCount();
  const int points = kBorderCandidates;
  const int64_t invocations = slots * points * sectors;
  const size_t bytes = size_t(invocations) * kBorderEntryBytes;
  if (!cacheForced && pixels < kMinPixelsPerBorderKey * slots) return;
  if (sectors < 1 || sectors > kMaxBorderSectors || bytes > kMaxBorderBytes ||
      bytes / 4 > ctx.limits().maxTexelBufferElements)
    return;
  if (bytes > borders.size()) growBorders(std::max(bytes, borders.size() * 2));
  for (int64_t first = 0; first < invocations; first += kBordersPerDispatch) {
    gpu::BordersPush push{int32_t(first), int32_t(std::min<int64_t>(kBordersPerDispatch, invocations - first)),
                          points, sectors};
    bordersPipe.dispatch(cmd, bordersSet, &push, vk::groupsFor(uint32_t(push.count), 64));
  }
  vk::computeBarrier(cmd);
  borderPoints = points;
  borderSectors = sectors;
  lastCache.borderEntries = invocations;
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

  // The cache-only variant has no in-place distribute() or border march compiled in (a branch
  // costs both sides on lavapipe); what it misses goes to the fix-up pass below.
  const bool cellular = m.u.wblend != 0.0f;
  const bool cacheOnly = useCache && m.specialize;  // a cached window takes the cache-only pass
  Impl::Variant mainVariant;  // the general shader unless specialized
  if (m.specialize) {
    mainVariant = m.specializedFor(m.u, cacheOnly);
    mainVariant.borderCache = cacheOnly && (!cellular || m.borderPoints > 0);
  }
  Impl::Pipeline& main = m.variant(mainVariant);
  if (cacheOnly) {
    // The previous record's fix-up pass may still read the header (indirect command).
    VkMemoryBarrier war2{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                         VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &war2, 0, nullptr, 0, nullptr);
    vkCmdUpdateBuffer(cmd, m.misses.handle(), 0, kMissHeaderBytes, m.missHeaderReset.data());
    vk::transferBarrier(cmd);
  }

  // Tiles: full-width bands when the window is narrow, else square-ish blocks.
  const int tileArea = tilePixels();
  // Fix-up chunks: a tile's pixels each (a multiple of 64), more for windows beyond 256 tiles.
  const int64_t bandPixels = int64_t(window.width) * (rowEnd - rowBegin);
  const int chunk = int(std::max<int64_t>(tileArea, (bandPixels + kFixupChunks - 1) / kFixupChunks) + 63) / 64 * 64;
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
      push.borderPoints = useCache ? m.borderPoints : 0;
      push.borderSectors = useCache ? m.borderSectors : 0;
      push.fixupChunk = chunk;
      main.pipe->dispatch(cmd, main.set, &push, vk::groupsFor(uint32_t(w), gpu::kWorkgroupSize),
                          vk::groupsFor(uint32_t(h), gpu::kWorkgroupSize));
    }
  }
  if (cacheOnly) {
    // The pixels the caches missed, in place: one indirect dispatch per chunk of the list
    // (0 groups when none).
    VkMemoryBarrier list{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    list.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
    list.dstAccessMask = VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                         VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &list, 0,
                         nullptr, 0, nullptr);
    Impl::Pipeline& fix = m.variant(m.specializedFor(m.u, false));  // in place
    for (int c = 0; int64_t(c) * chunk < bandPixels; ++c) {
      gpu::Push push = gpu::makePush(blocks, window, c, rowBegin, window.width, rowEnd - rowBegin);
      push.useCache = 1;
      push.borderPoints = m.borderPoints;
      push.borderSectors = m.borderSectors;
      push.fixupChunk = chunk;
      push.fromList = 1;
      fix.pipe->dispatchIndirect(cmd, fix.set, &push, m.misses, 16 + 12 * VkDeviceSize(c));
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
double PptbfPass::pipelineCreateMs() const {
  double ms = impl_->cells.createMs() + impl_->bordersPipe.createMs();
  for (const auto& [key, p] : impl_->variants) ms += p.pipe->createMs();
  return ms;
}
const vk::Buffer& PptbfPass::missList() const { return impl_->misses; }
void PptbfPass::setSpecialized(bool specialized) { impl_->specialize = specialized; }
void PptbfPass::setPointCacheEnabled(bool enabled, bool evenForFewPixels) {
  impl_->cacheEnabled = enabled;
  impl_->cacheForced = evenForFewPixels;
}
PptbfPass::PointCacheStats PptbfPass::lastPointCache() const { return impl_->lastCache; }

}  // namespace spt::pptbf
