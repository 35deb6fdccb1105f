#include "engine/structure/threshold_pass.h"

#include <stdexcept>

#include "engine/structure/gpu_interface.h"

namespace spt::structure {

ThresholdPass::ThresholdPass(vk::Context& ctx, const vk::Buffer& field, int width, int height)
    : width_(width),
      height_(height),
      binary_(ctx, VkDeviceSize(width) * VkDeviceSize(height) * 4),
      pipeline_(ctx, "threshold",
                vk::named({{gpu::kThresholdBindingField, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kThresholdBindingBinary, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}}),
                sizeof(gpu::ThresholdPush)) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("ThresholdPass: empty size");
  if (field.size() < binary_.size()) throw std::invalid_argument("ThresholdPass: field buffer too small");
  set_ = pipeline_.makeSet(vk::named({{gpu::kThresholdBindingField, &field}, {gpu::kThresholdBindingBinary, &binary_}}));
}

void ThresholdPass::record(VkCommandBuffer cmd, float threshold) const {
  const gpu::ThresholdPush push{uint32_t(width_), uint32_t(height_), threshold};
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(width_, gpu::kStructureGroup), vk::groupsFor(height_, gpu::kStructureGroup));
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
