#pragma once
// The memory barriers spt's passes need, by what they order. Every pass runs on one queue, so a
// barrier also orders against the commands of earlier submissions.
#include <vulkan/vulkan.h>

namespace spt::vk {

// Compute-shader writes → later compute-shader reads/writes and transfer reads (between
// dispatches, and before a copy of a pass's output).
void computeBarrier(VkCommandBuffer cmd);
// Transfer and compute writes → later compute reads/writes, transfers and host reads (after a
// copy or update, before the dispatches that read it; at the end of a readback).
void transferBarrier(VkCommandBuffer cmd);
// Earlier reads and writes by compute shaders, transfers and indirect dispatches → a transfer
// write (before vkCmdUpdateBuffer / a copy into a buffer earlier commands may still use).
void beforeTransferWrite(VkCommandBuffer cmd);
// Compute-shader writes → indirect dispatch arguments and compute reads (a list a shader built
// and the dispatches that consume it).
void computeToIndirectBarrier(VkCommandBuffer cmd);

}  // namespace spt::vk
