#pragma once
// Swapchain: the window's presentable images on the engine's device and queue, the render pass
// Dear ImGui draws in (it loads what the view copy put there), and one framebuffer per image.
// The frame loop waits on the host for each frame's sequence (vk::Sequence has no semaphores),
// so acquire signals a fence and present waits for nothing: with one queue the frame's commands
// have finished when present is called. Recreated on resize / out of date (the render pass, and
// so ImGui's pipeline, stay: the format does not change).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

namespace spt::vk {
class Context;
}

namespace spt::viewer {

class Swapchain {
 public:
  // Throws when the surface offers no 8-bit UNORM/SRGB BGRA/RGBA format or no transfer-dst usage.
  Swapchain(vk::Context& ctx, int width, int height, bool vsync);
  ~Swapchain();
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  // Rebuilds for a new framebuffer size (waits for the device to be idle).
  void recreate(int width, int height);
  // The next image (waits for it on the host); false when the swapchain must be recreated.
  bool acquire(uint32_t& index);
  // Presents image `index` (its commands have finished); false when it must be recreated.
  bool present(uint32_t index);

  VkRenderPass renderPass() const { return renderPass_; }
  VkFramebuffer framebuffer(uint32_t i) const { return framebuffers_[i]; }
  VkImage image(uint32_t i) const { return images_[i]; }
  uint32_t imageCount() const { return uint32_t(images_.size()); }
  uint32_t minImageCount() const { return minImages_; }
  VkExtent2D extent() const { return extent_; }
  VkFormat format() const { return format_; }
  // The byte order of the images: B, G, R, A in memory.
  bool isBgra() const;
  // The images can be copied out (window screenshots).
  bool canRead() const { return canRead_; }

 private:
  void create(int width, int height);
  void destroyImages();
  vk::Context& ctx_;
  bool vsync_;
  VkFormat format_ = VK_FORMAT_UNDEFINED;
  VkColorSpaceKHR colorSpace_ = VK_COLOR_SPACE_SRGB_NONLINEAR_KHR;
  VkRenderPass renderPass_ = VK_NULL_HANDLE;
  VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
  VkFence acquireFence_ = VK_NULL_HANDLE;
  std::vector<VkImage> images_;
  std::vector<VkImageView> views_;
  std::vector<VkFramebuffer> framebuffers_;
  VkExtent2D extent_{0, 0};
  uint32_t minImages_ = 2;
  bool canRead_ = false;
};

}  // namespace spt::viewer
