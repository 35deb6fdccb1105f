#include "engine/structure/guidance_pass.h"

#include <stdexcept>

#include "engine/structure/gpu_interface.h"

namespace spt::structure {

GuidancePass::GuidancePass(vk::Context& ctx, const vk::Buffer& field, const vk::Buffer& ell,
                           const vk::Buffer& distance, int width, int height, const vk::Buffer* transition)
    : width_(width),
      height_(height),
      x1_(width),
      y1_(height),
      guidance_(ctx, VkDeviceSize(width) * VkDeviceSize(height) * sizeof(GuidancePixel)),
      pipeline_(ctx, "guidance",
                vk::named({{gpu::kGuidanceBindingField, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kGuidanceBindingEll, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kGuidanceBindingDistance, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kGuidanceBindingOut, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER},
                           {gpu::kGuidanceBindingT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}}),
                sizeof(gpu::GuidancePush), {transition ? 1u : 0u}) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("GuidancePass: empty size");
  const VkDeviceSize floats = VkDeviceSize(width) * VkDeviceSize(height) * 4;
  if (field.size() < floats || ell.size() < floats || distance.size() < floats)
    throw std::invalid_argument("GuidancePass: input buffer too small");
  set_ = pipeline_.makeSet(vk::named({{gpu::kGuidanceBindingField, &field}, {gpu::kGuidanceBindingEll, &ell},
                                      {gpu::kGuidanceBindingDistance, &distance}, {gpu::kGuidanceBindingOut, &guidance_},
                                      {gpu::kGuidanceBindingT, transition ? transition : &field}}));
  hasT_ = transition != nullptr;
}

void GuidancePass::record(VkCommandBuffer cmd, const GuidanceParams& p, const Band* bandB, const pptbf::BlendSide& sa,
                          const pptbf::BlendSide& sb) const {
  if (p.nLabels < 1) throw std::invalid_argument("GuidancePass: nLabels < 1");
  if (bandB && !hasT_) throw std::logic_error("GuidancePass: a band B without a t buffer");
  const Band b = bandB ? *bandB : p.band;
  const gpu::GuidancePush push{uint32_t(width_), uint32_t(height_), p.nLabels, p.chi,     p.band.lo,
                               p.band.hi,        p.codeRange,        p.codePower, b.lo, b.hi, bandB ? 1u : 0u,
                               sa.threshold,     sa.below,           sa.above,    sb.threshold, sb.below, sb.above,
                               uint32_t(x0_),    uint32_t(y0_),      uint32_t(x1_), uint32_t(y1_)};
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(uint32_t(x1_ - x0_), gpu::kStructureGroup),
                     vk::groupsFor(uint32_t(y1_ - y0_), gpu::kStructureGroup));
  vk::computeBarrier(cmd);
}

void GuidancePass::setRect(int x0, int y0, int x1, int y1) {
  if (x0 < 0 || y0 < 0 || x1 > width_ || y1 > height_ || x0 >= x1 || y0 >= y1)
    throw std::invalid_argument("GuidancePass::setRect: an empty rectangle or one outside the buffers");
  x0_ = x0;
  y0_ = y0;
  x1_ = x1;
  y1_ = y1;
}

}  // namespace spt::structure
