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

// Throws VulkanError("<what>: VK_ERROR_...") unless r is VK_SUCCESS (or another success code
// listed by the caller as acceptable, e.g. VK_INCOMPLETE for enumerations).
inline void check(VkResult r, const char* what) {
  if (r < 0) throw VulkanError(std::string(what) + ": " + resultName(r), r);
}

}  // namespace spt::vk
