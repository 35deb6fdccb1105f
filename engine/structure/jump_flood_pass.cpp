#include "engine/structure/jump_flood_pass.h"

#include "engine/structure/gpu_interface.h"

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
      init_(ctx, "jfa_init", vk::named({{gpu::kJfaInitBindingBinary, kStorage}, {gpu::kJfaInitBindingWords, kStorage}}),
            sizeof(gpu::JfaInitPush)),
      step_(ctx, "jfa_step", vk::named({{gpu::kJfaStepBindingIn, kTexel}, {gpu::kJfaStepBindingOut, kStorage}}),
            sizeof(gpu::JfaStepPush)),
      resolve_(ctx, "jfa_resolve",
               vk::named({{gpu::kJfaResolveBindingWords, kTexel}, {gpu::kJfaResolveBindingDistance, kStorage}}),
               sizeof(gpu::JfaResolvePush)) {
  if (binary.size() < bytesFor(width, height)) throw std::invalid_argument("JumpFloodPass: binary buffer too small");
  for (int s : steps_)
    if (s < 1 || (s & (s - 1)) != 0) throw std::logic_error("JumpFloodPass: steps must be powers of two");
  initSet_ = init_.makeSet(vk::named({{gpu::kJfaInitBindingBinary, &binary}, {gpu::kJfaInitBindingWords, &seeds_[0]}}));
  for (int k = 0; k < 2; ++k)
    stepSet_[k] = step_.makeSet(
        vk::named({{gpu::kJfaStepBindingIn, &seeds_[k]}, {gpu::kJfaStepBindingOut, &seeds_[1 - k]}}));
  resolveSet_ = resolve_.makeSet(
      vk::named({{gpu::kJfaResolveBindingWords, &seeds_[finalSeeds_]}, {gpu::kJfaResolveBindingDistance, &distance_}}));
}

void JumpFloodPass::record(VkCommandBuffer cmd) const {
  const uint32_t gx = vk::groupsFor(width_, gpu::kStructureGroup), gy = vk::groupsFor(height_, gpu::kStructureGroup);
  const gpu::JfaInitPush init{uint32_t(width_), uint32_t(height_)};
  init_.dispatch(cmd, initSet_, &init, gx, gy);
  vk::computeBarrier(cmd);
  int current = 0;
  for (int s : steps_) {
    // One invocation per 2×2 block of pixels spaced s apart (shaders/jfa_step.comp): the blocks
    // of a row start at x0 = 2s·q + r, r < s, so ⌈W / 2s⌉·s of them cover the row.
    gpu::JfaStepPush push{uint32_t(width_), uint32_t(height_), s, 0};
    while ((1 << push.log2Step) < s) ++push.log2Step;
    const uint32_t bx = vk::groupsFor(width_, 2 * s) * uint32_t(s), by = vk::groupsFor(height_, 2 * s) * uint32_t(s);
    step_.dispatch(cmd, stepSet_[current], &push, vk::groupsFor(bx, gpu::kJfaStepGroup),
                   vk::groupsFor(by, gpu::kJfaStepGroup));
    vk::computeBarrier(cmd);
    current = 1 - current;
  }
  const gpu::JfaResolvePush resolve{uint32_t(width_), uint32_t(height_), config_.clamp};
  resolve_.dispatch(cmd, resolveSet_, &resolve, gx, gy);
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
