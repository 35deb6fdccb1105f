#include "engine/structure/threshold_pass.h"

#include <stdexcept>

#include "engine/structure/gpu_interface.h"

namespace spt::structure {

ThresholdPass::ThresholdPass(vk::Context& ctx, const vk::Buffer& field, int width, int height,
                             const vk::Buffer* transition)
    : width_(width),
      height_(height),
      binary_(ctx, VkDeviceSize(width) * VkDeviceSize(height) * 4),
      pipeline_(ctx, "threshold",
                vk::named({{gpu::kThresholdBindingField, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kThresholdBindingBinary, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kThresholdBindingT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}}),
                sizeof(gpu::ThresholdPush)) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("ThresholdPass: empty size");
  if (field.size() < binary_.size()) throw std::invalid_argument("ThresholdPass: field buffer too small");
  if (transition && transition->size() < binary_.size()) throw std::invalid_argument("ThresholdPass: t buffer too small");
  hasT_ = transition != nullptr;
  // Without a transition the field stands in for the t binding (never read: useT = 0).
  set_ = pipeline_.makeSet(vk::named({{gpu::kThresholdBindingField, &field}, {gpu::kThresholdBindingBinary, &binary_},
                                      {gpu::kThresholdBindingT, transition ? transition : &field}}));
}

void ThresholdPass::record(VkCommandBuffer cmd, float threshold) const {
  const gpu::ThresholdPush push{uint32_t(width_), uint32_t(height_), threshold, threshold, 0u, 1.0f, 1.0f, 1.0f, 1.0f};
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(width_, gpu::kStructureGroup), vk::groupsFor(height_, gpu::kStructureGroup));
  vk::computeBarrier(cmd);
}

void ThresholdPass::recordTransition(VkCommandBuffer cmd, const pptbf::BlendSide& a, const pptbf::BlendSide& b) const {
  if (!hasT_) throw std::logic_error("ThresholdPass::recordTransition without a t buffer");
  const gpu::ThresholdPush push{uint32_t(width_), uint32_t(height_), a.threshold, b.threshold, 1u,
                                a.below,          a.above,           b.below,     b.above};
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(width_, gpu::kStructureGroup), vk::groupsFor(height_, gpu::kStructureGroup));
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
