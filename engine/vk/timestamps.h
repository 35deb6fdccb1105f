#pragma once
// Timestamps: a query pool of GPU timestamps, for device times in benchmarks.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

namespace spt::vk {

class Context;

class Timestamps {
 public:
  Timestamps(Context& ctx, uint32_t count);
  ~Timestamps();
  Timestamps(const Timestamps&) = delete;
  Timestamps& operator=(const Timestamps&) = delete;

  void reset(VkCommandBuffer cmd);               // before the first write in a submission
  void write(VkCommandBuffer cmd, uint32_t index);  // after all previous commands complete
  // Milliseconds between timestamps a and b of the last finished submission.
  double elapsedMs(uint32_t a, uint32_t b) const;
  bool supported() const { return pool_ != VK_NULL_HANDLE; }

 private:
  VkDevice device_;
  VkQueryPool pool_ = VK_NULL_HANDLE;
  uint32_t count_;
  double periodNs_;
  uint64_t mask_;
};

}  // namespace spt::vk
