#include "engine/structure/threshold_pass.h"

#include <stdexcept>

namespace spt::structure {

ThresholdPass::ThresholdPass(vk::Context& ctx, const vk::Buffer& field, int width, int height)
    : width_(width),
      height_(height),
      binary_(ctx, VkDeviceSize(width) * VkDeviceSize(height) * 4),
      pipeline_(ctx, "threshold", {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, 12) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("ThresholdPass: empty size");
  if (field.size() < binary_.size()) throw std::invalid_argument("ThresholdPass: field buffer too small");
  set_ = pipeline_.makeSet({&field, &binary_});
}

void ThresholdPass::record(VkCommandBuffer cmd, float threshold) const {
  struct {
    uint32_t width, height;
    float threshold;
  } push{uint32_t(width_), uint32_t(height_), threshold};
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(width_, 16), vk::groupsFor(height_, 16));
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
