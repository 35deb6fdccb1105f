#include "app/viewer/compositor.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "app/viewer/tile_cache.h"
#include "engine/vk/context.h"

namespace spt::viewer {
using namespace gpu;

namespace {
constexpr VkDescriptorType kSB = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr uint32_t kBackground = 0xFF262626u;  // dark grey, the same in RGBA and BGRA
struct ParamsBlock {
  float fieldThreshold[256];
  glm::vec4 fg, bg;
};

const std::vector<VkDescriptorType>& tileBindings() {
  static const std::vector<VkDescriptorType> b =
      vk::named({{kTileBindingField, kSB}, {kTileBindingBinary, kSB}, {kTileBindingDistance, kSB},
                 {kTileBindingGuidance, kSB}, {kTileBindingColour, kSB}, {kTileBindingDisplay, kSB},
                 {kTileBindingParams, kSB}});
  return b;
}

std::unique_ptr<vk::ComputePipeline> makeTilePipeline(vk::Context& ctx, int mode) {
  return std::make_unique<vk::ComputePipeline>(ctx, "view_tile", tileBindings(), uint32_t(sizeof(TilePush)),
                                               std::vector<uint32_t>{uint32_t(mode)});
}
}  // namespace

Compositor::Compositor(vk::Context& ctx)
    : ctx_(ctx),
      tilePipelines_(kViewModeCount),
      resample_(ctx, "view_resample",
                vk::named({{kResampleBindingAtlas, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER},
                           {kResampleBindingDraws, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER},
                           {kResampleBindingGroups, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER},
                           {kResampleBindingView, kSB}}),
                uint32_t(sizeof(ResamplePush))),
      params_(ctx, sizeof(ParamsBlock)),
      dummy_(ctx, 256) {
  tilePipelines_[kViewModeBinary] = makeTilePipeline(ctx, kViewModeBinary);
  resample_.setTexelFormat(kResampleBindingDraws, VK_FORMAT_R32G32B32A32_UINT);
}

Compositor::~Compositor() {
  ctx_.retire(std::move(view_));
  ctx_.retire(std::move(scratch_));
  ctx_.retire(std::move(readback_));
  ctx_.retire(std::move(params_));
  ctx_.retire(std::move(dummy_));
  ctx_.retire(std::move(atlas_));
  ctx_.retire(std::move(draws_));
  ctx_.retire(std::move(groups_));
}

vk::ComputePipeline& Compositor::tilePipeline(int mode) {
  auto& p = tilePipelines_.at(size_t(mode));
  if (!p) p = makeTilePipeline(ctx_, mode);
  return *p;
}

bool Compositor::canKeep(int width, int height, bool bgra, const ViewParams& params) const {
  const size_t bytes = size_t(width) * size_t(height) * 4;
  return view_.valid() && view_.size() >= bytes && width == width_ && height == height_ && bgra == bgra_ &&
         haveParams_ && params == lastParams_;
}

void Compositor::begin(VkCommandBuffer cmd, int width, int height, bool bgra, const ViewParams& params, bool clear,
                       bool viewShot) {
  const size_t bytes = size_t(width) * size_t(height) * 4;
  if (!view_.valid() || view_.size() < bytes) {
    // Grown to 1.25× the need, so that dragging the window's edge does not regrow every frame;
    // every slot then gets new sets (sets in flight are never rewritten).
    if (view_.valid()) ctx_.retire(std::move(view_));
    view_ = vk::Buffer(ctx_, bytes + bytes / 4);
    ++viewGeneration_;
  }
  width_ = width;
  height_ = height;
  bgra_ = bgra;
  conversions_ = copies_ = resamples_ = 0;
  batch_.clear();
  atlasUsed_ = drawsUsed_ = groupsUsed_ = 0;  // the last frame's sequence has finished
  fineLayer_ = false;
  viewShot_ = viewShot;
  direct_.clear();
  // Earlier frames' reads and the tiles' passes and copies first.
  vk::transferBarrier(cmd);
  vk::computeBarrier(cmd);
  vk::beforeTransferWrite(cmd);
  if (!haveParams_ || !(params == lastParams_)) {
    ParamsBlock block{};
    std::memcpy(block.fieldThreshold, params.fieldThreshold.data(), sizeof block.fieldThreshold);
    block.fg = params.previewForeground;
    block.bg = params.previewBackground;
    vk::recordUpdate(cmd, params_, &block, sizeof block);
    lastParams_ = params;
    haveParams_ = true;
    ++paramsGeneration_;  // every display depends on them (field bytes, preview colours)
  }
  if (clear) vkCmdFillBuffer(cmd, view_.handle(), 0, bytes, kBackground);
}

void Compositor::scroll(VkCommandBuffer cmd, int kx, int ky) {
  const size_t bytes = size_t(width_) * size_t(height_) * 4;
  if (!scratch_.valid() || scratch_.size() < bytes) {
    if (scratch_.valid()) ctx_.retire(std::move(scratch_));
    scratch_ = vk::Buffer(ctx_, view_.size());
  }
  vkCmdFillBuffer(cmd, scratch_.handle(), 0, bytes, kBackground);
  vk::transferBarrier(cmd);
  regions_.clear();
  const int x0 = std::max(0, -kx), x1 = std::min(width_, width_ - kx);
  for (int y = std::max(0, ky); y < std::min(height_, height_ + ky) && x1 > x0; ++y)
    regions_.push_back({VkDeviceSize((size_t(y - ky) * width_ + size_t(x0 + kx)) * 4),
                        VkDeviceSize((size_t(y) * width_ + size_t(x0)) * 4), VkDeviceSize(x1 - x0) * 4});
  if (!regions_.empty()) vkCmdCopyBuffer(cmd, view_.handle(), scratch_.handle(), uint32_t(regions_.size()), regions_.data());
  vk::transferBarrier(cmd);
  vk::recordCopy(cmd, scratch_, view_, bytes);
  vk::transferBarrier(cmd);
}

void Compositor::makeSets(Slot& slot) {
  if (slot.tileSet && slot.setsGeneration == viewGeneration_) return;
  auto orDummy = [&](const vk::Buffer& b) -> const vk::Buffer* { return b.valid() ? &b : &dummy_; };
  const vk::Buffer* binary = &dummy_;
  const vk::Buffer* distance = &dummy_;
  const vk::Buffer* guidance = &dummy_;
  if (slot.threshold) binary = &slot.threshold->binary();
  if (slot.structure) {
    binary = &slot.structure->thresholdPass().binary();
    distance = &slot.structure->jumpFloodPass().distance();
    guidance = &slot.structure->guidancePass().guidance();
  }
  if (!slot.tileSet)
    slot.tileSet = tilePipeline(kViewModeBinary)
                       .makeSet(vk::named({{kTileBindingField, orDummy(slot.field)},
                                           {kTileBindingBinary, binary},
                                           {kTileBindingDistance, distance},
                                           {kTileBindingGuidance, guidance},
                                           {kTileBindingColour, orDummy(slot.colour)},
                                           {kTileBindingDisplay, &slot.display},
                                           {kTileBindingParams, &params_}}));
  slot.setsGeneration = viewGeneration_;
}

bool Compositor::prepare(VkCommandBuffer cmd, const TileDraw& d) {
  Slot& s = *d.slot;
  makeSets(s);
  // Only the field and texture-preview modes read the params (the field bytes' thresholds, the
  // preview colours): a new parameter file resets the thresholds, which remade every binary
  // display (18 ms at 1280×720) for nothing right after each edit.
  const bool readsParams = d.mode == kViewModeField || d.mode == kViewModeTexturePreview;
  if (s.displayMode == d.mode && s.displayContent == d.contentVersion &&
      (!readsParams || s.displayParams == paramsGeneration_) && s.displayBgra == bgra_ && s.displayLabels == d.nLabels)
    return false;
  TilePush push{s.size, s.pitch, s.pad, d.nLabels, bgra_ ? 1 : 0};
  tilePipeline(d.mode).dispatch(cmd, s.tileSet, &push, vk::groupsFor(uint32_t(s.size), kViewGroupX),
                                vk::groupsFor(uint32_t(s.size), kViewGroupY));
  s.displayMode = d.mode;
  s.displayContent = d.contentVersion;
  s.displayParams = paramsGeneration_;
  s.displayBgra = bgra_;
  s.displayLabels = d.nLabels;
  ++conversions_;
  return true;
}

void Compositor::displaysReady(VkCommandBuffer cmd) {
  // The conversions (compute writes) and the clear (transfer) → the copies and resamples.
  vk::computeBarrier(cmd);
  vk::transferBarrier(cmd);
}

void Compositor::layerBarrier(VkCommandBuffer cmd) {
  flushResamples(cmd);
  vk::computeBarrier(cmd);
  vk::transferBarrier(cmd);
  fineLayer_ = true;
}

void Compositor::draw(VkCommandBuffer cmd, const ViewCamera& cam, const TileDraw& d, bool redraw) {
  glm::ivec4 r = d.clip;
  r.x = std::max(r.x, 0);
  r.y = std::max(r.y, 0);
  r.z = std::min(r.z, width_);
  r.w = std::min(r.w, height_);
  if (r.z <= r.x || r.w <= r.y) return;
  const double ax = (cam.ox - d.wx) / d.scale, ay = (cam.oy - d.wy) / d.scale;
  const bool oneToOne = cam.scale == d.scale && ax == std::floor(ax) && ay == std::floor(ay) &&
                        std::abs(ax) < 1e9 && std::abs(ay) < 1e9;
  if (oneToOne) {
    // Screen x shows tile column i = ax + x; screen row y shows tile row j = ay + H − 1 − y, which
    // is display row size − 1 − j.
    const int64_t iax = int64_t(ax), iay = int64_t(ay);
    const int x0 = int(std::max<int64_t>(r.x, -iax)), x1 = int(std::min<int64_t>(r.z, d.size - iax));
    if (x1 <= x0) return;
    if (fineLayer_) {
      // Display row size − 1 − j = (size − iay − H) + y: the rows run down the screen with y.
      const int64_t rowOfY0 = int64_t(d.size) - iay - height_;
      const int y0 = int(std::max<int64_t>(r.y, -rowOfY0)), y1 = int(std::min<int64_t>(r.w, d.size - rowOfY0));
      if (y1 <= y0) return;
      VkBufferImageCopy c{};
      c.bufferOffset = VkDeviceSize(((rowOfY0 + y0) * d.size + (x0 + iax)) * 4);
      c.bufferRowLength = uint32_t(d.size);
      c.bufferImageHeight = uint32_t(d.size);
      c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      c.imageOffset = {x0, y0, 0};
      c.imageExtent = {uint32_t(x1 - x0), uint32_t(y1 - y0), 1};
      direct_.emplace_back(d.slot->display.handle(), c);
      ++copies_;
      if (!viewShot_) return;
    } else if (!redraw) {
      return;
    }
    regions_.clear();
    for (int y = r.y; y < r.w; ++y) {
      const int64_t j = iay + (height_ - 1 - y);
      if (j < 0 || j >= d.size) continue;
      const int64_t row = d.size - 1 - j;
      VkBufferCopy c{};
      c.srcOffset = VkDeviceSize((row * d.size + (x0 + iax)) * 4);
      c.dstOffset = VkDeviceSize((int64_t(y) * width_ + x0) * 4);
      c.size = VkDeviceSize(x1 - x0) * 4;
      regions_.push_back(c);
    }
    if (regions_.empty()) return;
    vkCmdCopyBuffer(cmd, d.slot->display.handle(), view_.handle(), uint32_t(regions_.size()), regions_.data());
    if (!fineLayer_) ++copies_;
    return;
  }
  if (!redraw) return;
  batch_.push_back({&d.slot->display, d.size, r, float(ax), float(ay), float(cam.scale / d.scale)});
}

void Compositor::flushResamples(VkCommandBuffer cmd) {
  if (batch_.empty()) return;
  // Each display once in the atlas, after what this frame's earlier batch put there.
  std::vector<std::pair<const vk::Buffer*, size_t>>& placed = placed_;  // display, word offset
  size_t atlasEnd = atlasUsed_;
  std::vector<size_t>& offsetOf = offsetOf_;
  std::vector<bool>& copies = firstUse_;  // the first draw of its display copies it
  placed.clear();
  offsetOf.assign(batch_.size(), 0);
  copies.assign(batch_.size(), false);
  for (size_t k = 0; k < batch_.size(); ++k) {
    const BatchDraw& b = batch_[k];
    auto it = std::find_if(placed.begin(), placed.end(), [&](const auto& p) { return p.first == b.display; });
    if (it == placed.end()) {
      placed.push_back({b.display, atlasEnd});
      it = placed.end() - 1;
      atlasEnd += size_t(b.size) * size_t(b.size);
      copies[k] = true;
    }
    offsetOf[k] = it->second;
  }
  drawWords_.clear();
  groupWords_.clear();
  for (size_t k = 0; k < batch_.size(); ++k) {
    const BatchDraw& b = batch_[k];
    const uint32_t gw = vk::groupsFor(uint32_t(b.rect.z - b.rect.x), kViewGroupX);
    const uint32_t gh = vk::groupsFor(uint32_t(b.rect.w - b.rect.y), kViewGroupY);
    const uint32_t first = uint32_t(groupsUsed_ + groupWords_.size());
    auto bits = [](float f) {
      uint32_t u;
      std::memcpy(&u, &f, 4);
      return u;
    };
    const uint32_t words[kResampleDrawTexels * 4] = {
        uint32_t(b.rect.x), uint32_t(b.rect.y), uint32_t(b.rect.z), uint32_t(b.rect.w),
        bits(b.ax),         bits(b.ay),         bits(b.b),          uint32_t(b.size),
        uint32_t(offsetOf[k]), first,           gw,                 0u};
    drawWords_.insert(drawWords_.end(), std::begin(words), std::end(words));
    groupWords_.insert(groupWords_.end(), size_t(gw) * gh, uint32_t(drawsUsed_ + k));
  }
  // Grown with room to spare; a buffer this frame's earlier batch reads is retired, not reused
  // (the offsets go on, so nothing is overwritten either way).
  bool grown = false;
  auto ensure = [&](vk::Buffer& buf, size_t bytes) {
    if (buf.valid() && buf.size() >= bytes) return;
    if (buf.valid()) ctx_.retire(std::move(buf));
    buf = vk::Buffer(ctx_, bytes + bytes / 2 + 4096, vk::MemoryUse::Device, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT);
    grown = true;
  };
  ensure(atlas_, atlasEnd * 4);
  ensure(draws_, (drawsUsed_ + batch_.size()) * kResampleDrawTexels * 16);
  ensure(groups_, (groupsUsed_ + groupWords_.size()) * 4);
  if (grown || !batchSet_ || batchSetView_ != viewGeneration_) {
    batchSet_ = resample_.makeSet(vk::named({{kResampleBindingAtlas, &atlas_},
                                             {kResampleBindingDraws, &draws_},
                                             {kResampleBindingGroups, &groups_},
                                             {kResampleBindingView, &view_}}));
    batchSetView_ = viewGeneration_;
  }
  for (size_t k = 0; k < batch_.size(); ++k)
    if (copies[k])
      vk::recordCopy(cmd, *batch_[k].display, atlas_, size_t(batch_[k].size) * size_t(batch_[k].size) * 4, 0,
                     offsetOf[k] * 4);
  vk::recordUpdate(cmd, draws_, drawWords_.data(), drawWords_.size() * 4, drawsUsed_ * kResampleDrawTexels * 16);
  vk::recordUpdate(cmd, groups_, groupWords_.data(), groupWords_.size() * 4, groupsUsed_ * 4);  // ends with a barrier
  const uint32_t total = uint32_t(groupWords_.size()), maxGroups = 65535;
  for (uint32_t g0 = 0; g0 < total; g0 += maxGroups) {
    const ResamplePush push{width_, height_, int(groupsUsed_ + g0), int(std::min(maxGroups, total - g0))};
    resample_.dispatch(cmd, batchSet_, &push, std::min(maxGroups, total - g0));
  }
  resamples_ += int(batch_.size());
  atlasUsed_ = atlasEnd;
  drawsUsed_ += batch_.size();
  groupsUsed_ += groupWords_.size();
  batch_.clear();
}

void Compositor::copyToImage(VkCommandBuffer cmd, VkImage image) {
  flushResamples(cmd);
  vk::computeBarrier(cmd);  // the resamples → the copy
  vk::transferBarrier(cmd);
  VkImageMemoryBarrier toDst{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  toDst.srcAccessMask = 0;
  toDst.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  toDst.oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  toDst.newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  toDst.srcQueueFamilyIndex = toDst.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  toDst.image = image;
  toDst.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &toDst);
  VkBufferImageCopy region{};
  region.bufferRowLength = uint32_t(width_);
  region.bufferImageHeight = uint32_t(height_);
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {uint32_t(width_), uint32_t(height_), 1};
  vkCmdCopyBufferToImage(cmd, view_.handle(), image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  if (direct_.empty()) return;
  VkImageMemoryBarrier waw = toDst;  // the view's copy, then the fine tiles over it
  waw.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  waw.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr, 0, nullptr,
                       1, &waw);
  for (const auto& [buffer, c] : direct_)
    vkCmdCopyBufferToImage(cmd, buffer, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &c);
}

void Compositor::copyToReadback(VkCommandBuffer cmd) {
  const size_t bytes = size_t(width_) * size_t(height_) * 4;
  if (!readback_.valid() || readback_.size() < bytes) {
    if (readback_.valid()) ctx_.retire(std::move(readback_));
    readback_ = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  }
  flushResamples(cmd);
  vk::computeBarrier(cmd);
  vk::transferBarrier(cmd);
  vk::recordCopy(cmd, view_, readback_, bytes);
  vk::transferBarrier(cmd);
  readWidth_ = width_;
  readHeight_ = height_;
  readBgra_ = bgra_;
}

void Compositor::copyImageToReadback(VkCommandBuffer cmd, VkImage image) {
  const size_t bytes = size_t(width_) * size_t(height_) * 4;
  if (!readback_.valid() || readback_.size() < bytes) {
    if (readback_.valid()) ctx_.retire(std::move(readback_));
    readback_ = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  }
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.oldLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  b.newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, nullptr,
                       0, nullptr, 1, &b);
  VkBufferImageCopy region{};
  region.bufferRowLength = uint32_t(width_);
  region.bufferImageHeight = uint32_t(height_);
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {uint32_t(width_), uint32_t(height_), 1};
  vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1, &region);
  b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  b.dstAccessMask = 0;
  b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  b.newLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
  vk::transferBarrier(cmd);  // → host reads
  readWidth_ = width_;
  readHeight_ = height_;
  readBgra_ = bgra_;
}

std::vector<uint8_t> Compositor::readbackRgb() const {
  std::vector<uint8_t> rgb(size_t(readWidth_) * size_t(readHeight_) * 3);
  const auto* src = static_cast<const uint8_t*>(readback_.mapped());
  for (size_t k = 0; k < size_t(readWidth_) * size_t(readHeight_); ++k) {
    const uint8_t* p = src + 4 * k;
    rgb[3 * k + 0] = readBgra_ ? p[2] : p[0];
    rgb[3 * k + 1] = p[1];
    rgb[3 * k + 2] = readBgra_ ? p[0] : p[2];
  }
  return rgb;
}

}  // namespace spt::viewer
