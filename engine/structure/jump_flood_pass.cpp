#include "engine/structure/jump_flood_pass.h"

#include <stdexcept>

namespace spt::structure {
namespace {
constexpr VkDescriptorType kStorage = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
VkDeviceSize bytesFor(int w, int h) { return VkDeviceSize(w) * VkDeviceSize(h) * 4; }
}  // namespace

JumpFloodPass::JumpFloodPass(vk::Context& ctx, const vk::Buffer& binary, int width, int height,
                             const JfaConfig& config)
    : width_(width),
      height_(height),
      config_(config),
      steps_(jfaSteps(config)),
      seeds_{vk::Buffer(ctx, bytesFor(width, height)), vk::Buffer(ctx, bytesFor(width, height))},
      distance_(ctx, bytesFor(width, height)),
      finalSeeds_(int(steps_.size() % 2)),
      init_(ctx, "jfa_init", {kStorage}, 8),
      step_(ctx, "jfa_step", {kStorage, kStorage, kStorage}, 12),
      resolve_(ctx, "jfa_resolve", {kStorage, kStorage, kStorage}, 12) {
  if (width <= 0 || height <= 0 || width > kJfaMaxSize || height > kJfaMaxSize)
    throw std::invalid_argument("JumpFloodPass: size must be in [1, 32768] on each side");
  if (binary.size() < bytesFor(width, height)) throw std::invalid_argument("JumpFloodPass: binary buffer too small");
  initSet_ = init_.makeSet({&seeds_[0]});
  stepSet_[0] = step_.makeSet({&binary, &seeds_[0], &seeds_[1]});
  stepSet_[1] = step_.makeSet({&binary, &seeds_[1], &seeds_[0]});
  resolveSet_ = resolve_.makeSet({&binary, &seeds_[finalSeeds_], &distance_});
}

void JumpFloodPass::record(VkCommandBuffer cmd) const {
  const uint32_t gx = vk::groupsFor(width_, 16), gy = vk::groupsFor(height_, 16);
  struct {
    uint32_t width, height;
    int32_t value;
  } push{uint32_t(width_), uint32_t(height_), 0};
  init_.dispatch(cmd, initSet_, &push, gx, gy);
  vk::computeBarrier(cmd);
  int current = 0;
  for (int s : steps_) {
    push.value = s;
    step_.dispatch(cmd, stepSet_[current], &push, gx, gy);
    vk::computeBarrier(cmd);
    current = 1 - current;
  }
  push.value = config_.clamp;
  resolve_.dispatch(cmd, resolveSet_, &push, gx, gy);
  vk::computeBarrier(cmd);
}

}  // namespace spt::structure
