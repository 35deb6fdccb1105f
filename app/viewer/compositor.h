#pragma once
// Compositor: draws the view — tiles of the cache, coarser tiles magnified as previews — into a
// buffer of packed 8-bit pixels with shaders/view_tile.comp (one dispatch per tile rectangle),
// then copies it into the swapchain image (Dear ImGui draws on top) and, for screenshots, into a
// host-visible buffer: a screenshot is the view alone, exactly as shown.
#include <glm/vec4.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::viewer {

struct Slot;

namespace gpu {
using ivec4 = glm::ivec4;
#include "shaders/include/view_interface.h"
struct ViewPush {
  VIEW_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(ViewPush) == 16 + 12 * 4);
}  // namespace gpu

// The display constants every draw reads (binding kViewBindingParams).
struct ViewParams {
  std::array<float, 256> fieldThreshold{};  // see view_interface.h
  glm::vec4 previewForeground{0.8f, 0.8f, 0.8f, 1.0f};
  glm::vec4 previewBackground{0.2f, 0.2f, 0.2f, 1.0f};
  bool operator==(const ViewParams&) const = default;
};

class Compositor {
 public:
  explicit Compositor(vk::Context& ctx);
  ~Compositor();

  // Starts a frame of width × height: makes sure the view buffer is large enough, records the
  // params if they changed and clears the view to the background colour.
  void begin(VkCommandBuffer cmd, int width, int height, bool bgra, const ViewParams& params);
  // The slot's descriptor set (made when the slot or the view buffer is new).
  VkDescriptorSet setFor(Slot& slot);
  void draw(VkCommandBuffer cmd, VkDescriptorSet set, gpu::ViewPush push);
  // After the draws: the view into `image` (left in TRANSFER_DST_OPTIMAL for the render pass).
  void copyToImage(VkCommandBuffer cmd, VkImage image);
  // After the draws: the view into the readback buffer (readback() once the sequence finished).
  void copyToReadback(VkCommandBuffer cmd);
  // RGB8, top row first, of the last copyToReadback.
  std::vector<uint8_t> readbackRgb() const;
  int width() const { return width_; }
  int height() const { return height_; }
  int draws() const { return draws_; }

 private:
  vk::Context& ctx_;
  vk::ComputePipeline pipeline_;
  vk::Buffer view_, readback_, params_, dummy_;
  uint64_t viewGeneration_ = 1;
  int width_ = 0, height_ = 0, readWidth_ = 0, readHeight_ = 0;
  bool bgra_ = false, readBgra_ = false, haveParams_ = false;
  ViewParams lastParams_{};
  int draws_ = 0;
};

}  // namespace spt::viewer
