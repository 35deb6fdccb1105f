#include "engine/vk/timestamps.h"

#include "engine/vk/check.h"
#include "engine/vk/context.h"

namespace spt::vk {

Timestamps::Timestamps(Context& ctx, uint32_t count)
    : device_(ctx.device()), count_(count), periodNs_(ctx.timestampPeriodNs()), mask_(~0ull) {
  if (!ctx.hasTimestamps()) return;
  VkQueryPoolCreateInfo ci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
  ci.queryCount = count;
  check(vkCreateQueryPool(device_, &ci, nullptr, &pool_), "vkCreateQueryPool");
}

Timestamps::~Timestamps() {
  if (pool_) vkDestroyQueryPool(device_, pool_, nullptr);
}

void Timestamps::reset(VkCommandBuffer cmd) {
  if (pool_) vkCmdResetQueryPool(cmd, pool_, 0, count_);
}

void Timestamps::write(VkCommandBuffer cmd, uint32_t index) {
  if (pool_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool_, index);
}

double Timestamps::elapsedMs(uint32_t a, uint32_t b) const {
  if (!pool_) return 0.0;
  std::vector<uint64_t> t(count_);
  check(vkGetQueryPoolResults(device_, pool_, 0, count_, t.size() * sizeof(uint64_t), t.data(),
                              sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
        "vkGetQueryPoolResults");
  return double(t[b] - t[a]) * periodNs_ * 1e-6;
}

}  // namespace spt::vk
