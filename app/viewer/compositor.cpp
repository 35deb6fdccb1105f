#include "app/viewer/compositor.h"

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
}  // namespace

Compositor::Compositor(vk::Context& ctx)
    : ctx_(ctx),
      pipeline_(ctx, "view_tile",
                vk::named({{kViewBindingField, kSB}, {kViewBindingBinary, kSB}, {kViewBindingDistance, kSB},
                           {kViewBindingGuidance, kSB}, {kViewBindingColour, kSB}, {kViewBindingOut, kSB},
                           {kViewBindingParams, kSB}}),
                uint32_t(sizeof(ViewPush))),
      params_(ctx, sizeof(ParamsBlock)),
      dummy_(ctx, 256) {}

Compositor::~Compositor() {
  ctx_.retire(std::move(view_));
  ctx_.retire(std::move(readback_));
  ctx_.retire(std::move(params_));
  ctx_.retire(std::move(dummy_));
}

void Compositor::begin(VkCommandBuffer cmd, int width, int height, bool bgra, const ViewParams& params) {
  const size_t bytes = size_t(width) * size_t(height) * 4;
  if (!view_.valid() || view_.size() < bytes) {
    // Grown (to 1.25× the need, so that dragging the window's edge does not regrow every frame);
    // every slot then gets a new set (sets in flight are never rewritten).
    if (view_.valid()) ctx_.retire(std::move(view_));
    view_ = vk::Buffer(ctx_, bytes + bytes / 4);
    ++viewGeneration_;
  }
  width_ = width;
  height_ = height;
  bgra_ = bgra;
  draws_ = 0;
  // Earlier frames' draws and the tiles' passes and copies first.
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
  }
  vkCmdFillBuffer(cmd, view_.handle(), 0, bytes, kBackground);
  vk::transferBarrier(cmd);
}

VkDescriptorSet Compositor::setFor(Slot& slot) {
  if (slot.viewSet && slot.viewSetGeneration == viewGeneration_) return slot.viewSet;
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
  slot.viewSet = pipeline_.makeSet(vk::named({{kViewBindingField, orDummy(slot.field)},
                                              {kViewBindingBinary, binary},
                                              {kViewBindingDistance, distance},
                                              {kViewBindingGuidance, guidance},
                                              {kViewBindingColour, orDummy(slot.colour)},
                                              {kViewBindingOut, &view_},
                                              {kViewBindingParams, &params_}}));
  slot.viewSetGeneration = viewGeneration_;
  return slot.viewSet;
}

void Compositor::draw(VkCommandBuffer cmd, VkDescriptorSet set, ViewPush push) {
  push.rect.x = std::max(push.rect.x, 0);
  push.rect.y = std::max(push.rect.y, 0);
  push.rect.z = std::min(push.rect.z, width_);
  push.rect.w = std::min(push.rect.w, height_);
  if (push.rect.z <= push.rect.x || push.rect.w <= push.rect.y) return;
  push.viewWidth = width_;
  push.viewHeight = height_;
  push.swapRB = bgra_ ? 1 : 0;
  pipeline_.dispatch(cmd, set, &push, vk::groupsFor(uint32_t(push.rect.z - push.rect.x), kViewGroupSize),
                     vk::groupsFor(uint32_t(push.rect.w - push.rect.y), kViewGroupSize));
  ++draws_;
  // Draws of one frame never overlap in what they write (each writes its tile's pixels only, and
  // previews only where no finer tile is drawn), so they need no barrier between them.
}

void Compositor::copyToImage(VkCommandBuffer cmd, VkImage image) {
  vk::computeBarrier(cmd);  // the draws → the copy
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
}

void Compositor::copyToReadback(VkCommandBuffer cmd) {
  const size_t bytes = size_t(width_) * size_t(height_) * 4;
  if (!readback_.valid() || readback_.size() < bytes) {
    if (readback_.valid()) ctx_.retire(std::move(readback_));
    readback_ = vk::Buffer(ctx_, bytes, vk::MemoryUse::Readback);
  }
  vk::computeBarrier(cmd);
  vk::recordCopy(cmd, view_, readback_, bytes);
  vk::transferBarrier(cmd);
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
