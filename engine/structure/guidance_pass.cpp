#include "engine/structure/guidance_pass.h"

#include <stdexcept>

namespace spt::structure {

GuidancePass::GuidancePass(vk::Context& ctx, const vk::Buffer& field, const vk::Buffer& ell,
                           const vk::Buffer& distance, int width, int height)
    : width_(width),
      height_(height),
      guidance_(ctx, VkDeviceSize(width) * VkDeviceSize(height) * sizeof(GuidancePixel)),
      pipeline_(ctx, "guidance", std::vector<VkDescriptorType>(4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER), 32) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("GuidancePass: empty size");
  const VkDeviceSize floats = VkDeviceSize(width) * VkDeviceSize(height) * 4;
  if (field.size() < floats || ell.size() < floats || distance.size() < floats)
    throw std::invalid_argument("GuidancePass: input buffer too small");
  set_ = pipeline_.makeSet({&field, &ell, &distance, &guidance_});
}

void GuidancePass::record(VkCommandBuffer cmd, const GuidanceParams& p) const {
  if (p.nLabels < 1) throw std::invalid_argument("GuidancePass: nLabels < 1");
  struct {
    uint32_t width, height;
    int32_t nLabels;
    float chi, bandLo, bandHi, codeRange, codePower;
  } push{uint32_t(width_), uint32_t(height_), p.nLabels, p.chi, p.band.lo, p.band.hi, p.codeRange, p.codePower};
  static_assert(sizeof(push) == 32);
  pipeline_.dispatch(cmd, set_, &push, vk::groupsFor(width_, 16), vk::groupsFor(height_, 16));
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
