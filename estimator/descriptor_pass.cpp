#include "estimator/descriptor_pass.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include "engine/vk/barriers.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/sequence.h"

namespace spt::estimator {
namespace {

using namespace dbgpu;
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;

struct GpuPackJob {
  DB_PACK_JOB_FIELDS(SPT_FIELD)
};
struct GpuPackPush {
  DB_PACK_PUSH_FIELDS(SPT_FIELD)
};
struct GpuTile {
  DB_TILE_FIELDS(SPT_FIELD)
};
struct GpuTilePush {
  DB_TILE_PUSH_FIELDS(SPT_FIELD)
};
struct GpuImage {
  DB_IMAGE_FIELDS(SPT_FIELD)
};
struct GpuFinalPush {
  DB_FINAL_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(GpuPackJob) == 32 && sizeof(GpuTile) == 32 && sizeof(GpuImage) == 16);
static_assert(sizeof(Displacement) == 8);

uint32_t checked32(uint64_t v, const char* what) {
  if (v > UINT32_MAX) throw std::invalid_argument(std::string("DescriptorPass: ") + what + " beyond 32 bits");
  return uint32_t(v);
}

}  // namespace

struct DescriptorPass::Impl {
  Impl(vk::Context& c, const DescriptorDesign& d, int t, int images, uint64_t bitWords, int tiles)
      : ctx(c), design(d), tileSize(t), maxImages(images), maxBitWords(bitWords), maxTiles(tiles),
        bits(c, std::max<uint64_t>(bitWords, 1) * 4),
        packJobs(c, size_t(images) * sizeof(GpuPackJob)),
        tileTable(c, size_t(tiles) * sizeof(GpuTile)),
        counts(c, size_t(tiles) * kDbCountWords * 4),
        offsets(c, size_t(kDbMaxDisplacements) * sizeof(Displacement)),
        imageTable(c, size_t(images) * sizeof(GpuImage)),
        featureTable(c, std::max<size_t>(d.features.size(), 1) * sizeof(Feature)),
        out(c, size_t(images) * size_t(d.words() + 2) * 4),
        pack(c, "db_pack", vk::named({{kPackBindingField, kSB}, {kPackBindingStats, kSB}, {kPackBindingJobs, kSB},
                                      {kPackBindingBits, kSB}}),
             sizeof(GpuPackPush)),
        s2(c, "db_s2", tileBindings(), sizeof(GpuTilePush)),
        chords(c, "db_chords", tileBindings(), sizeof(GpuTilePush)),
        finalize(c, "db_finalize", vk::named({{kFinalBindingCounts, kSB}, {kFinalBindingImages, kSB},
                                              {kFinalBindingLayout, kSB}, {kFinalBindingOut, kSB}}),
                 sizeof(GpuFinalPush)) {
    if (d.displacements.empty() || d.displacements.size() > size_t(kDbMaxDisplacements))
      throw std::logic_error("DescriptorPass: displacement table");
    std::vector<Displacement> table(kDbMaxDisplacements, Displacement{0, 0});
    std::copy(d.displacements.begin(), d.displacements.end(), table.begin());
    vk::upload(c, offsets, table.data(), table.size() * sizeof(Displacement));
    vk::upload(c, featureTable, d.features.data(), d.features.size() * sizeof(Feature));
    const auto tileBuffers = vk::named({{kTileBindingBits, &bits}, {kTileBindingTiles, &tileTable},
                                        {kTileBindingCounts, &counts}, {kTileBindingOffsets, &offsets}});
    s2Set = s2.makeSet(tileBuffers);
    chordsSet = chords.makeSet(tileBuffers);
    finalSet = finalize.makeSet(vk::named({{kFinalBindingCounts, &counts}, {kFinalBindingImages, &imageTable},
                                           {kFinalBindingLayout, &featureTable}, {kFinalBindingOut, &out}}));
  }
  static std::vector<VkDescriptorType> tileBindings() {
    return vk::named({{kTileBindingBits, kSB}, {kTileBindingTiles, kSB}, {kTileBindingCounts, kSB},
                      {kTileBindingOffsets, kSB}});
  }
  VkDescriptorSet packSet(const vk::Buffer& field, const vk::Buffer& stats) {
    const auto key = std::make_pair(field.handle(), stats.handle());
    auto it = packSets.find(key);
    if (it != packSets.end()) return it->second;
    VkDescriptorSet s = pack.makeSet(vk::named({{kPackBindingField, &field}, {kPackBindingStats, &stats},
                                                {kPackBindingJobs, &packJobs}, {kPackBindingBits, &bits}}));
    packSets.emplace(key, s);
    return s;
  }

  vk::Context& ctx;
  const DescriptorDesign& design;
  int tileSize, maxImages;
  uint64_t maxBitWords;
  int maxTiles;
  vk::Buffer bits, packJobs, tileTable, counts, offsets, imageTable, featureTable, out;
  vk::ComputePipeline pack, s2, chords, finalize;
  VkDescriptorSet s2Set, chordsSet, finalSet;
  std::map<std::pair<VkBuffer, VkBuffer>, VkDescriptorSet> packSets;
};

DescriptorPass::DescriptorPass(vk::Context& ctx, const DescriptorDesign& design, int tileSize, int maxImages,
                               uint64_t maxBitWords, int maxTiles) {
  if (tileSize < 8 || tileSize * tileSize > 32768) throw std::invalid_argument("DescriptorPass: tile size");
  if (maxImages < 1 || maxTiles < 1) throw std::invalid_argument("DescriptorPass: capacity");
  impl_ = std::make_unique<Impl>(ctx, design, tileSize, maxImages, maxBitWords, maxTiles);
}

DescriptorPass::~DescriptorPass() {
  vk::Context& ctx = impl_->ctx;
  ctx.retire(std::move(impl_));
}

const vk::Buffer& DescriptorPass::out() const { return impl_->out; }
const vk::Buffer& DescriptorPass::bits() const { return impl_->bits; }
int DescriptorPass::descriptorWords() const { return impl_->design.words(); }
int DescriptorPass::outWordsPerImage() const { return impl_->design.words() + 2; }
const DescriptorDesign& DescriptorPass::design() const { return impl_->design; }
int DescriptorPass::tileSize() const { return impl_->tileSize; }

std::vector<BitImage> DescriptorPass::layout(std::span<const std::pair<int, int>> sizes) const {
  if (int(sizes.size()) > impl_->maxImages) throw std::invalid_argument("DescriptorPass: too many images");
  std::vector<BitImage> out;
  uint64_t word = 0;
  for (const auto& [w, h] : sizes) {
    if (w < 1 || h < 1) throw std::invalid_argument("DescriptorPass: empty image");
    BitImage im{w, h, word};
    word += im.words();
    out.push_back(im);
  }
  if (word > impl_->maxBitWords) throw std::invalid_argument("DescriptorPass: images beyond the bit buffer");
  return out;
}

void DescriptorPass::recordPack(VkCommandBuffer cmd, const vk::Buffer& field, const vk::Buffer& stats,
                                std::span<const BitImage> images, std::span<const PackJob> jobs) {
  Impl& m = *impl_;
  if (jobs.empty()) return;
  if (jobs.size() > images.size()) throw std::invalid_argument("DescriptorPass: a pack job without an image");
  std::vector<GpuPackJob> table(jobs.size());
  int wordsPerJob = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const BitImage& im = images[i];
    table[i] = {checked32(jobs[i].fieldOffset, "field offset"), im.width, im.height, jobs[i].statsIndex,
                checked32(im.bitsOffset, "bit offset"), im.stride(), 0, 0};
    wordsPerJob = std::max(wordsPerJob, int(im.words()));
  }
  VkDescriptorSet set = m.packSet(field, stats);
  vk::recordUpdate(cmd, m.packJobs, table.data(), table.size() * sizeof(GpuPackJob));
  const GpuPackPush push{int(jobs.size()), wordsPerJob, 0, 0};
  m.pack.dispatch(cmd, set, &push, vk::groupsFor(checked32(uint64_t(wordsPerJob) * jobs.size(), "pack size"), kDbGroupSize));
  vk::computeBarrier(cmd);
}

void DescriptorPass::recordUpload(VkCommandBuffer cmd, std::span<const BitImage> images,
                                  std::span<const PackedImage> packed) {
  Impl& m = *impl_;
  if (images.size() != packed.size()) throw std::invalid_argument("DescriptorPass: upload sizes");
  for (size_t i = 0; i < images.size(); ++i) {
    if (packed[i].width != images[i].width || packed[i].height != images[i].height)
      throw std::invalid_argument("DescriptorPass: upload image size");
    vk::recordUpdate(cmd, m.bits, packed[i].words.data(), packed[i].words.size() * 4, images[i].bitsOffset * 4);
  }
}

void DescriptorPass::recordDescribe(VkCommandBuffer cmd, std::span<const BitImage> images) {
  Impl& m = *impl_;
  if (images.empty()) return;
  if (int(images.size()) > m.maxImages) throw std::invalid_argument("DescriptorPass: too many images");
  std::vector<GpuTile> tiles;
  std::vector<GpuImage> table;
  const int perImage = outWordsPerImage();
  for (size_t i = 0; i < images.size(); ++i) {
    const BitImage& im = images[i];
    GpuImage g{uint32_t(tiles.size()), 0, 0, uint32_t(i) * uint32_t(perImage)};  // outWord
    uint64_t pixels = 0;
    for (const Tile& t : tilesFor(im.width, im.height, m.tileSize)) {
      tiles.push_back({checked32(im.bitsOffset, "bit offset"), im.stride(), t.x0, t.y0, t.width, t.height,
                       checked32(uint64_t(tiles.size()) * kDbCountWords, "counts"), 0});
      pixels += uint64_t(t.width) * uint64_t(t.height);
    }
    if (pixels > kMaxDescribedPixels)
      throw std::invalid_argument("DescriptorPass: an image of " + std::to_string(im.width) + "x" +
                                  std::to_string(im.height) + " has more tile pixels than 2^23");
    g.tiles = uint32_t(tiles.size()) - g.firstTile;
    g.pixels = uint32_t(pixels);
    table.push_back(g);
  }
  if (int(tiles.size()) > m.maxTiles) throw std::invalid_argument("DescriptorPass: too many tiles");
  vk::recordUpdate(cmd, m.tileTable, tiles.data(), tiles.size() * sizeof(GpuTile));
  vk::recordUpdate(cmd, m.imageTable, table.data(), table.size() * sizeof(GpuImage));
  const int nd = int(m.design.displacements.size());
  const GpuTilePush tp{int(tiles.size()), nd, 0, 0};
  m.s2.dispatch(cmd, m.s2Set, &tp, vk::groupsFor(uint32_t(tiles.size()) * uint32_t(nd), kDbGroupSize));
  vk::computeBarrier(cmd);  // disjoint words of one buffer, but the layer cannot know that
  m.chords.dispatch(cmd, m.chordsSet, &tp, vk::groupsFor(uint32_t(tiles.size()) * kDbChordDirections, kDbGroupSize));
  vk::computeBarrier(cmd);
  const GpuFinalPush fp{int(images.size()), m.design.words(), m.design.bytes(), 0};
  m.finalize.dispatch(cmd, m.finalSet, &fp,
                      vk::groupsFor(uint32_t(images.size()) * uint32_t(m.design.words() + 1), kDbGroupSize));
  vk::computeBarrier(cmd);
}

DescriptorValue DescriptorPass::decode(const DescriptorDesign& design, const uint32_t* words) {
  DescriptorValue v;
  v.bytes.resize(size_t(design.bytes()));
  std::memcpy(v.bytes.data(), words, v.bytes.size());  // little-endian bytes of the words
  v.foreground = words[design.words()];
  v.pixels = words[design.words() + 1];
  return v;
}

std::vector<DescriptorValue> describeOnDevice(vk::Context& ctx, const DescriptorDesign& design, int tileSize,
                                              std::span<const PackedImage> images) {
  if (images.empty()) return {};
  uint64_t words = 0;
  int tiles = 0;
  std::vector<std::pair<int, int>> sizes;
  for (const PackedImage& p : images) {
    words += uint64_t(p.stride) * p.height;
    tiles += int(tilesFor(p.width, p.height, tileSize).size());
    sizes.push_back({p.width, p.height});
  }
  DescriptorPass pass(ctx, design, tileSize, int(images.size()), words, tiles);
  const std::vector<BitImage> layout = pass.layout(sizes);
  const size_t outBytes = images.size() * size_t(pass.outWordsPerImage()) * 4;
  vk::Buffer readback(ctx, outBytes, vk::MemoryUse::Readback);
  ctx.submit([&](vk::Sequence& seq) {
    pass.recordUpload(seq, layout, images);
    pass.recordDescribe(seq, layout);
    vk::recordCopy(seq, pass.out(), readback, outBytes);
    vk::transferBarrier(seq);
  });
  std::vector<DescriptorValue> out;
  const uint32_t* w = static_cast<const uint32_t*>(readback.mapped());
  for (size_t i = 0; i < images.size(); ++i) out.push_back(DescriptorPass::decode(design, w + i * pass.outWordsPerImage()));
  return out;
}

}  // namespace spt::estimator
