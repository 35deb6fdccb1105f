#pragma once
// Buffer: a VkBuffer with its own memory (RAII). Device buffers live in DEVICE_LOCAL memory;
// Upload/Readback buffers are host-visible, coherent and persistently mapped.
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
  // Non-null for Upload/Readback buffers (and Device buffers on unified-memory devices).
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

// Copies host data into dst (through a temporary staging buffer unless dst is mapped).
void upload(Context& ctx, Buffer& dst, const void* src, size_t bytes, size_t dstOffset = 0);
// Copies src into host memory (through a temporary staging buffer unless src is mapped).
void download(Context& ctx, const Buffer& src, void* dst, size_t bytes, size_t srcOffset = 0);
// Records a copy of `bytes` from src to dst, followed by nothing (the caller places barriers).
void recordCopy(VkCommandBuffer cmd, const Buffer& src, const Buffer& dst, size_t bytes,
                size_t srcOffset = 0, size_t dstOffset = 0);

// Barrier: compute-shader writes become visible to later compute-shader reads/writes and
// transfers (the only ordering spt's passes need between dispatches).
void computeBarrier(VkCommandBuffer cmd);
// Barrier: transfer writes -> compute reads, and compute writes -> transfer reads.
void transferBarrier(VkCommandBuffer cmd);

}  // namespace spt::vk
