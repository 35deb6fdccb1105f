#include "engine/structure/jump_flood_pass.h"

#include <stdexcept>
#include <string>

#include "engine/vk/context.h"

namespace spt::structure {
namespace {
constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
constexpr VkDescriptorType kTexel = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
constexpr VkBufferUsageFlags kTexelUsage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
VkDeviceSize bytesFor(int w, int h) { return VkDeviceSize(w) * VkDeviceSize(h) * 4; }

// Checked before any allocation: the size limits of the word format and of texel buffers.
int checkedWidth(vk::Context& ctx, int width, int height) {
  if (width <= 0 || height <= 0 || width > kJfaMaxSize || height > kJfaMaxSize)
    throw std::invalid_argument("JumpFloodPass: size must be in [1, 16384] on each side");
  const uint64_t texels = uint64_t(width) * uint64_t(height), limit = ctx.limits().maxTexelBufferElements;
  if (texels > limit)
    throw std::invalid_argument("JumpFloodPass: " + std::to_string(width) + "x" + std::to_string(height) +
                                " exceeds the device's maxTexelBufferElements (" + std::to_string(limit) + ")");
  return width;
}
}  // namespace

JumpFloodPass::JumpFloodPass(vk::Context& ctx, const vk::Buffer& binary, int width, int height,
                             const JfaConfig& config)
    : width_(checkedWidth(ctx, width, height)),
      height_(height),
      config_(config),
      steps_(jfaSteps(config)),
      seeds_{vk::Buffer(ctx, bytesFor(width, height), vk::MemoryUse::Device, kTexelUsage),
             vk::Buffer(ctx, bytesFor(width, height), vk::MemoryUse::Device, kTexelUsage)},
      distance_(ctx, bytesFor(width, height)),
      finalSeeds_(int(steps_.size() % 2)),
      init_(ctx, "jfa_init", {kStorage, kStorage}, 8),
      step_(ctx, "jfa_step", {kTexel, kStorage}, 16),
      resolve_(ctx, "jfa_resolve", {kTexel, kStorage}, 12) {
  if (binary.size() < bytesFor(width, height)) throw std::invalid_argument("JumpFloodPass: binary buffer too small");
  for (int s : steps_)
    if (s < 1 || (s & (s - 1)) != 0) throw std::logic_error("JumpFloodPass: steps must be powers of two");
  initSet_ = init_.makeSet({&binary, &seeds_[0]});
  stepSet_[0] = step_.makeSet({&seeds_[0], &seeds_[1]});
  stepSet_[1] = step_.makeSet({&seeds_[1], &seeds_[0]});
  resolveSet_ = resolve_.makeSet({&seeds_[finalSeeds_], &distance_});
}

void JumpFloodPass::record(VkCommandBuffer cmd) const {
  const uint32_t gx = vk::groupsFor(width_, 16), gy = vk::groupsFor(height_, 16);
  struct {
    uint32_t width, height;
    int32_t value, log2Step;
  } push{uint32_t(width_), uint32_t(height_), 0, 0};
  init_.dispatch(cmd, initSet_, &push, gx, gy);
  vk::computeBarrier(cmd);
  int current = 0;
  for (int s : steps_) {
    // One invocation per 2×2 block of pixels spaced s apart (shaders/jfa_step.comp): the blocks
    // of a row start at x0 = 2s·q + r, r < s, so ⌈W / 2s⌉·s of them cover the row.
    push.value = s;
    push.log2Step = 0;
    while ((1 << push.log2Step) < s) ++push.log2Step;
    const uint32_t bx = vk::groupsFor(width_, 2 * s) * uint32_t(s), by = vk::groupsFor(height_, 2 * s) * uint32_t(s);
    step_.dispatch(cmd, stepSet_[current], &push, vk::groupsFor(bx, 8), vk::groupsFor(by, 8));
    vk::computeBarrier(cmd);
    current = 1 - current;
  }
  push.value = config_.clamp;
  resolve_.dispatch(cmd, resolveSet_, &push, gx, gy);
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
