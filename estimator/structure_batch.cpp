#include "estimator/structure_batch.h"

#include <cstring>
#include <optional>
#include <stdexcept>

#include "engine/pptbf/pptbf_batch.h"
#include "engine/pptbf/threshold_stats_pass.h"
#include "engine/vk/buffer.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamps.h"
#include "estimator/descriptor_pass.h"

namespace spt::estimator {

struct StructureBatch::Impl {
  Impl(vk::Context& c, const DescriptorDesign& d, int size, int n, std::vector<float> lv, bool keep, int flight,
       pptbf::PptbfPass::Variants variants, int tile)
      : ctx(c), design(d), imageSize(size), maxItems(n), levels(std::move(lv)), keepBinaries(keep),
        inFlight(flight), batch(c, n, size, size), stats(c, batch.field(), n),
        desc(c, d, tile, n * int(levels.size()), uint64_t(n) * levels.size() * wordsPerImage(size),
             n * int(levels.size()) * int(tilesFor(size, size, tile).size())) {
    if (levels.empty() || levels.size() > size_t(pptbf::kMaxStatsThresholds))
      throw std::invalid_argument("StructureBatch: 1..4 levels");
    batch.setPassVariants(variants);
    const size_t images = size_t(n) * levels.size();
    for (int s = 0; s < inFlight; ++s) {
      Slot slot;
      slot.out = vk::Buffer(c, images * size_t(desc.outWordsPerImage()) * 4, vk::MemoryUse::Readback);
      if (keepBinaries) slot.bits = vk::Buffer(c, images * wordsPerImage(size) * 4, vk::MemoryUse::Readback);
      slot.ts = std::make_unique<vk::Timestamps>(c, 4);
      slots.push_back(std::move(slot));
    }
  }
  static size_t wordsPerImage(int size) { return size_t((size + 31) / 32) * size_t(size); }

  struct Slot {
    vk::Buffer out, bits;
    std::unique_ptr<vk::Timestamps> ts;
    bool busy = false;
  };
  struct Pending {
    std::optional<vk::Sequence> seq;
    int slot = 0;
    std::vector<BitImage> images;
  };

  vk::Context& ctx;
  const DescriptorDesign& design;
  int imageSize, maxItems;
  std::vector<float> levels;
  bool keepBinaries;
  int inFlight;
  pptbf::PptbfBatch batch;
  pptbf::ThresholdStatsPass stats;
  DescriptorPass desc;
  std::vector<Slot> slots;
  std::deque<Pending> pending;
};

StructureBatch::StructureBatch(vk::Context& ctx, const DescriptorDesign& design, int imageSize, int maxItems,
                               std::vector<float> levels, bool keepBinaries, int inFlight,
                               pptbf::PptbfPass::Variants variants, int tileSize) {
  if (maxItems < 1 || inFlight < 1) throw std::invalid_argument("StructureBatch: capacity");
  if (tileSize <= 0) tileSize = imageSize;
  if (tileSize > imageSize) throw std::invalid_argument("StructureBatch: tile larger than the image size");
  impl_ = std::make_unique<Impl>(ctx, design, imageSize, maxItems, std::move(levels), keepBinaries, inFlight, variants,
                                 tileSize);
}

StructureBatch::~StructureBatch() {
  while (!impl_->pending.empty()) impl_->pending.pop_front();  // their sequences wait on destruction
}

int StructureBatch::maxItems() const { return impl_->maxItems; }
int StructureBatch::levels() const { return int(impl_->levels.size()); }
size_t StructureBatch::pending() const { return impl_->pending.size(); }

void StructureBatch::submit(std::span<const StructureItem> items) {
  Impl& m = *impl_;
  if (items.empty()) throw std::invalid_argument("StructureBatch: no items");
  if (int(items.size()) > m.maxItems) throw std::invalid_argument("StructureBatch: too many items");
  int slot = -1;
  for (int s = 0; s < int(m.slots.size()); ++s)
    if (!m.slots[size_t(s)].busy) slot = s;
  if (slot < 0) throw std::logic_error("StructureBatch: every readback slot is pending (collect first)");
  const int L = int(m.levels.size());
  std::vector<pptbf::BatchItem> bi;
  std::vector<pptbf::StatsRequest> requests;
  std::vector<std::pair<int, int>> sizes;
  std::vector<PackJob> jobs;
  const size_t slice = m.batch.slicePixels();
  for (size_t i = 0; i < items.size(); ++i) {
    const pptbf::Window& w = items[i].window;
    if (w.width > m.imageSize || w.height > m.imageSize) throw std::invalid_argument("StructureBatch: window too large");
    bi.push_back({items[i].params, w});
    pptbf::StatsRequest r;
    r.offset = i * slice;
    r.count = uint32_t(w.width * w.height);
    r.thresholds = m.levels;
    if (items[i].level >= 0.0f) {
      if (L != 1) throw std::invalid_argument("StructureBatch: a per-item level needs a batch of one level");
      if (!(items[i].level <= 1.0f)) throw std::invalid_argument("StructureBatch: level outside [0, 1]");
      r.thresholds = {items[i].level};
    }
    requests.push_back(r);
    for (int l = 0; l < L; ++l) {
      sizes.push_back({w.width, w.height});
      jobs.push_back({i * slice, uint32_t(i * pptbf::kMaxStatsThresholds + size_t(l))});
    }
  }
  Impl::Pending p;
  p.slot = slot;
  p.images = m.desc.layout(sizes);
  p.seq.emplace(m.ctx);
  vk::Sequence& seq = *p.seq;
  Impl::Slot& s = m.slots[size_t(slot)];
  vk::Timestamps& ts = *s.ts;
  const bool timed = ts.supported();
  if (timed) {
    ts.reset(seq);
    ts.write(seq, 0);
  }
  m.batch.record(seq, bi);
  if (timed) ts.write(seq, 1);
  m.stats.record(seq, requests);
  if (timed) ts.write(seq, 2);
  m.desc.recordPack(seq, m.batch.field(), m.stats.stats(), p.images, jobs);
  m.desc.recordDescribe(seq, p.images);
  if (timed) ts.write(seq, 3);
  vk::recordCopy(seq, m.desc.out(), s.out, p.images.size() * size_t(m.desc.outWordsPerImage()) * 4);
  if (m.keepBinaries) {
    uint64_t words = 0;
    for (const BitImage& im : p.images) words += im.words();
    vk::recordCopy(seq, m.desc.bits(), s.bits, words * 4);
  }
  vk::transferBarrier(seq);
  seq.submit();
  s.busy = true;
  m.pending.push_back(std::move(p));
}

StructureResult StructureBatch::collect() {
  Impl& m = *impl_;
  if (m.pending.empty()) throw std::logic_error("StructureBatch: nothing pending");
  Impl::Pending p = std::move(m.pending.front());
  m.pending.pop_front();
  p.seq->wait();
  Impl::Slot& s = m.slots[size_t(p.slot)];
  StructureResult r;
  if (s.ts->supported()) {
    r.pptbfMs = s.ts->elapsedMs(0, 1);
    r.statsMs = s.ts->elapsedMs(1, 2);
    r.descriptorMs = s.ts->elapsedMs(2, 3);
  }
  const uint32_t* out = static_cast<const uint32_t*>(s.out.mapped());
  const uint32_t* bits = m.keepBinaries ? static_cast<const uint32_t*>(s.bits.mapped()) : nullptr;
  for (size_t i = 0; i < p.images.size(); ++i) {
    r.descriptors.push_back(DescriptorPass::decode(m.design, out + i * size_t(m.desc.outWordsPerImage())));
    if (bits) {
      const BitImage& im = p.images[i];
      PackedImage pi;
      pi.width = im.width;
      pi.height = im.height;
      pi.stride = im.stride();
      pi.words.assign(bits + im.bitsOffset, bits + im.bitsOffset + im.words());
      r.binaries.push_back(std::move(pi));
    }
  }
  s.busy = false;
  return r;
}

StructureResult StructureBatch::run(std::span<const StructureItem> items) {
  if (pending()) throw std::logic_error("StructureBatch::run with batches pending");
  submit(items);
  return collect();
}

}  // namespace spt::estimator
