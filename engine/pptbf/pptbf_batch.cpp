#include "engine/pptbf/pptbf_batch.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "engine/pptbf/gpu_layout.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/variant.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline.h"

namespace spt::pptbf {
namespace {
using namespace gpu;

struct Instance {
  PPTBF_BATCH_INSTANCE_FIELDS(SPT_FIELD)
};
static_assert(sizeof(Instance) == 48);
struct BatchPush {
  PPTBF_BATCH_PUSH_FIELDS(SPT_FIELD)
};

constexpr VkDescriptorType kTB = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr int kTileW = 256, kTileH = 128;  // pixels per dispatch and window (as PptbfPass)

}  // namespace

struct PptbfBatch::Impl {
  Impl(vk::Context& c, int n, int w, int h)
      : ctx(c), maxItems(n), maxW(w), maxH(h), slice(size_t(w) * h),
        uniforms(c, size_t(n) * sizeof(Uniforms)),
        tables(c, sizeof(Tables), vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        blocks(c, size_t(n) * size_t(w + h + 4) * sizeof(BlockEntry), vk::MemoryUse::Device,
               VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT),
        instances(c, size_t(n) * sizeof(Instance)),
        field(c, size_t(n) * slice * sizeof(float)),
        label(c, size_t(n) * slice * sizeof(float)) {
    const Tables t = makeTables();
    vk::upload(c, tables, &t, sizeof t);
  }
  vk::Context& ctx;
  int maxItems, maxW, maxH;
  size_t slice;
  vk::Buffer uniforms, tables, blocks, instances, field, label;
  uint64_t generation = 1;
  struct Pipeline {
    std::unique_ptr<vk::ComputePipeline> pipe;
    VkDescriptorSet set = VK_NULL_HANDLE;
    uint64_t generation = 0;
  };
  std::map<uint32_t, Pipeline> pipes;
  int lastBuckets = 0;
  Mode mode = Mode::Grouped;
  std::unique_ptr<PptbfPass> pass;  // PerWindow
  PptbfPass::Variants passVariants = PptbfPass::Variants::Specialized;
  void recordPerWindow(VkCommandBuffer cmd, std::span<const BatchItem> items);

  Pipeline& pipeline(const Variant& v) {
    Pipeline& p = pipes[v.key()];
    if (!p.pipe)
      p.pipe = std::make_unique<vk::ComputePipeline>(
          ctx, "pptbf_batch",
          vk::named({{kPptbfBindingUniforms, kSB}, {kPptbfBindingTables, kTB}, {kPptbfBindingBlocks, kTB},
                     {kPptbfBindingField, kSB}, {kPptbfBindingLabel, kSB}, {kBatchBindingInstances, kSB}}),
          uint32_t(sizeof(BatchPush)), v.specConstants());
    if (p.generation != generation) {
      p.set = p.pipe->makeSet(vk::named({{kPptbfBindingUniforms, &uniforms}, {kPptbfBindingTables, &tables},
                                         {kPptbfBindingBlocks, &blocks}, {kPptbfBindingField, &field},
                                         {kPptbfBindingLabel, &label}, {kBatchBindingInstances, &instances}}));
      p.generation = generation;
    }
    return p;
  }
};

PptbfBatch::PptbfBatch(vk::Context& ctx, int maxItems, int maxWidth, int maxHeight) {
  if (maxItems < 1 || maxWidth < 1 || maxHeight < 1) throw std::invalid_argument("PptbfBatch: empty size");
  impl_ = std::make_unique<Impl>(ctx, maxItems, maxWidth, maxHeight);
  setMode(ctx.isSoftware() ? Mode::PerWindow : Mode::Grouped);
}

void PptbfBatch::setMode(Mode mode) {
  impl_->mode = mode;
  if (mode == Mode::PerWindow && !impl_->pass) {
    impl_->pass = std::make_unique<PptbfPass>(impl_->ctx, impl_->maxW, impl_->maxH);
    impl_->pass->setVariants(impl_->passVariants);
  }
}

void PptbfBatch::setPassVariants(PptbfPass::Variants variants) {
  impl_->passVariants = variants;
  if (impl_->pass) impl_->pass->setVariants(variants);
}

PptbfBatch::Mode PptbfBatch::mode() const { return impl_->mode; }

void PptbfBatch::Impl::recordPerWindow(VkCommandBuffer cmd, std::span<const BatchItem> items) {
  for (size_t i = 0; i < items.size(); ++i) {
    const Window& w = items[i].window;
    pass->setParams(items[i].params, items[i].keys);
    pass->record(cmd, w);  // starts with a barrier against the previous window's copy
    const size_t bytes = size_t(w.width) * w.height * sizeof(float);
    vk::recordCopy(cmd, pass->field(), field, bytes, 0, i * slice * sizeof(float));
    vk::recordCopy(cmd, pass->label(), label, bytes, 0, i * slice * sizeof(float));
  }
  vk::transferBarrier(cmd);
  lastBuckets = 0;
}

PptbfBatch::~PptbfBatch() {
  vk::Context& ctx = impl_->ctx;
  ctx.retire(std::move(impl_));  // a pending sequence may still use its buffers and sets
}

void PptbfBatch::record(VkCommandBuffer cmd, std::span<const BatchItem> items) {
  Impl& m = *impl_;
  if (items.empty()) return;
  if (int(items.size()) > m.maxItems) throw std::invalid_argument("PptbfBatch: more items than the batch was made for");
  for (const BatchItem& it : items)
    if (it.window.width > m.maxW || it.window.height > m.maxH)
      throw std::invalid_argument("PptbfBatch: window larger than the batch was made for");
  vk::beforeTransferWrite(cmd);  // earlier readers of the slices
  if (m.mode == Mode::PerWindow) return m.recordPerWindow(cmd, items);
  // Buckets: the in-place variant each file specializes to; windows of a bucket are contiguous.
  std::vector<Uniforms> uniforms(items.size());
  std::map<uint32_t, std::vector<uint32_t>> buckets;
  std::map<uint32_t, Variant> variants;
  for (size_t i = 0; i < items.size(); ++i) {
    const Window& w = items[i].window;
    if (w.width > m.maxW || w.height > m.maxH)
      throw std::invalid_argument("PptbfBatch: window larger than the batch was made for");
    uniforms[i] = makeUniforms(items[i].params, items[i].keys);
    const Variant v = specializedFor(uniforms[i], false, false);
    buckets[v.key()].push_back(uint32_t(i));
    variants[v.key()] = v;
  }
  std::vector<Instance> instances;
  std::vector<BlockEntry> table;
  for (const auto& [key, members] : buckets)
    for (uint32_t i : members) {
      const PlaneBlocks pb = makePlaneBlocks(items[i].params, items[i].window);
      Instance in{};
      in.width = items[i].window.width;
      in.height = items[i].window.height;
      in.oxl = pb.oxl;
      in.oyl = pb.oyl;
      in.scale = pb.scale;
      in.columns = int32_t(table.size());
      table.insert(table.end(), pb.columns.begin(), pb.columns.end());
      in.rows = int32_t(table.size());
      table.insert(table.end(), pb.rows.begin(), pb.rows.end());
      in.periodX = pb.periodX;
      in.periodY = pb.periodY;
      in.params = int32_t(i);
      in.offset = uint32_t(size_t(i) * m.slice);
      instances.push_back(in);
    }
  const size_t tableBytes = table.size() * sizeof(BlockEntry);
  if (tableBytes > m.blocks.size()) {  // windows zoomed far out: more blocks than w + h + 4 each
    if (tableBytes * 2 / 4 > m.ctx.limits().maxTexelBufferElements)
      throw std::invalid_argument("PptbfBatch: windows too far zoomed out");
    m.ctx.retire(std::move(m.blocks));
    m.blocks = vk::Buffer(m.ctx, tableBytes * 2, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    ++m.generation;
  }
  vk::recordUpdate(cmd, m.uniforms, uniforms.data(), uniforms.size() * sizeof(Uniforms));
  vk::recordUpdate(cmd, m.instances, instances.data(), instances.size() * sizeof(Instance));
  vk::recordUpdate(cmd, m.blocks, table.data(), tableBytes);

  int maxW = 0, maxH = 0;
  for (const BatchItem& it : items) {
    maxW = std::max(maxW, it.window.width);
    maxH = std::max(maxH, it.window.height);
  }
  const uint32_t maxZ = m.ctx.limits().maxComputeWorkGroupCount[2];
  int first = 0;
  for (const auto& [key, members] : buckets) {
    Impl::Pipeline& p = m.pipeline(variants[key]);
    for (int y = 0; y < maxH; y += kTileH)
      for (int x = 0; x < maxW; x += kTileW)
        for (size_t z = 0; z < members.size(); z += maxZ) {
          const int w = std::min(kTileW, maxW - x), h = std::min(kTileH, maxH - y);
          BatchPush push{x, y, w, h, first + int(z)};
          p.pipe->dispatch(cmd, p.set, &push, vk::groupsFor(uint32_t(w), kPptbfWorkgroupSize),
                           vk::groupsFor(uint32_t(h), kPptbfWorkgroupSize),
                           uint32_t(std::min<size_t>(maxZ, members.size() - z)));
        }
    first += int(members.size());
  }
  m.lastBuckets = int(buckets.size());
  vk::computeBarrier(cmd);
}

const vk::Buffer& PptbfBatch::field() const { return impl_->field; }
const vk::Buffer& PptbfBatch::label() const { return impl_->label; }
size_t PptbfBatch::slicePixels() const { return impl_->slice; }
int PptbfBatch::maxItems() const { return impl_->maxItems; }
int PptbfBatch::lastBuckets() const { return impl_->lastBuckets; }

}  // namespace spt::pptbf
