#pragma once
// VkResult checking: every Vulkan call that returns a VkResult goes through check().
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace spt::vk {

class VulkanError : public std::runtime_error {
 public:
  VulkanError(const std::string& what, VkResult result)
      : std::runtime_error(what), result_(result) {}
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

const char* resultName(VkResult r);

// Throws VulkanError("<what>: VK_ERROR_...") when r is an error code (negative). Success codes
// (VK_SUCCESS, VK_INCOMPLETE, VK_NOT_READY, VK_TIMEOUT, VK_SUBOPTIMAL_KHR, ...) pass: a caller
// that must tell them apart looks at r itself.
inline void check(VkResult r, const char* what) {
  if (r < 0) throw VulkanError(std::string(what) + ": " + resultName(r), r);
}

}  // namespace spt::vk
