#include "engine/vk/sequence.h"

#include <cstdio>
#include <utility>

#include "engine/vk/check.h"
#include "engine/vk/context.h"

namespace spt::vk {

Sequence::Sequence(Context& ctx) : ctx_(&ctx) {
  const Context::SequenceSlot slot = ctx.acquireSlot(serial_);
  pool_ = slot.pool;
  cmd_ = slot.cmd;
  fence_ = slot.fence;
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  const VkResult r = vkBeginCommandBuffer(cmd_, &bi);
  if (r != VK_SUCCESS) {
    release();
    check(r, "vkBeginCommandBuffer");
  }
}

Sequence::Sequence(Sequence&& o) noexcept
    : ctx_(o.ctx_), serial_(o.serial_), pool_(std::exchange(o.pool_, VK_NULL_HANDLE)),
      cmd_(std::exchange(o.cmd_, VK_NULL_HANDLE)), fence_(std::exchange(o.fence_, VK_NULL_HANDLE)),
      submitted_(o.submitted_), finished_(o.finished_), onEnd_(std::move(o.onEnd_)), kept_(std::move(o.kept_)) {
  o.onEnd_.clear();
  o.finished_ = true;
}

Sequence::~Sequence() {
  if (!pool_) return;  // moved from, or finished and released
  if (submitted_) {
    // A destructor cannot throw: a lost device is reported and the slot is not reused.
    const VkResult r = vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX);
    if (r != VK_SUCCESS) {
      std::fprintf(stderr, "spt: warning: a submission did not finish (%s)\n", resultName(r));
      return;
    }
  } else {
    for (auto& hook : onEnd_) hook(false);
  }
  release();
}

void Sequence::release() {
  if (!pool_) return;
  kept_.clear();
  onEnd_.clear();
  ctx_->releaseSlot(serial_, Context::SequenceSlot{pool_, cmd_, fence_});
  pool_ = VK_NULL_HANDLE;
  cmd_ = VK_NULL_HANDLE;
  fence_ = VK_NULL_HANDLE;
}

void Sequence::onEnd(std::function<void(bool)> hook) {
  if (submitted_) throw std::logic_error("Sequence::onEnd after submit()");
  onEnd_.push_back(std::move(hook));
}

void Sequence::keep(std::shared_ptr<const void> resource) {
  if (finished_) return;
  kept_.push_back(std::move(resource));
}

void Sequence::submit() {
  if (submitted_ || !pool_) throw std::logic_error("Sequence::submit: already submitted");
  check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
  size_t i = 0;
  try {
    for (; i < onEnd_.size(); ++i) onEnd_[i](true);
  } catch (...) {
    for (size_t k = i + 1; k < onEnd_.size(); ++k) onEnd_[k](false);
    onEnd_.clear();
    throw;
  }
  onEnd_.clear();
  ctx_->queueSubmit(serial_, cmd_, fence_);
  submitted_ = true;
}

bool Sequence::poll() {
  if (finished_) return true;
  if (!submitted_) return false;
  const VkResult r = vkGetFenceStatus(ctx_->device(), fence_);
  if (r == VK_NOT_READY) return false;
  check(r, "vkGetFenceStatus");
  finished_ = true;
  release();
  return true;
}

void Sequence::wait() {
  if (finished_) return;
  if (!submitted_) submit();
  check(vkWaitForFences(ctx_->device(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  finished_ = true;
  release();
}

}  // namespace spt::vk
