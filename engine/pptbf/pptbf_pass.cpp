#include "engine/pptbf/pptbf_pass.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/point_cache.h"
#include "engine/pptbf/variant.h"
#include "engine/vk/context.h"

namespace spt::pptbf {
namespace {

using namespace gpu;  // the shader interface: bindings, constants, push layouts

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
// Pixels per key below which the point-set cache, or the border cache, is not filled: a key
// costs about as much as a few pixels (its P set and 81 candidate samples), its borders about
// 64 border marches (≈ 4 candidates × 4 sectors × 4), i.e. the marches of ≈ 21 pixels.
constexpr int64_t kMinPixelsPerKey = 4;
constexpr int64_t kMinPixelsPerBorderKey = 32;
constexpr size_t kMissHeaderBytes = size_t(kMissHeaderWords) * 4;
// The tiles of a filtered record (a `needed` predicate): one the filter rejects is skipped (on
// lavapipe a masked pixel costs its time), so they are small.
constexpr int kFilteredTile = 64;

constexpr VkDescriptorType kUB = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
constexpr VkDescriptorType kTB = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;

const std::vector<VkDescriptorType>& mainBindings() {
  static const std::vector<VkDescriptorType> b = vk::named({
      {kPptbfBindingUniforms, kUB}, {kPptbfBindingTables, kTB}, {kPptbfBindingBlocks, kTB},
      {kPptbfBindingField, kSB}, {kPptbfBindingLabel, kSB}, {kPptbfBindingCellRects, kTB},
      {kPptbfBindingPointSets, kTB}, {kPptbfBindingBorders, kTB}, {kPptbfBindingMisses, kSB}});
  return b;
}

std::string programKey(const Variant& v) {
  return vk::ComputePipeline::programKey("pptbf", mainBindings(), uint32_t(sizeof(Push)), v.specConstants());
}

// pptbf_side.comp: pptbf.comp's bindings (the uniforms become the pair's storage buffer) and the
// transition's.
const std::vector<VkDescriptorType>& sideBindings() {
  static const std::vector<VkDescriptorType> b = vk::named({
      {kPptbfBindingUniforms, kSB}, {kPptbfBindingTables, kTB}, {kPptbfBindingBlocks, kTB},
      {kPptbfBindingField, kSB}, {kPptbfBindingLabel, kSB}, {kPptbfBindingCellRects, kTB},
      {kPptbfBindingPointSets, kTB}, {kPptbfBindingBorders, kTB}, {kPptbfBindingMisses, kSB},
      {kSideBindingT, kSB}, {kSideBindingSides, kSB}, {kSideBindingGeometryOut, kSB}, {kSideBindingGeometryIn, kTB}});
  return b;
}
std::vector<uint32_t> sideSpecConstants(const Variant& v, int stage) {
  std::vector<uint32_t> s = v.specConstants();
  s.resize(size_t(kSpecSideStage) + 1);
  s[kSpecSideStage] = uint32_t(stage);
  return s;
}
std::string sideProgramKey(const Variant& v, int stage) {
  return vk::ComputePipeline::programKey("pptbf_side", sideBindings(), uint32_t(sizeof(Push)), sideSpecConstants(v, stage));
}

}  // namespace

struct PptbfPass::Impl {
  Impl(vk::Context& c, int w, int h)
      : ctx(c), maxW(w), maxH(h),
        uniforms(c, sizeof(Uniforms)),
        tables(c, sizeof(Tables), vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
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
        // Grown on demand (growBorders); a small one first so that its binding is always valid.
        borders(c, 64 * kBorderEntryBytes, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT) {
    const Tables t = makeTables();
    vk::upload(c, tables, &t, sizeof t);
  }
  vk::Context& ctx;
  int maxW, maxH;
  Params params{};
  Uniforms u{};
  bool haveParams = false;
  bool cacheEnabled = true;
  bool cacheForced = false;  // fill the caches even for windows with few pixels per key (tests)
  Variants variants = Variants::Specialized;
  bool usedFallback = false;
  int forcedTileW = 0, forcedTileH = 0;
  vk::Buffer uniforms, tables, blocks, field, label, misses, cellRects;
  size_t slotCapacity;
  vk::Buffer pointSets;
  vk::Buffer borders;
  PointCacheStats lastCache{};
  int borderPoints = 0, borderSectors = 0;  // of the last recordPointCache (0: no border cache)
  // The miss list's header as each cache-only pass starts it: count 0, then (0, 1, 1) per chunk.
  const std::vector<uint32_t> missHeaderReset = [] {
    std::vector<uint32_t> h(kMissHeaderWords, 1u);
    h[0] = 0;
    for (int c = 0; c < kFixupChunks; ++c) h[4 + 3 * c] = 0;
    return h;
  }();

  // A pipeline with its descriptor set over the current buffers (a new set when a buffer grows;
  // sets a pending submission uses are never rewritten).
  struct Pipeline {
    std::unique_ptr<vk::ComputePipeline> pipe;
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint64_t generation = 0;
  };
  uint64_t generation = 1;  // bumped when a buffer is replaced
  std::map<uint32_t, Pipeline> mainPipes;
  Pipeline cells, bordersPipe;
  // Transition side mode (setTransitionSide): the side (−1: off), the pair's uniforms (real
  // jitters; `u` holds the side's own at jitter 1, for the cache pre-pass), the caller's buffers,
  // and the stage pipelines by (variant, stage).
  int side = -1;
  float uniformT = -1.0f;  // the band's one t (its borders cached at it), −1: t varies
  Uniforms pair[2]{};
  SideBuffers sideBuffers{};
  std::array<VkBuffer, 4> sideHandles{};  // the buffers' handles the side sets were made over
  std::map<uint64_t, Pipeline> sidePipes;
  Pipeline sideCells[2], sideBorders[2];  // pptbf_side_cells/borders.comp (a band of one t), per side
  bool sideCacheUsed = false;  // the last stage's recordPointCache result (reuseCache)
  Pipeline& sidePipeline(const Variant& v, int stage) {
    Pipeline& p = sidePipes[sideKey(v, stage)];
    if (!p.pipe) p.pipe = makeSide(v, stage);
    if (p.generation != generation) {
      const SideBuffers& sb = sideBuffers;
      p.set = p.pipe->makeSet(vk::named(
          {{kPptbfBindingUniforms, sb.pairUniforms}, {kPptbfBindingTables, &tables}, {kPptbfBindingBlocks, &blocks},
           {kPptbfBindingField, &field}, {kPptbfBindingLabel, &label}, {kPptbfBindingCellRects, &cellRects},
           {kPptbfBindingPointSets, &pointSets}, {kPptbfBindingBorders, &borders}, {kPptbfBindingMisses, &misses},
           {kSideBindingT, sb.t}, {kSideBindingSides, sb.sides}, {kSideBindingGeometryOut, sb.geometry},
           {kSideBindingGeometryIn, sb.geometry}}));
      p.generation = generation;
    }
    return p;
  }
  bool sideCellular() const { return pair[0].wblend != 0.0f || pair[1].wblend != 0.0f; }
  // The border cache where the band's one t filled it (the blend stage never asks for a border).
  bool sideBorderCache(bool cacheOnly, int stage) const {
    return cacheOnly && borderPoints > 0 && stage != kSideStageBlend;
  }
  // The side's variant: its own switches, cellular where either side is (its interpolated ω is not
  // 0 inside the band), L2 where both are.
  Variant sideVariant(bool cacheOnly, int stage) const {
    Variant v = specializedFor(u, cacheOnly, sideBorderCache(cacheOnly, stage));
    v.cellular = sideCellular();
    v.l2 = v.l2 && pair[0].wnorm == 2.0f && pair[0].fnorm == 2.0f && pair[1].wnorm == 2.0f && pair[1].fnorm == 2.0f;
    return v;
  }
  Variant generalSideVariant(bool cacheOnly, int stage) const {
    Variant v;
    v.cacheOnly = cacheOnly;
    v.inPlace = !cacheOnly;
    v.borderCache = sideBorderCache(cacheOnly, stage);
    return v;
  }
  // The variant a stage runs: specialized unless that variant was never compiled here and the
  // general one was (as choosePipelines); `fallback` is set when the general one stands in.
  Variant sideChoice(bool cacheOnly, int stage, bool* fallback = nullptr) const {
    const Variant v = variants == Variants::General ? generalSideVariant(cacheOnly, stage) : sideVariant(cacheOnly, stage);
    const Variant g = generalSideVariant(cacheOnly, stage);
    const bool cold = variants == Variants::Specialized && !sidePipes.count(sideKey(v, stage)) &&
                      !ctx.programIsWarm(sideProgramKey(v, stage)) && ctx.programIsWarm(sideProgramKey(g, stage));
    if (fallback) *fallback = cold;
    return cold ? g : v;
  }
  static uint64_t sideKey(const Variant& v, int stage) { return uint64_t(v.key()) << 8 | uint64_t(stage); }
  std::unique_ptr<vk::ComputePipeline> makeSide(const Variant& v, int stage) const {
    return std::make_unique<vk::ComputePipeline>(ctx, "pptbf_side", sideBindings(), uint32_t(sizeof(Push)),
                                                 sideSpecConstants(v, stage));
  }
  // The pre-passes of a side whose band has one t: the pair's uniforms and the sides bound.
  Pipeline& sidePrepass(Pipeline& p, const char* shader, bool borders) {
    if (!p.pipe) {
      auto b = borders ? vk::named({{kPptbfBindingUniforms, kSB}, {kPptbfBindingTables, kTB},
                                    {kBordersBindingPointSets, kTB}, {kBordersBindingBorders, kSB},
                                    {kSideBordersBindingSides, kSB}})
                       : vk::named({{kPptbfBindingUniforms, kSB}, {kPptbfBindingTables, kTB},
                                    {kCellsBindingPointSets, kSB}, {kSideCellsBindingSides, kSB}});
      p.pipe = std::make_unique<vk::ComputePipeline>(
          ctx, shader, b, uint32_t(borders ? sizeof(BordersPush) : sizeof(CellsPush)),
          std::vector<uint32_t>{uint32_t(side)});
    }
    if (p.generation != generation) {
      p.set = borders ? p.pipe->makeSet(vk::named({{kPptbfBindingUniforms, sideBuffers.pairUniforms},
                                                    {kPptbfBindingTables, &tables},
                                                    {kBordersBindingPointSets, &pointSets},
                                                    {kBordersBindingBorders, &this->borders},
                                                    {kSideBordersBindingSides, sideBuffers.sides}}))
                      : p.pipe->makeSet(vk::named({{kPptbfBindingUniforms, sideBuffers.pairUniforms},
                                                    {kPptbfBindingTables, &tables},
                                                    {kCellsBindingPointSets, &pointSets},
                                                    {kSideCellsBindingSides, sideBuffers.sides}}));
      p.generation = generation;
    }
    return p;
  }
  bool sideAtOneT() const { return side >= 0 && uniformT >= 0.0f; }
  Pipeline& pointSetPrepass() { return sideAtOneT() ? sidePrepass(sideCells[side], "pptbf_side_cells", false) : cellsPipeline(); }
  Pipeline& borderPrepass() {
    return sideAtOneT() ? sidePrepass(sideBorders[side], "pptbf_side_borders", true) : bordersPipeline();
  }

  // ---- pipelines ----
  std::unique_ptr<vk::ComputePipeline> makeMain(const Variant& v) {
    return std::make_unique<vk::ComputePipeline>(ctx, "pptbf", mainBindings(), uint32_t(sizeof(Push)),
                                                 v.specConstants());
  }
  Pipeline& mainPipeline(const Variant& v) {
    Pipeline& p = mainPipes[v.key()];
    if (!p.pipe) p.pipe = makeMain(v);
    if (p.generation != generation) {
      p.set = p.pipe->makeSet(vk::named({{kPptbfBindingUniforms, &uniforms}, {kPptbfBindingTables, &tables},
                                         {kPptbfBindingBlocks, &blocks}, {kPptbfBindingField, &field},
                                         {kPptbfBindingLabel, &label}, {kPptbfBindingCellRects, &cellRects},
                                         {kPptbfBindingPointSets, &pointSets}, {kPptbfBindingBorders, &borders},
                                         {kPptbfBindingMisses, &misses}}));
      p.generation = generation;
    }
    return p;
  }
  // Every pipeline the file's records can use, made at once, concurrently (pipeline creation is
  // thread-safe; lavapipe spends ≈ 0.15 s in SPIR-V → NIR per pptbf variant, and a 400² render
  // needs four): the cache pre-passes and the specialized cache-only and in-place variants (or
  // the general shader where those are not warm). Programs are shared through the Context, so a
  // program a record never uses costs its creation once per process.
  uint32_t prefetched = ~0u;
  void prefetchPipelines() {
    const Variant general{};
    const bool cellular = u.wblend != 0.0f;
    std::vector<Variant> wanted;
    if (variants == Variants::General) {
      wanted.push_back(general);
      if (cacheEnabled) wanted.push_back(generalCacheOnlyVariant(!cellular || borderSectorCount() <= kMaxBorderSectors));
    } else {
      for (const Variant& v : {cacheOnlyVariantFor(u), inPlaceVariantFor(u)})
        wanted.push_back(variants == Variants::Specialized && !ctx.programIsWarm(programKey(v)) &&
                                 ctx.programIsWarm(programKey(general))
                             ? general
                             : v);
    }
    const uint32_t key = wanted.front().key() * 31u + wanted.back().key() + (cellular ? 7u : 0u);
    if (key == prefetched) return;
    prefetched = key;
    std::vector<std::function<void()>> jobs;
    std::vector<std::unique_ptr<vk::ComputePipeline>> made(wanted.size());
    for (size_t i = 0; i < wanted.size(); ++i)
      if (!mainPipes.count(wanted[i].key()) && (i == 0 || wanted[i].key() != wanted[0].key()))
        jobs.push_back([this, &made, &wanted, i] { made[i] = makeMain(wanted[i]); });
    if (variants != Variants::General || cacheEnabled) {
      if (!cells.pipe) jobs.push_back([this] { cellsPipeline(); });
      if (cellular && !bordersPipe.pipe) jobs.push_back([this] { bordersPipeline(); });
    }
    if (jobs.empty()) return;
    std::vector<std::future<void>> rest;
    for (size_t j = 1; j < jobs.size(); ++j) rest.push_back(std::async(std::launch::async, jobs[j]));
    jobs[0]();
    for (auto& f : rest) f.get();
    for (size_t i = 0; i < wanted.size(); ++i)
      if (made[i]) mainPipes[wanted[i].key()].pipe = std::move(made[i]);
  }
  Pipeline& cellsPipeline() {
    if (!cells.pipe)
      cells.pipe = std::make_unique<vk::ComputePipeline>(
          ctx, "pptbf_cells",
          vk::named({{kPptbfBindingUniforms, kUB}, {kPptbfBindingTables, kTB}, {kCellsBindingPointSets, kSB}}),
          uint32_t(sizeof(CellsPush)));
    if (cells.generation != generation) {
      cells.set = cells.pipe->makeSet(vk::named(
          {{kPptbfBindingUniforms, &uniforms}, {kPptbfBindingTables, &tables}, {kCellsBindingPointSets, &pointSets}}));
      cells.generation = generation;
    }
    return cells;
  }
  Pipeline& bordersPipeline() {
    if (!bordersPipe.pipe)
      bordersPipe.pipe = std::make_unique<vk::ComputePipeline>(
          ctx, "pptbf_borders",
          vk::named({{kPptbfBindingUniforms, kUB}, {kPptbfBindingTables, kTB}, {kBordersBindingPointSets, kTB},
                     {kBordersBindingBorders, kSB}}),
          uint32_t(sizeof(BordersPush)));
    if (bordersPipe.generation != generation) {
      bordersPipe.set = bordersPipe.pipe->makeSet(
          vk::named({{kPptbfBindingUniforms, &uniforms}, {kPptbfBindingTables, &tables},
                     {kBordersBindingPointSets, &pointSets}, {kBordersBindingBorders, &borders}}));
      bordersPipe.generation = generation;
    }
    return bordersPipe;
  }

  // A buffer replaced by a bigger one: the old one is retired (commands recorded earlier may still
  // use it) and every pipeline gets a new descriptor set.
  void replace(vk::Buffer& buffer, size_t bytes, VkBufferUsageFlags usage) {
    ctx.retire(std::move(buffer));
    buffer = vk::Buffer(ctx, bytes, vk::MemoryUse::Device, usage);
    ++generation;
  }
  // Zoomed far out (a world block per few pixels), the table indexed by block needs more entries
  // than w + h + 4.
  void growBlockTable(size_t bytes) {
    if (bytes * 2 / 4 > ctx.limits().maxTexelBufferElements)
      throw std::invalid_argument("PptbfPass: window too far zoomed out (" + std::to_string(bytes / sizeof(BlockEntry)) +
                                  " plane blocks across it; use a smaller --scale or size)");
    replace(blocks, bytes * 2, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  }
  // Δα = 2π / 2^nexp: sectors fm = ⌊φ / Δα⌋ ∈ [0, 2^nexp] (φ may round up to 2π).
  int borderSectorCount() const { return pptbf::borderSectorCount(u); }

  // ---- the steps of record() ----
  PlaneBlocks recordWindow(VkCommandBuffer cmd, const Window& window);
  bool recordPointCache(VkCommandBuffer cmd, const PlaneBlocks& blocks, const Window& window, int rowBegin,
                        int rowEnd);
  void recordBorders(VkCommandBuffer cmd, int64_t slots, int64_t pixels);
  struct Choice {
    Pipeline* main = nullptr;
    Pipeline* fixup = nullptr;  // cache-only main: the in-place pass of its miss list
  };
  Choice choosePipelines(bool useCache);
  void recordTiles(VkCommandBuffer cmd, Pipeline& main, const PlaneBlocks& blocks, const Window& window, int rowBegin,
                   int rowEnd, bool useCache, int chunk, const std::function<bool(int, int, int, int)>& needed);
  void recordFixups(VkCommandBuffer cmd, Pipeline& fix, const PlaneBlocks& blocks, const Window& window, int rowBegin,
                    int rowEnd, int chunk);
  int tilePixels() const {
    // Keep each dispatch well under ~250 ms on lavapipe: relaxation tilings (ids 2, 3) cost
    // about 10x more per pixel than the others.
    const int tiling = haveParams ? params.tilingType() : 0;
    return (tiling == 2 || tiling == 3) ? 128 * 128 : 256 * 128;
  }
};

// The parameters and the window's block table, into the command buffer.
PlaneBlocks PptbfPass::Impl::recordWindow(VkCommandBuffer cmd, const Window& window) {
  PlaneBlocks pb = makePlaneBlocks(params, window);
  std::vector<BlockEntry> table = pb.columns;
  table.insert(table.end(), pb.rows.begin(), pb.rows.end());
  const size_t bytes = table.size() * sizeof(BlockEntry);
  if (bytes > blocks.size()) growBlockTable(bytes);
  vk::recordUpdate(cmd, uniforms, &u, sizeof u);
  vk::recordUpdate(cmd, blocks, table.data(), bytes);
  return pb;
}

// Fills the point-set cache for rows [rowBegin, rowEnd); returns whether it is used.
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
  if (!cacheForced && side < 0 && u.wblend != 0.0f && pixels < kMinPixelsPerBorderKey * plan.slots &&
      borderSectorCount() <= kMaxBorderSectors)
    return false;
  vk::recordUpdate(cmd, cellRects, plan.rects.data(), plan.rects.size() * sizeof(CellRect));
  Pipeline& pre = pointSetPrepass();
  const int S2 = plan.subdivision * plan.subdivision;
  for (const CellRect& r : plan.rects) {
    const int keys = r.w * r.h * S2;
    for (int first = 0; first < keys; first += kCellsPerDispatch) {
      CellsPush push{glm::ivec4(r.ix0, r.iy0, r.w, r.h), r.base, plan.subdivision, first,
                     std::min(kCellsPerDispatch, keys - first)};
      pre.pipe->dispatch(cmd, pre.set, &push, vk::groupsFor(uint32_t(push.count), kPptbfPrepassGroupSize));
    }
  }
  vk::computeBarrier(cmd);
  lastCache.used = true;
  // A side's cells move with t: its borders are cached only where its band has one t.
  if (side < 0 || uniformT >= 0.0f) recordBorders(cmd, plan.slots, pixels);
  return true;
}

void PptbfPass::Impl::recordBorders(VkCommandBuffer cmd, int64_t slots, int64_t pixels) {
  borderPoints = borderSectors = 0;
  if (side < 0 ? u.wblend == 0.0f : !sideCellular()) return;  // no cellular window: no border is ever asked for
  const int sectors = borderSectorCount();
  const int points = kBorderCandidates;
  const int64_t invocations = slots * points * sectors;
  const size_t bytes = size_t(invocations) * kBorderEntryBytes;
  if (!cacheForced && pixels < kMinPixelsPerBorderKey * slots) return;
  // More sectors than a candidate's mask tells apart (sectors ≥ 31 share a bit) are all cached:
  // worth it for a transition side whose entries are few against its band's marches (three per
  // pixel; a non-cellular side with many sectors and large cells, whose ω(t) is not 0).
  const bool fewEntries = side >= 0 && invocations * 4 <= pixels;
  if (sectors < 1 || (sectors > kMaxBorderSectors && !fewEntries) || bytes > kMaxBorderBytes ||
      bytes / 4 > ctx.limits().maxTexelBufferElements)
    return;
  if (bytes > borders.size())
    replace(borders, std::max(bytes, borders.size() * 2), VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
  Pipeline& pre = borderPrepass();
  for (int64_t first = 0; first < invocations; first += kBordersPerDispatch) {
    BordersPush push{int32_t(first), int32_t(std::min<int64_t>(kBordersPerDispatch, invocations - first)), points,
                     sectors};
    pre.pipe->dispatch(cmd, pre.set, &push, vk::groupsFor(uint32_t(push.count), kPptbfPrepassGroupSize));
  }
  vk::computeBarrier(cmd);
  borderPoints = points;
  borderSectors = sectors;
  lastCache.borderEntries = invocations;
}

// The main pass and (cache-only) its fix-up pass. The cache-only variant has no in-place
// distribute() or border march compiled in (a branch costs both sides on lavapipe); what it
// misses goes to the fix-up pass. A specialized variant never compiled on this machine gives way
// to the general shader when that one is warm: same pixels, no JIT compile.
PptbfPass::Impl::Choice PptbfPass::Impl::choosePipelines(bool useCache) {
  Choice c;
  usedFallback = false;
  const Variant general{};
  if (variants == Variants::General) {
    c.main = &mainPipeline(useCache ? generalCacheOnlyVariant(u.wblend == 0.0f || borderPoints > 0) : general);
    if (useCache) c.fixup = &mainPipeline(general);
    return c;
  }
  const bool cellular = u.wblend != 0.0f;
  const Variant main = specializedFor(u, useCache, !cellular || borderPoints > 0);
  const Variant fix = specializedFor(u, false, false);
  auto cold = [&](const Variant& v) {
    return variants == Variants::Specialized && !mainPipes.count(v.key()) && !ctx.programIsWarm(programKey(v)) &&
           ctx.programIsWarm(programKey(general));
  };
  if (cold(main)) {  // the general shader computes cache misses in place: no fix-up pass
    usedFallback = true;
    c.main = &mainPipeline(general);
    return c;
  }
  if (useCache) {
    if (cold(fix)) {
      usedFallback = true;
      c.fixup = &mainPipeline(general);  // reads the list, computes its pixels in place
    } else {
      c.fixup = &mainPipeline(fix);
    }
  }
  c.main = &mainPipeline(main);
  return c;
}

// Tiles: full-width bands when the window is narrow, else square-ish blocks.
void PptbfPass::Impl::recordTiles(VkCommandBuffer cmd, Pipeline& main, const PlaneBlocks& pb, const Window& window,
                                  int rowBegin, int rowEnd, bool useCache, int chunk,
                                  const std::function<bool(int, int, int, int)>& needed) {
  int tileW = std::min(window.width, 256);
  int tileH = std::max(8, (tilePixels() / tileW) / 8 * 8);
  if (needed) {
    tileW = tileH = kFilteredTile;
  } else if (forcedTileW > 0 && forcedTileH > 0) {
    tileW = forcedTileW;
    tileH = forcedTileH;
  }
  for (int y = rowBegin; y < rowEnd; y += tileH) {
    const int h = std::min(tileH, rowEnd - y);
    for (int x = 0; x < window.width; x += tileW) {
      const int w = std::min(tileW, window.width - x);
      if (needed && !needed(x, y, w, h)) continue;
      Push push = makePush(pb, window, x, y, w, h);
      push.useCache = useCache ? 1 : 0;
      push.borderPoints = useCache ? borderPoints : 0;
      push.borderSectors = useCache ? borderSectors : 0;
      push.fixupChunk = chunk;
      main.pipe->dispatch(cmd, main.set, &push, vk::groupsFor(uint32_t(w), kPptbfWorkgroupSize),
                          vk::groupsFor(uint32_t(h), kPptbfWorkgroupSize));
    }
  }
}

// The pixels the caches missed, in place: one indirect dispatch per chunk of the list (0 groups
// when none).
void PptbfPass::Impl::recordFixups(VkCommandBuffer cmd, Pipeline& fix, const PlaneBlocks& pb, const Window& window,
                                   int rowBegin, int rowEnd, int chunk) {
  vk::computeToIndirectBarrier(cmd);
  const int64_t bandPixels = int64_t(window.width) * (rowEnd - rowBegin);
  for (int c = 0; int64_t(c) * chunk < bandPixels; ++c) {
    Push push = makePush(pb, window, c, rowBegin, window.width, rowEnd - rowBegin);
    push.useCache = 1;
    push.borderPoints = borderPoints;
    push.borderSectors = borderSectors;
    push.fixupChunk = chunk;
    push.fromList = 1;
    fix.pipe->dispatchIndirect(cmd, fix.set, &push, misses, 16 + 12 * VkDeviceSize(c));
  }
}

PptbfPass::PptbfPass(vk::Context& ctx, int maxWidth, int maxHeight) {
  if (maxWidth < 1 || maxHeight < 1) throw std::invalid_argument("PptbfPass: empty size");
  impl_ = std::make_unique<Impl>(ctx, maxWidth, maxHeight);
}

PptbfPass::~PptbfPass() {
  vk::Context& ctx = impl_->ctx;
  ctx.retire(std::move(impl_));  // a pending sequence may still use its buffers and sets
}

void PptbfPass::setParams(const Params& params, NegativeKeys keys) {
  impl_->u = makeUniforms(params, keys);
  impl_->params = params;
  impl_->haveParams = true;
  impl_->side = -1;  // a plain pass again (setTransitionSide sets it after this)
}

int PptbfPass::tilePixels() const { return impl_->tilePixels(); }

void PptbfPass::record(VkCommandBuffer cmd, const Window& window, int rowBegin, int rowEnd) {
  record(cmd, window, rowBegin, rowEnd, {});
}

void PptbfPass::record(VkCommandBuffer cmd, const Window& window, int rowBegin, int rowEnd,
                       const std::function<bool(int, int, int, int)>& needed) {
  Impl& m = *impl_;
  if (!m.haveParams) throw std::logic_error("PptbfPass::record before setParams");
  if (m.side >= 0) throw std::logic_error("PptbfPass::record on a transition side (recordTransitionStage)");
  if (window.width > m.maxW || window.height > m.maxH)
    throw std::invalid_argument("PptbfPass: window larger than the pass was created for");
  if (rowEnd < 0 || rowEnd > window.height) rowEnd = window.height;
  if (rowBegin < 0) rowBegin = 0;
  if (rowBegin >= rowEnd) return;

  m.prefetchPipelines();
  const PlaneBlocks blocks = m.recordWindow(cmd, window);
  const bool useCache = m.recordPointCache(cmd, blocks, window, rowBegin, rowEnd);
  const Impl::Choice pipes = m.choosePipelines(useCache);
  if (pipes.fixup) vk::recordUpdate(cmd, m.misses, m.missHeaderReset.data(), kMissHeaderBytes);
  // Fix-up chunks: a tile's pixels each (a multiple of 64), more for windows beyond 256 tiles.
  const int64_t bandPixels = int64_t(window.width) * (rowEnd - rowBegin);
  const int chunk = int(std::max<int64_t>(m.tilePixels(), (bandPixels + kFixupChunks - 1) / kFixupChunks) + 63) / 64 * 64;
  m.recordTiles(cmd, *pipes.main, blocks, window, rowBegin, rowEnd, useCache, chunk, needed);
  if (pipes.fixup) m.recordFixups(cmd, *pipes.fixup, blocks, window, rowBegin, rowEnd, chunk);
  vk::computeBarrier(cmd);
}

void PptbfPass::setTransitionSide(int side, const Params& a, const Params& b, const SideBuffers& buffers,
                                  NegativeKeys keys, float uniformT) {
  Impl& m = *impl_;
  if (side != 0 && side != 1) throw std::invalid_argument("PptbfPass::setTransitionSide: side must be 0 or 1");
  if (!buffers.pairUniforms || !buffers.sides || !buffers.t || !buffers.geometry)
    throw std::invalid_argument("PptbfPass::setTransitionSide: every buffer is needed");
  setParams(side == 0 ? a : b, keys);
  m.pair[0] = makeUniforms(a, keys);
  m.pair[1] = makeUniforms(b, keys);
  m.u.jitter = 1.0f;  // the cache pre-pass stores the raw points
  // New descriptor sets when a buffer is another one (a grown buffer keeps its owner's address).
  const std::array<VkBuffer, 4> handles{buffers.pairUniforms->handle(), buffers.sides->handle(), buffers.t->handle(),
                                        buffers.geometry->handle()};
  if (handles != m.sideHandles) ++m.generation;
  m.sideHandles = handles;
  m.side = side;
  m.uniformT = uniformT;
  m.sideBuffers = buffers;
  m.sideCacheUsed = false;
}

void PptbfPass::prefetchTransitionStages(std::span<const int> stages) {
  Impl& m = *impl_;
  if (m.side < 0) throw std::logic_error("PptbfPass::prefetchTransitionStages before setTransitionSide");
  std::vector<std::pair<uint64_t, std::unique_ptr<vk::ComputePipeline>>> made;
  std::vector<std::pair<Variant, int>> wanted;
  for (int stage : stages) {
    const Variant v = m.sideChoice(false, stage);
    if (!m.sidePipes.count(Impl::sideKey(v, stage))) wanted.emplace_back(v, stage);
  }
  made.resize(wanted.size());
  std::vector<std::future<void>> rest;
  for (size_t i = 0; i < wanted.size(); ++i) {
    auto job = [&m, &made, &wanted, i] {
      made[i] = {Impl::sideKey(wanted[i].first, wanted[i].second), m.makeSide(wanted[i].first, wanted[i].second)};
    };
    if (i + 1 < wanted.size()) rest.push_back(std::async(std::launch::async, job));
    else job();
  }
  for (auto& f : rest) f.get();
  for (auto& [key, pipe] : made) m.sidePipes[key].pipe = std::move(pipe);
}

void PptbfPass::recordTransitionStage(VkCommandBuffer cmd, const Window& window, int stage, int rowBegin, int rowEnd,
                                      const std::function<bool(int, int, int, int)>& needed, bool reuseCache) {
  Impl& m = *impl_;
  if (m.side < 0) throw std::logic_error("PptbfPass::recordTransitionStage before setTransitionSide");
  if ((stage == kSideStageValue) != (m.side == 1) || stage < kSideStageGeometry || stage > kSideStageBlend)
    throw std::logic_error("PptbfPass::recordTransitionStage: stage " + std::to_string(stage) + " is not side " +
                           std::to_string(m.side) + "'s");
  if (window.width > m.maxW || window.height > m.maxH)
    throw std::invalid_argument("PptbfPass: window larger than the pass was created for");
  if (rowEnd < 0 || rowEnd > window.height) rowEnd = window.height;
  rowBegin = std::max(rowBegin, 0);
  if (rowBegin >= rowEnd) return;

  const PlaneBlocks blocks = m.recordWindow(cmd, window);
  const bool useCache = reuseCache ? m.sideCacheUsed : m.recordPointCache(cmd, blocks, window, rowBegin, rowEnd);
  m.sideCacheUsed = useCache;
  auto pick = [&](bool cacheOnly) -> Impl::Pipeline& {
    bool cold = false;
    const Variant v = m.sideChoice(cacheOnly, stage, &cold);
    m.usedFallback = m.usedFallback || cold;
    return m.sidePipeline(v, stage);
  };
  m.usedFallback = false;
  Impl::Pipeline& main = pick(useCache);
  Impl::Pipeline* fix = useCache ? &pick(false) : nullptr;
  if (fix) vk::recordUpdate(cmd, m.misses, m.missHeaderReset.data(), kMissHeaderBytes);
  const int64_t bandPixels = int64_t(window.width) * (rowEnd - rowBegin);
  const int chunk = int(std::max<int64_t>(m.tilePixels(), (bandPixels + kFixupChunks - 1) / kFixupChunks) + 63) / 64 * 64;
  for (int y = rowBegin; y < rowEnd; y += kFilteredTile)
    for (int x = 0; x < window.width; x += kFilteredTile) {
      const int w = std::min(kFilteredTile, window.width - x), h = std::min(kFilteredTile, rowEnd - y);
      if (needed && !needed(x, y, w, h)) continue;
      Push push = makePush(blocks, window, x, y, w, h);
      push.useCache = useCache ? 1 : 0;
      push.borderPoints = useCache ? m.borderPoints : 0;
      push.borderSectors = useCache ? m.borderSectors : 0;
      push.fixupChunk = chunk;
      main.pipe->dispatch(cmd, main.set, &push, vk::groupsFor(uint32_t(w), kPptbfWorkgroupSize),
                          vk::groupsFor(uint32_t(h), kPptbfWorkgroupSize));
    }
  if (fix) m.recordFixups(cmd, *fix, blocks, window, rowBegin, rowEnd, chunk);
  vk::computeBarrier(cmd);
}

void PptbfPass::recordWarmUp(VkCommandBuffer cmd, bool specialized, bool shared) {
  Impl& m = *impl_;
  if (!m.haveParams) throw std::logic_error("PptbfPass::recordWarmUp before setParams");
  // A dispatch of zero-sized tiles: every invocation returns at once, but the driver compiles
  // the pipeline for it (lavapipe JIT-compiles at the first dispatch).
  Push push{};
  std::vector<Variant> wanted;
  if (specialized)
    wanted = {inPlaceVariantFor(m.u), cacheOnlyVariantFor(m.u)};
  if (shared) wanted.push_back(Variant{});
  vk::recordUpdate(cmd, m.uniforms, &m.u, sizeof m.u);
  for (const Variant& v : wanted) {
    Impl::Pipeline& p = m.mainPipeline(v);
    p.pipe->dispatch(cmd, p.set, &push, 1, 1);
  }
  if (shared) {
    CellsPush cells{};
    m.cellsPipeline().pipe->dispatch(cmd, m.cells.set, &cells, 1);
    BordersPush borders{};
    m.bordersPipeline().pipe->dispatch(cmd, m.bordersPipe.set, &borders, 1);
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
  double ms = 0;
  if (impl_->cells.pipe) ms += impl_->cells.pipe->createMs();
  if (impl_->bordersPipe.pipe) ms += impl_->bordersPipe.pipe->createMs();
  for (const auto& [key, p] : impl_->mainPipes) ms += p.pipe->createMs();
  return ms;
}
const vk::Buffer& PptbfPass::missList() const { return impl_->misses; }
void PptbfPass::setVariants(Variants v) { impl_->variants = v; }
bool PptbfPass::lastUsedFallback() const { return impl_->usedFallback; }
void PptbfPass::setPointCacheEnabled(bool enabled, bool evenForFewPixels) {
  impl_->cacheEnabled = enabled;
  impl_->cacheForced = evenForFewPixels;
}
PptbfPass::PointCacheStats PptbfPass::lastPointCache() const { return impl_->lastCache; }

}  // namespace spt::pptbf
