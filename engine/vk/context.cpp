#include "engine/vk/context.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "spt_version.h"
#include "engine/vk/cache_file.h"
#include "engine/vk/check.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/sequence.h"

namespace spt::vk {
namespace {

const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string envOr(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

bool layerAvailable(const char* name) {
  uint32_t n = 0;
  check(vkEnumerateInstanceLayerProperties(&n, nullptr), "vkEnumerateInstanceLayerProperties");
  std::vector<VkLayerProperties> layers(n);
  check(vkEnumerateInstanceLayerProperties(&n, layers.data()), "vkEnumerateInstanceLayerProperties");
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

int deviceRank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 4;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 3;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 1;
    default: return 0;
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

ContextOptions ContextOptions::fromEnvironment() {
  ContextOptions o;
  const std::string v = envOr("SPT_VALIDATION", "0");
  o.validation = v == "1" || v == "sync";
  o.synchronizationValidation = v == "sync";
  o.device = envOr("SPT_DEVICE", "");
  return o;
}

Context::Context(ContextOptions options) : options_(std::move(options)) {
  try {
    createInstance();
    if (options_.makeSurface) surface_ = options_.makeSurface(instance_);
    pickDevice();
    createDevice();
    createPipelineCache();
    loadWarmList();
  } catch (...) {
    destroy();
    throw;
  }
}

Context::~Context() { destroy(); }

void Context::destroy() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    retired_.clear();   // the device is idle: nothing retired can be in use
    try { saveWarmList(); } catch (const std::exception& e) {
      std::fprintf(stderr, "spt: warning: list of compiled programs not saved: %s\n", e.what());
    }
    programs_.clear();  // before the device (no ComputePipeline outlives its Context)
    if (pipelineCache_) {
      try { savePipelineCache(); } catch (const std::exception& e) {
        std::fprintf(stderr, "spt: warning: pipeline cache not saved: %s\n", e.what());
      }
      vkDestroyPipelineCache(device_, pipelineCache_, nullptr);
      pipelineCache_ = VK_NULL_HANDLE;
    }
    for (const SequenceSlot& slot : allSlots_) {
      vkDestroyFence(device_, slot.fence, nullptr);
      vkDestroyCommandPool(device_, slot.pool, nullptr);  // frees its command buffer
    }
    allSlots_.clear();
    freeSlots_.clear();
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (instance_) {
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    if (messenger_) {
      auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
      if (destroy) destroy(instance_, messenger_, nullptr);
    }
    vkDestroyInstance(instance_, nullptr);
    surface_ = VK_NULL_HANDLE;
    messenger_ = VK_NULL_HANDLE;
    instance_ = VK_NULL_HANDLE;
  }
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debugCallback(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<Context*>(user);
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    self->validationErrors_++;
    std::string msg = data && data->pMessage ? data->pMessage : "(no message)";
    std::fprintf(stderr, "spt: Vulkan validation error: %s\n", msg.c_str());
    std::lock_guard<std::mutex> lock(self->messagesMutex_);
    self->messages_.push_back(std::move(msg));
  } else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    if (data && data->pMessage) std::fprintf(stderr, "spt: Vulkan validation warning: %s\n", data->pMessage);
  }
  return VK_FALSE;
}

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard<std::mutex> lock(messagesMutex_);
  return messages_;
}

void Context::createInstance() {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "spt";
  app.applicationVersion = VK_MAKE_VERSION(SPT_VERSION_MAJOR, SPT_VERSION_MINOR, SPT_VERSION_PATCH);
  app.pEngineName = "spt";
  app.apiVersion = VK_API_VERSION_1_2;

  std::vector<const char*> extensions = options_.instanceExtensions;
  std::vector<const char*> layers;
  if (options_.validation) {
    if (!layerAvailable(kValidationLayer))
      throw std::runtime_error(
          "validation requested (SPT_VALIDATION=1) but VK_LAYER_KHRONOS_validation is not "
          "installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }

  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = &Context::debugCallback;
  dbg.pUserData = this;

  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  // Synchronization validation: hazards between commands, and between submissions on the queue.
  const VkValidationFeatureEnableEXT syncFeature = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &syncFeature;
  if (options_.validation) {
    ci.pNext = &dbg;  // also catches errors during instance creation
    if (options_.synchronizationValidation) {
      features.pNext = &dbg;
      ci.pNext = &features;
    }
  }
  VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw VulkanError("no Vulkan 1.2 driver found (install mesa-vulkan-drivers for lavapipe)", r);
  check(r, "vkCreateInstance");

  if (options_.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw std::runtime_error("vkCreateDebugUtilsMessengerEXT not available");
    check(create(instance_, &dbg, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
  }
}

void Context::pickDevice() {
  uint32_t n = 0;
  check(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
  std::vector<VkPhysicalDevice> devices(n);
  check(vkEnumeratePhysicalDevices(instance_, &n, devices.data()), "vkEnumeratePhysicalDevices");
  if (devices.empty())
    throw std::runtime_error("no Vulkan device found (install mesa-vulkan-drivers for lavapipe)");

  const std::string want = lower(options_.device);
  int bestScore = -1;
  std::string seen;
  for (VkPhysicalDevice d : devices) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(d, &p);
    seen += std::string(seen.empty() ? "" : ", ") + p.deviceName;
    if (p.apiVersion < VK_API_VERSION_1_2) continue;
    const bool cpu = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    if (want == "cpu" && !cpu) continue;
    if (want == "gpu" && cpu) continue;
    if (!want.empty() && want != "cpu" && want != "gpu" &&
        lower(p.deviceName).find(want) == std::string::npos)
      continue;

    // A queue family with compute; for a window app one that also draws (Dear ImGui) and
    // presents to the surface, on a device with VK_KHR_swapchain: the compute passes and the
    // presentation share one queue, so a frame needs no cross-queue synchronization.
    if (surface_ && !deviceHasExtension(d, VK_KHR_SWAPCHAIN_EXTENSION_NAME)) continue;
    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, families.data());
    int family = -1;
    for (uint32_t q = 0; q < nq && family < 0; ++q) {
      if (!(families[q].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
      if (surface_) {
        if (!(families[q].queueFlags & VK_QUEUE_GRAPHICS_BIT)) continue;
        VkBool32 present = VK_FALSE;
        check(vkGetPhysicalDeviceSurfaceSupportKHR(d, q, surface_, &present),
              "vkGetPhysicalDeviceSurfaceSupportKHR");
        if (!present) continue;
      }
      family = int(q);
    }
    if (family < 0) continue;
    const int score = deviceRank(p.deviceType);
    if (score > bestScore) {
      bestScore = score;
      physical_ = d;
      properties_ = p;
      queueFamily_ = uint32_t(family);
      timestampBits_ = families[family].timestampValidBits;
    }
  }
  if (!physical_)
    throw std::runtime_error(std::string("no Vulkan 1.2 device with a ") +
                             (surface_ ? "graphics + compute queue that presents to the window" : "compute queue") +
                             " matches SPT_DEVICE='" + options_.device + "' (found: " + seen + ")");
  if (properties_.limits.timestampComputeAndGraphics == VK_FALSE) timestampBits_ = 0;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  p2.pNext = &driver;
  vkGetPhysicalDeviceProperties2(physical_, &p2);
  queryReadWaitsIdle_ = driver.driverID == VK_DRIVER_ID_MESA_LLVMPIPE;
}

bool Context::queueIdle() const {
  std::lock_guard<std::mutex> lock(sequencesMutex_);
  for (auto& [serial, s] : live_) {
    if (!s.fence || s.finished) continue;  // still recording, or seen finished
    const VkResult r = vkGetFenceStatus(device_, s.fence);
    if (r == VK_NOT_READY) return false;
    check(r, "vkGetFenceStatus");
  }
  return true;
}

bool Context::queryReadIsFree() const { return !queryReadWaitsIdle_ || queueIdle(); }

void Context::createDevice() {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  q.queueFamilyIndex = queueFamily_;
  q.queueCount = 1;
  q.pQueuePriorities = &priority;

  VkPhysicalDeviceFeatures features{};
  VkDeviceCreateInfo ci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  ci.queueCreateInfoCount = 1;
  ci.pQueueCreateInfos = &q;
  ci.pEnabledFeatures = &features;
  std::vector<const char*> extensions = options_.deviceExtensions;
  if (surface_ && std::none_of(extensions.begin(), extensions.end(), [](const char* e) {
        return std::strcmp(e, VK_KHR_SWAPCHAIN_EXTENSION_NAME) == 0;
      }))
    extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  check(vkCreateDevice(physical_, &ci, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);
}

bool Context::deviceHasExtension(VkPhysicalDevice d, const char* name) {
  uint32_t n = 0;
  check(vkEnumerateDeviceExtensionProperties(d, nullptr, &n, nullptr), "vkEnumerateDeviceExtensionProperties");
  std::vector<VkExtensionProperties> ext(n);
  check(vkEnumerateDeviceExtensionProperties(d, nullptr, &n, ext.data()), "vkEnumerateDeviceExtensionProperties");
  return std::any_of(ext.begin(), ext.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::string Context::driverDescription() const {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  p2.pNext = &driver;
  vkGetPhysicalDeviceProperties2(physical_, &p2);
  return std::string(properties_.deviceName) + " / " + driver.driverName + " " + driver.driverInfo;
}

uint32_t Context::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags want,
                                 VkMemoryPropertyFlags avoid) const {
  for (int pass = 0; pass < 2; ++pass) {
    for (uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
      const VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
      if (!(typeBits & (1u << i)) || (f & want) != want) continue;
      if (pass == 0 && (f & avoid)) continue;
      return i;
    }
  }
  throw std::runtime_error("no Vulkan memory type with the requested properties");
}

void Context::submit(const std::function<void(Sequence&)>& record) {
  Sequence seq(*this);
  record(seq);
  seq.submit();
  seq.wait();
}

Context::SequenceSlot Context::acquireSlot(uint64_t& serial) {
  std::vector<std::shared_ptr<void>> freed;  // destroyed outside the lock
  SequenceSlot slot;
  {
    std::lock_guard<std::mutex> lock(sequencesMutex_);
    freeRetiredLocked(freed);
    if (!freeSlots_.empty()) {
      slot = freeSlots_.back();
      freeSlots_.pop_back();
    } else {
      // Its own pool per sequence: recording on several threads at once needs no lock.
      VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
      pi.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
      pi.queueFamilyIndex = queueFamily_;
      check(vkCreateCommandPool(device_, &pi, nullptr, &slot.pool), "vkCreateCommandPool");
      VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
      ai.commandPool = slot.pool;
      ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
      ai.commandBufferCount = 1;
      VkResult r = vkAllocateCommandBuffers(device_, &ai, &slot.cmd);
      VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
      if (r == VK_SUCCESS) r = vkCreateFence(device_, &fi, nullptr, &slot.fence);
      if (r != VK_SUCCESS) {
        vkDestroyCommandPool(device_, slot.pool, nullptr);
        check(r, "Sequence: vkAllocateCommandBuffers/vkCreateFence");
      }
      allSlots_.push_back(slot);
    }
    serial = ++lastSerial_;
    live_[serial] = LiveSequence{};
  }
  return slot;
}

void Context::releaseSlot(uint64_t serial, const SequenceSlot& slot) {
  std::vector<std::shared_ptr<void>> freed;
  {
    std::lock_guard<std::mutex> lock(sequencesMutex_);
    live_.erase(serial);
    // The device is done with the command buffer (or never saw it): reset for the next sequence.
    VkResult r = vkResetCommandPool(device_, slot.pool, 0);
    if (r == VK_SUCCESS) r = vkResetFences(device_, 1, &slot.fence);
    if (r == VK_SUCCESS) freeSlots_.push_back(slot);  // else leaked to allSlots_ only (destroyed at the end)
    freeRetiredLocked(freed);
  }
}

void Context::queueSubmit(uint64_t serial, VkCommandBuffer cmd, VkFence fence) {
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  {
    std::lock_guard<std::mutex> lock(queueMutex_);  // vkQueueSubmit needs the queue to itself
    check(vkQueueSubmit(queue_, 1, &si, fence), "vkQueueSubmit");
  }
  std::lock_guard<std::mutex> lock(sequencesMutex_);
  live_[serial].fence = fence;
}

void Context::retireShared(std::shared_ptr<void> resource) {
  std::lock_guard<std::mutex> lock(sequencesMutex_);
  if (live_.empty()) return;  // nothing can use it: destroyed now (resource goes out of scope)
  retired_.emplace_back(lastSerial_, std::move(resource));
}

void Context::freeRetiredLocked(std::vector<std::shared_ptr<void>>& out) {
  if (retired_.empty()) return;
  // The oldest sequence that may still run (or still be recorded and submitted later); the
  // fences of submitted ones that nobody polled yet are asked here.
  uint64_t oldest = UINT64_MAX;
  for (auto& [serial, s] : live_) {
    if (!s.finished && s.fence && vkGetFenceStatus(device_, s.fence) == VK_SUCCESS) s.finished = true;
    if (!s.finished) {
      oldest = serial;
      break;
    }
  }
  for (auto it = retired_.begin(); it != retired_.end();) {
    if (it->first < oldest) {
      out.push_back(std::move(it->second));
      it = retired_.erase(it);
    } else {
      ++it;
    }
  }
}

void Context::collectRetired() {
  std::vector<std::shared_ptr<void>> freed;
  std::lock_guard<std::mutex> lock(sequencesMutex_);
  freeRetiredLocked(freed);
}

size_t Context::retiredCount() const {
  std::lock_guard<std::mutex> lock(sequencesMutex_);
  return retired_.size();
}

void Context::waitIdle() {
  {
    std::lock_guard<std::mutex> lock(queueMutex_);
    check(vkQueueWaitIdle(queue_), "vkQueueWaitIdle");
  }
  collectRetired();
}

VkResult Context::present(const VkPresentInfoKHR& info) {
  std::lock_guard<std::mutex> lock(queueMutex_);
  return vkQueuePresentKHR(queue_, &info);
}

std::string Context::cacheDir() const {
  std::string dir = options_.pipelineCacheDir;
  if (dir.empty()) dir = envOr("SPT_PIPELINE_CACHE_DIR", "");
  if (dir == "none") return "";
  if (dir.empty()) {
    const std::string xdg = envOr("XDG_CACHE_HOME", "");
    const std::string home = envOr("HOME", "");
    if (!xdg.empty()) dir = xdg + "/spt";
    else if (!home.empty()) dir = home + "/.cache/spt";
  }
  return dir;
}

std::string Context::pipelineCachePath() const {
  const std::string dir = cacheDir();
  if (dir.empty()) return "";
  char uuid[2 * VK_UUID_SIZE + 1];
  for (uint32_t i = 0; i < VK_UUID_SIZE; ++i)
    std::snprintf(uuid + 2 * i, 3, "%02x", properties_.pipelineCacheUUID[i]);
  char name[128];
  std::snprintf(name, sizeof name, "/pipelines-%04x-%04x-%s.bin", properties_.vendorID,
                properties_.deviceID, uuid);
  return dir + name;
}

void Context::createPipelineCache() {
  std::vector<char> blob;
  const std::string path = pipelineCachePath();
  if (!path.empty()) {
    std::ifstream in(path, std::ios::binary);
    if (in) blob.assign(std::istreambuf_iterator<char>(in), {});
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = blob.size();
  ci.pInitialData = blob.empty() ? nullptr : blob.data();
  VkResult r = vkCreatePipelineCache(device_, &ci, nullptr, &pipelineCache_);
  if (r != VK_SUCCESS && !blob.empty()) {  // a stale or corrupt file: start empty
    ci.initialDataSize = 0;
    ci.pInitialData = nullptr;
    r = vkCreatePipelineCache(device_, &ci, nullptr, &pipelineCache_);
  }
  check(r, "vkCreatePipelineCache");
}

void Context::savePipelineCache() const {
  const std::string path = pipelineCachePath();
  if (path.empty() || !pipelineCache_) return;
  size_t size = 0;
  check(vkGetPipelineCacheData(device_, pipelineCache_, &size, nullptr), "vkGetPipelineCacheData");
  std::vector<char> blob(size);
  check(vkGetPipelineCacheData(device_, pipelineCache_, &size, blob.data()), "vkGetPipelineCacheData");
  blob.resize(size);
  writeCacheFile(path, blob.data(), blob.size());  // a read-only cache dir: no persistence
}

std::shared_ptr<const ComputeProgram> Context::program(
    const std::string& key, const std::function<std::shared_ptr<const ComputeProgram>()>& make) {
  std::promise<std::shared_ptr<const ComputeProgram>> promise;
  std::shared_future<std::shared_ptr<const ComputeProgram>> future;
  bool mine = false;
  {
    std::lock_guard<std::mutex> lock(programsMutex_);
    auto it = programs_.find(key);
    if (it == programs_.end()) {
      future = promise.get_future().share();
      programs_.emplace(key, future);
      mine = true;
    } else {
      future = it->second;
    }
  }
  if (mine) {  // compiled outside the lock: other keys compile meanwhile
    try {
      promise.set_value(make());
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(programsMutex_);
        programs_.erase(key);
      }
      promise.set_exception(std::current_exception());
    }
  }
  return future.get();
}

size_t Context::programCount() const {
  std::lock_guard<std::mutex> lock(programsMutex_);
  return programs_.size();
}

bool Context::programIsWarm(const std::string& key) const {
  std::lock_guard<std::mutex> lock(programsMutex_);
  auto it = programs_.find(key);
  if (it != programs_.end() && it->second.wait_for(std::chrono::seconds(0)) == std::future_status::ready) return true;
  return warm_.count(key) > 0;
}

std::string Context::warmListPath() const {
  const std::string cache = pipelineCachePath();
  if (cache.empty()) return "";
  return cache.substr(0, cache.size() - 4) + ".programs.txt";  // beside pipelines-....bin
}

void Context::loadWarmList() {
  const std::string path = warmListPath();
  if (path.empty()) return;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) warm_.insert(line);
}

void Context::saveWarmList() const {
  const std::string path = warmListPath();
  if (path.empty()) return;
  std::set<std::string> keys;
  {
    std::lock_guard<std::mutex> programsLock(programsMutex_);
    for (const auto& [key, future] : programs_) {
      if (future.wait_for(std::chrono::seconds(0)) != std::future_status::ready) continue;
      try {
        if (future.get()->dispatched.load()) keys.insert(key);
      } catch (...) {
      }
    }
  }
  bool grew = false;
  for (const std::string& k : keys) grew |= !warm_.count(k);
  if (!grew) return;  // nothing new: the file stays as it is
  // Read, merge and replace under an exclusive lock: Contexts of one process (spt presets warm
  // runs one per core) and other processes finish together, and without it the last rename
  // dropped the others' keys.
  CacheFileLock lock(path + ".lock");
  {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) keys.insert(line);
  }
  std::string text;
  for (const std::string& k : keys) text += k + "\n";
  writeCacheFile(path, text.data(), text.size());
}

}  // namespace spt::vk
