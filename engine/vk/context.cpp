#include "engine/vk/context.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "engine/vk/check.h"
#include "engine/vk/pipeline.h"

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
  o.validation = envOr("SPT_VALIDATION", "0") == "1";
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
  } catch (...) {
    destroy();
    throw;
  }
}

Context::~Context() { destroy(); }

void Context::destroy() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    programs_.clear();  // before the device (no ComputePipeline outlives its Context)
    if (pipelineCache_) {
      try { savePipelineCache(); } catch (const std::exception& e) {
        std::fprintf(stderr, "spt: warning: pipeline cache not saved: %s\n", e.what());
      }
      vkDestroyPipelineCache(device_, pipelineCache_, nullptr);
      pipelineCache_ = VK_NULL_HANDLE;
    }
    if (fence_) vkDestroyFence(device_, fence_, nullptr);
    if (commandPool_) vkDestroyCommandPool(device_, commandPool_, nullptr);
    vkDestroyDevice(device_, nullptr);
    fence_ = VK_NULL_HANDLE;
    commandPool_ = VK_NULL_HANDLE;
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
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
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
  if (options_.validation) ci.pNext = &dbg;  // also catches errors during instance creation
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

    // A queue family with compute (and present, for a window app).
    uint32_t nq = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, nullptr);
    std::vector<VkQueueFamilyProperties> families(nq);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &nq, families.data());
    int family = -1;
    for (uint32_t q = 0; q < nq && family < 0; ++q) {
      if (!(families[q].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
      if (surface_) {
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
    throw std::runtime_error("no Vulkan 1.2 device with a compute queue matches SPT_DEVICE='" +
                             options_.device + "' (found: " + seen + ")");
  if (properties_.limits.timestampComputeAndGraphics == VK_FALSE) timestampBits_ = 0;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
}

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
  ci.enabledExtensionCount = uint32_t(options_.deviceExtensions.size());
  ci.ppEnabledExtensionNames = options_.deviceExtensions.data();
  check(vkCreateDevice(physical_, &ci, nullptr, &device_), "vkCreateDevice");
  vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = queueFamily_;
  check(vkCreateCommandPool(device_, &pool, nullptr, &commandPool_), "vkCreateCommandPool");
  VkFenceCreateInfo f{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  check(vkCreateFence(device_, &f, nullptr, &fence_), "vkCreateFence");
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

void Context::submit(const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = commandPool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  check(vkAllocateCommandBuffers(device_, &ai, &cmd), "vkAllocateCommandBuffers");
  struct Free {
    VkDevice d; VkCommandPool p; VkCommandBuffer c;
    ~Free() { vkFreeCommandBuffers(d, p, 1, &c); }
  } guard{device_, commandPool_, cmd};

  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
  record(cmd);
  check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  check(vkResetFences(device_, 1, &fence_), "vkResetFences");
  check(vkQueueSubmit(queue_, 1, &si, fence_), "vkQueueSubmit");
  check(vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
}

std::string Context::pipelineCachePath() const {
  std::string dir = options_.pipelineCacheDir;
  if (dir.empty()) dir = envOr("SPT_PIPELINE_CACHE_DIR", "");
  if (dir == "none") return "";
  if (dir.empty()) {
    const std::string xdg = envOr("XDG_CACHE_HOME", "");
    const std::string home = envOr("HOME", "");
    if (!xdg.empty()) dir = xdg + "/spt";
    else if (!home.empty()) dir = home + "/.cache/spt";
    else return "";
  }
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
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  // Atomic: write a temp file beside it, then rename over the old cache.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return;  // read-only cache dir: not an error, just no persistence
    out.write(blob.data(), std::streamsize(blob.size()));
    if (!out) { fs::remove(tmp, ec); return; }
  }
  fs::rename(tmp, path, ec);
  if (ec) fs::remove(tmp, ec);
}

std::shared_ptr<const ComputeProgram> Context::program(
    const std::string& key, const std::function<std::shared_ptr<const ComputeProgram>()>& make) {
  std::lock_guard<std::mutex> lock(programsMutex_);
  auto& p = programs_[key];
  if (!p) {
    try {
      p = make();
    } catch (...) {
      programs_.erase(key);
      throw;
    }
  }
  return p;
}

size_t Context::programCount() const {
  std::lock_guard<std::mutex> lock(programsMutex_);
  return programs_.size();
}

}  // namespace spt::vk
