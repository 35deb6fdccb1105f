#pragma once
// Context: owns the Vulkan instance, the chosen physical device, the logical device, one queue
// (compute; graphics + compute + present when a surface is given), the command pools of its
// Sequences (sequence.h), the resources retired until no sequence can use them, a persistent
// pipeline cache and the compiled compute programs its ComputePipelines share (pipeline.h).
// No global state: everything GPU-side in spt hangs off one Context.
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace spt::vk {

class ComputeProgram;
class Sequence;

struct ContextOptions {
  // Validation layer + debug messenger. Default: on when SPT_VALIDATION=1 in the environment.
  bool validation = false;
  // With validation: also the layer's synchronization checks (hazards between commands and
  // between submissions). Default: on when SPT_VALIDATION=sync.
  bool synchronizationValidation = false;
  // Device choice: "" = best (discrete > integrated > virtual > cpu), "cpu" = a software device
  // (lavapipe), "gpu" = a hardware device, anything else = a substring of the device name.
  // Default: the SPT_DEVICE environment variable.
  std::string device;
  // Where the pipeline cache is kept; "" = SPT_PIPELINE_CACHE_DIR, else $XDG_CACHE_HOME/spt,
  // else $HOME/.cache/spt. "none" disables persistence.
  std::string pipelineCacheDir;
  // For a window app: extra instance/device extensions and a surface the queue must present to.
  // With a surface the device must offer one queue family with graphics, compute and present to
  // it, and VK_KHR_swapchain (enabled here); without one, any family with compute will do.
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
  // Whether query results (timestamps) can be read now without the host waiting for other work.
  // Mesa's lavapipe waits for the whole queue to be idle in every vkGetQueryPoolResults; there a
  // read of a finished submission's timestamps blocked the host behind everything queued after
  // it (a viewer frame behind the 100 ms of tile work it had just submitted). Elsewhere: always.
  bool queryReadIsFree() const;
  // No submitted sequence is still running on the device (polls the fences).
  bool queueIdle() const;

  uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags want,
                          VkMemoryPropertyFlags avoid = 0) const;

  // Convenience on top of Sequence: records, submits and waits for it to finish.
  void submit(const std::function<void(Sequence&)>& record);

  // Deferred deletion: `resource` is destroyed once every Sequence created so far has finished
  // or been discarded (so no recorded command can still use it). Thread-safe.
  template <class T>
  void retire(T&& resource) {
    retireShared(std::make_shared<std::decay_t<T>>(std::forward<T>(resource)));
  }
  void retireShared(std::shared_ptr<void> resource);
  // Frees the retired resources whose sequences have all finished (polls their fences).
  void collectRetired();
  size_t retiredCount() const;
  // Waits for the queue to be idle and frees everything retired.
  void waitIdle();
  // vkQueuePresentKHR on the Context's queue, under the lock its submissions take (a window app
  // presents while other threads may submit). Returns the VkResult (OUT_OF_DATE is not an error).
  VkResult present(const VkPresentInfoKHR& info);

  // Validation messages of severity ERROR seen so far (only with validation on).
  uint32_t validationErrorCount() const { return validationErrors_.load(); }
  std::vector<std::string> validationMessages() const;

  // The folder of spt's caches (ContextOptions::pipelineCacheDir's rule); "" when disabled.
  std::string cacheDir() const;
  // Writes the pipeline cache to disk now (also done by the destructor).
  void savePipelineCache() const;

  // The compiled program stored under `key` (shader, bindings, push size, specialization), made
  // by `make` the first time; kept until the Context is destroyed (see ComputeProgram). Threads
  // asking for different keys compile concurrently; the same key is compiled once.
  std::shared_ptr<const ComputeProgram> program(const std::string& key,
                                                const std::function<std::shared_ptr<const ComputeProgram>()>& make);
  size_t programCount() const;
  // Whether the program `key` is ready without a JIT compile: made in this Context, or
  // dispatched on this device by an earlier spt process with the same shaders (the list kept
  // beside the pipeline cache; lavapipe JIT-compiles a pipeline at its first dispatch and keeps
  // the machine code in Mesa's disk cache). A hint: a wiped driver cache only costs time.
  bool programIsWarm(const std::string& key) const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL debugCallback(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);
  void destroy();
  void createInstance();
  void pickDevice();
  void createDevice();
  void createPipelineCache();
  static bool deviceHasExtension(VkPhysicalDevice device, const char* name);
  std::string pipelineCachePath() const;

  friend class Sequence;
  struct SequenceSlot {
    VkCommandPool pool = VK_NULL_HANDLE;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
  };
  // A recycled (pool, command buffer, fence) and a new serial for a Sequence.
  SequenceSlot acquireSlot(uint64_t& serial);
  // The sequence `serial` finished on the device (or was discarded): its slot is reset for reuse.
  void releaseSlot(uint64_t serial, const SequenceSlot& slot);
  void queueSubmit(uint64_t serial, VkCommandBuffer cmd, VkFence fence);
  void freeRetiredLocked(std::vector<std::shared_ptr<void>>& out);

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
  bool queryReadWaitsIdle_ = false;  // the driver's vkGetQueryPoolResults waits for the queue
  mutable std::mutex sequencesMutex_;
  std::vector<SequenceSlot> freeSlots_, allSlots_;
  uint64_t lastSerial_ = 0;
  struct LiveSequence {
    VkFence fence = VK_NULL_HANDLE;  // set once submitted
    bool finished = false;           // its fence was seen signalled
  };
  std::map<uint64_t, LiveSequence> live_;  // sequences not released yet, by serial
  std::vector<std::pair<uint64_t, std::shared_ptr<void>>> retired_;  // (last serial at retire, resource)
  std::mutex queueMutex_;
  VkPipelineCache pipelineCache_ = VK_NULL_HANDLE;
  std::atomic<uint32_t> validationErrors_{0};
  mutable std::mutex messagesMutex_;
  std::vector<std::string> messages_;
  std::string warmListPath() const;
  void loadWarmList();
  void saveWarmList() const;
  mutable std::mutex programsMutex_;
  std::map<std::string, std::shared_future<std::shared_ptr<const ComputeProgram>>> programs_;
  std::set<std::string> warm_;  // program keys dispatched by earlier processes
};

}  // namespace spt::vk

#include "engine/vk/sequence.h"  // Context::submit hands a Sequence to its callback
