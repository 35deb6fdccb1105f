#include "engine/vk/buffer.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "engine/vk/check.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::vk {

Buffer::Buffer(Context& ctx, VkDeviceSize bytes, MemoryUse use, VkBufferUsageFlags extraUsage)
    : device_(ctx.device()), size_(bytes), use_(use) {
  if (bytes == 0) bytes = 4;  // Vulkan forbids zero-sized buffers
  // Texel buffers are never a power of two long: lavapipe compiles a pipeline for the
  // power-of-two-ness of every texel buffer bound to it (llvmpipe's sampler key), so a buffer that
  // happened to be 2^k bytes would JIT-compile the same pipeline a second time (seconds).
  if ((extraUsage & (VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | VK_BUFFER_USAGE_STORAGE_TEXEL_BUFFER_BIT)) &&
      (bytes & (bytes - 1)) == 0)
    bytes += 16;
  size_ = bytes;
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = bytes;
  ci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
             VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT | extraUsage;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  check(vkCreateBuffer(device_, &ci, nullptr, &buffer_), "vkCreateBuffer");

  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device_, buffer_, &req);
  VkMemoryPropertyFlags want = 0, avoid = 0;
  switch (use) {
    case MemoryUse::Device: want = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
    case MemoryUse::Upload:
      want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      break;
    case MemoryUse::Readback:
      want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
      avoid = 0;
      break;
  }
  uint32_t type = 0;
  try {
    type = ctx.findMemoryType(req.memoryTypeBits, want, avoid);
  } catch (...) {
    release();
    throw;
  }
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = type;
  VkResult r = vkAllocateMemory(device_, &ai, nullptr, &memory_);
  if (r != VK_SUCCESS) {
    release();
    check(r, "vkAllocateMemory");
  }
  check(vkBindBufferMemory(device_, buffer_, memory_, 0), "vkBindBufferMemory");
  if (use != MemoryUse::Device)
    check(vkMapMemory(device_, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_), "vkMapMemory");
}

Buffer::~Buffer() { release(); }

void Buffer::release() {
  if (!device_) return;
  if (mapped_) vkUnmapMemory(device_, memory_);
  if (buffer_) vkDestroyBuffer(device_, buffer_, nullptr);
  if (memory_) vkFreeMemory(device_, memory_, nullptr);
  mapped_ = nullptr;
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
}

Buffer::Buffer(Buffer&& o) noexcept { *this = std::move(o); }

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    device_ = std::exchange(o.device_, VK_NULL_HANDLE);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    use_ = o.use_;
    mapped_ = std::exchange(o.mapped_, nullptr);
  }
  return *this;
}

void recordCopy(VkCommandBuffer cmd, const Buffer& src, const Buffer& dst, size_t bytes,
                size_t srcOffset, size_t dstOffset) {
  VkBufferCopy region{srcOffset, dstOffset, bytes};
  vkCmdCopyBuffer(cmd, src.handle(), dst.handle(), 1, &region);
}

void recordCopyRegions(VkCommandBuffer cmd, const Buffer& src, const Buffer& dst, const std::vector<VkBufferCopy>& regions) {
  if (!regions.empty()) vkCmdCopyBuffer(cmd, src.handle(), dst.handle(), uint32_t(regions.size()), regions.data());
}

void upload(Context& ctx, Buffer& dst, const void* src, size_t bytes, size_t dstOffset) {
  if (bytes == 0) return;
  if (dst.mapped()) {
    ctx.waitIdle();  // no earlier submission may still read it
    std::memcpy(static_cast<char*>(dst.mapped()) + dstOffset, src, bytes);
    return;
  }
  Buffer staging(ctx, bytes, MemoryUse::Upload);
  std::memcpy(staging.mapped(), src, bytes);
  ctx.submit([&](Sequence& seq) {
    beforeTransferWrite(seq);
    recordCopy(seq, staging, dst, bytes, 0, dstOffset);
    transferBarrier(seq);
  });
}

void download(Context& ctx, const Buffer& src, void* dst, size_t bytes, size_t srcOffset) {
  if (bytes == 0) return;
  if (src.mapped()) {
    ctx.waitIdle();  // every earlier write has landed
    std::memcpy(dst, static_cast<const char*>(src.mapped()) + srcOffset, bytes);
    return;
  }
  Buffer staging(ctx, bytes, MemoryUse::Readback);
  ctx.submit([&](Sequence& seq) {
    computeBarrier(seq);  // earlier submissions' shader writes -> this copy
    recordCopy(seq, src, staging, bytes, srcOffset, 0);
    transferBarrier(seq);
  });
  std::memcpy(dst, staging.mapped(), bytes);
}

void recordUpdate(VkCommandBuffer cmd, const Buffer& dst, const void* src, size_t bytes, size_t dstOffset) {
  if (bytes == 0) return;
  if (bytes % 4 || dstOffset % 4) throw std::logic_error("recordUpdate: size and offset must be multiples of 4");
  if (dstOffset + bytes > dst.size()) throw std::logic_error("recordUpdate: past the end of the buffer");
  beforeTransferWrite(cmd);
  // vkCmdUpdateBuffer takes at most 65536 bytes per call.
  for (size_t off = 0; off < bytes; off += 65536)
    vkCmdUpdateBuffer(cmd, dst.handle(), dstOffset + off, std::min<size_t>(65536, bytes - off),
                      static_cast<const char*>(src) + off);
  transferBarrier(cmd);
}

void beforeTransferWrite(VkCommandBuffer cmd) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT |
                    VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT;
  b.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  vkCmdPipelineBarrier(cmd,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                           VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT,
                       VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &b, 0, nullptr, 0, nullptr);
}

void computeToIndirectBarrier(VkCommandBuffer cmd) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_INDIRECT_COMMAND_READ_BIT | VK_ACCESS_SHADER_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &b, 0,
                       nullptr, 0, nullptr);
}

void computeBarrier(VkCommandBuffer cmd) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                    VK_ACCESS_TRANSFER_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1,
                       &b, 0, nullptr, 0, nullptr);
}

void transferBarrier(VkCommandBuffer cmd) {
  VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_SHADER_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT |
                    VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT |
                    VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                       VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                           VK_PIPELINE_STAGE_HOST_BIT,
                       0, 1, &b, 0, nullptr, 0, nullptr);
}

}  // namespace spt::vk
