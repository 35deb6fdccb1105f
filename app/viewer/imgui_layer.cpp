#include "app/viewer/imgui_layer.h"

#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

#include <stdexcept>

#include "app/viewer/glfw_window.h"
#include "app/viewer/swapchain.h"
#include "engine/vk/check.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::viewer {
namespace {
// The backend's VkResults go through the engine's check (a failure becomes a VulkanError).
void checkImGuiResult(VkResult r) { vk::check(r, "Dear ImGui Vulkan backend"); }
}  // namespace

ImGuiLayer::ImGuiLayer(vk::Context& ctx, GlfwWindow& window, Swapchain& swapchain, const std::string& iniFile)
    : ctx_(ctx), ini_(iniFile) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = ini_.empty() ? nullptr : ini_.c_str();
  ImGui::StyleColorsDark();
  try {
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 4;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = &size;
    vk::check(vkCreateDescriptorPool(ctx.device(), &pi, nullptr, &pool_), "vkCreateDescriptorPool (ImGui)");
    if (!ImGui_ImplGlfw_InitForVulkan(window.handle(), true)) throw std::runtime_error("ImGui GLFW backend failed");
    glfwInit_ = true;
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = ctx.instance();
    info.PhysicalDevice = ctx.physicalDevice();
    info.Device = ctx.device();
    info.QueueFamily = ctx.queueFamily();
    info.Queue = ctx.queue();
    info.PipelineCache = ctx.pipelineCache();
    info.DescriptorPool = pool_;
    info.Subpass = 0;
    info.MinImageCount = swapchain.minImageCount();
    info.ImageCount = swapchain.imageCount();
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = &checkImGuiResult;
    if (!ImGui_ImplVulkan_Init(&info, swapchain.renderPass())) throw std::runtime_error("ImGui Vulkan backend failed");
    vulkanInit_ = true;
    ctx.submit([](vk::Sequence& seq) { ImGui_ImplVulkan_CreateFontsTexture(seq.cmd()); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
  } catch (...) {
    if (vulkanInit_) ImGui_ImplVulkan_Shutdown();
    if (glfwInit_) ImGui_ImplGlfw_Shutdown();
    if (pool_) vkDestroyDescriptorPool(ctx.device(), pool_, nullptr);
    ImGui::DestroyContext();
    throw;
  }
}

ImGuiLayer::~ImGuiLayer() {
  ctx_.waitIdle();
  ImGui_ImplVulkan_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  vkDestroyDescriptorPool(ctx_.device(), pool_, nullptr);
  ImGui::DestroyContext();
}

void ImGuiLayer::newFrame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void ImGuiLayer::render(VkCommandBuffer cmd) {
  ImGui::Render();
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
}

void ImGuiLayer::setMinImageCount(uint32_t n) { ImGui_ImplVulkan_SetMinImageCount(n); }

}  // namespace spt::viewer
