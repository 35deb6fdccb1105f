#pragma once
// Context: owns the Vulkan instance, the chosen physical device, the logical device, one
// compute queue, a command pool for one-shot submissions, a persistent pipeline cache and the
// compiled compute programs its ComputePipelines share (pipeline.h).
// No global state: everything GPU-side in spt hangs off one Context.
#include <vulkan/vulkan.h>

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace spt::vk {

class ComputeProgram;

struct ContextOptions {
  // Validation layer + debug messenger. Default: on when SPT_VALIDATION=1 in the environment.
  bool validation = false;
  // Device choice: "" = best (discrete > integrated > virtual > cpu), "cpu" = a software device
  // (lavapipe), "gpu" = a hardware device, anything else = a substring of the device name.
  // Default: the SPT_DEVICE environment variable.
  std::string device;
  // Where the pipeline cache is kept; "" = SPT_PIPELINE_CACHE_DIR, else $XDG_CACHE_HOME/spt,
  // else $HOME/.cache/spt. "none" disables persistence.
  std::string pipelineCacheDir;
  // For a window app: extra instance/device extensions and a surface the queue must present to.
  std::vector<const char*> instanceExtensions;
  std::vector<const char*> deviceExtensions;
  std::function<VkSurfaceKHR(VkInstance)> makeSurface;

  static ContextOptions fromEnvironment();
};

class Context {
 public:
  explicit Context(ContextOptions options = ContextOptions::fromEnvironment());
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  VkSurfaceKHR surface() const { return surface_; }
  VkPipelineCache pipelineCache() const { return pipelineCache_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  const VkPhysicalDeviceLimits& limits() const { return properties_.limits; }
  std::string deviceName() const { return properties_.deviceName; }
  std::string driverDescription() const;  // "llvmpipe (LLVM 15.0.6, 256 bits) / Mesa 22.3.6"
  bool isSoftware() const { return properties_.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU; }
  bool hasTimestamps() const { return timestampBits_ != 0; }
  double timestampPeriodNs() const { return properties_.limits.timestampPeriod; }

  uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags want,
                          VkMemoryPropertyFlags avoid = 0) const;

  // Records into a fresh command buffer, submits it and waits for it to finish.
  void submit(const std::function<void(VkCommandBuffer)>& record);

  // Validation messages of severity ERROR seen so far (only with validation on).
  uint32_t validationErrorCount() const { return validationErrors_.load(); }
  std::vector<std::string> validationMessages() const;

  // Writes the pipeline cache to disk now (also done by the destructor).
  void savePipelineCache() const;

  // The compiled program stored under `key` (shader, bindings, push size, specialization), made
  // by `make` the first time; kept until the Context is destroyed (see ComputeProgram).
  std::shared_ptr<const ComputeProgram> program(const std::string& key,
                                                const std::function<std::shared_ptr<const ComputeProgram>()>& make);
  size_t programCount() const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);
  void destroy();
  void createInstance();
  void pickDevice();
  void createDevice();
  void createPipelineCache();
  std::string pipelineCachePath() const;

  ContextOptions options_;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkSurfaceKHR surface_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  uint32_t timestampBits_ = 0;
  VkCommandPool commandPool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkPipelineCache pipelineCache_ = VK_NULL_HANDLE;
  std::atomic<uint32_t> validationErrors_{0};
  mutable std::mutex messagesMutex_;
  std::vector<std::string> messages_;
  mutable std::mutex programsMutex_;
  std::map<std::string, std::shared_ptr<const ComputeProgram>> programs_;
};

}  // namespace spt::vk
