#pragma once
// Buffer: a VkBuffer with its own memory (RAII, move-only). Device buffers live in DEVICE_LOCAL
// memory and are never mapped; Upload/Readback buffers are host-visible, coherent and
// persistently mapped. A buffer that recorded commands may still use is replaced, not freed:
// Context::retire(std::move(buffer)).
#include <vector>
#include <vulkan/vulkan.h>

#include <cstddef>
#include <span>

namespace spt::vk {

class Context;

enum class MemoryUse { Device, Upload, Readback };

class Buffer {
 public:
  Buffer() = default;
  Buffer(Context& ctx, VkDeviceSize bytes, MemoryUse use = MemoryUse::Device,
         VkBufferUsageFlags extraUsage = 0);
  ~Buffer();
  Buffer(Buffer&& o) noexcept;
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  MemoryUse use() const { return use_; }
  bool valid() const { return buffer_ != VK_NULL_HANDLE; }
  // Non-null exactly for Upload/Readback buffers.
  void* mapped() const { return mapped_; }
  template <class T>
  std::span<T> view() const {
    return {static_cast<T*>(mapped_), size_t(size_ / sizeof(T))};
  }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  MemoryUse use_ = MemoryUse::Device;
  void* mapped_ = nullptr;
};

// Blocking set-up helpers (not for per-frame work): they wait until every earlier submission is
// done with the buffer. upload copies host data into dst (a staged copy, or a memcpy into a
// mapped buffer once the queue is idle); download copies src into host memory.
void upload(Context& ctx, Buffer& dst, const void* src, size_t bytes, size_t dstOffset = 0);
void download(Context& ctx, const Buffer& src, void* dst, size_t bytes, size_t srcOffset = 0);

// Records host data into dst inside the command buffer (vkCmdUpdateBuffer keeps a copy of the
// bytes in the command buffer, so a later host change cannot reach a pending submission):
// preceded by beforeTransferWrite and followed by transferBarrier. bytes and dstOffset are
// multiples of 4.
void recordUpdate(VkCommandBuffer cmd, const Buffer& dst, const void* src, size_t bytes, size_t dstOffset = 0);
// Records a copy of `bytes` from src to dst, followed by nothing (the caller places barriers).
void recordCopy(VkCommandBuffer cmd, const Buffer& src, const Buffer& dst, size_t bytes,
                size_t srcOffset = 0, size_t dstOffset = 0);
// Records one copy of many regions (e.g. the rows of a sub-rectangle), followed by nothing.
void recordCopyRegions(VkCommandBuffer cmd, const Buffer& src, const Buffer& dst, const std::vector<VkBufferCopy>& regions);
}  // namespace spt::vk

#include "engine/vk/barriers.h"

namespace spt::vk {

}  // namespace spt::vk
