#pragma once
// ImGuiLayer: Dear ImGui (Debian's libimgui-dev 1.86, its GLFW and Vulkan backends) on the
// engine's device and queue, drawn in the swapchain's render pass on top of the view.
#include <vulkan/vulkan.h>

#include <string>

namespace spt::vk {
class Context;
}

namespace spt::viewer {

class GlfwWindow;
class Swapchain;

class ImGuiLayer {
 public:
  // iniFile: where ImGui keeps its window layout ("" = nowhere: scripted runs are reproducible).
  ImGuiLayer(vk::Context& ctx, GlfwWindow& window, Swapchain& swapchain, const std::string& iniFile);
  ~ImGuiLayer();
  ImGuiLayer(const ImGuiLayer&) = delete;
  ImGuiLayer& operator=(const ImGuiLayer&) = delete;

  void newFrame();
  // ImGui::Render + the draw data into cmd; must be inside the render pass.
  void render(VkCommandBuffer cmd);
  void setMinImageCount(uint32_t n);

 private:
  vk::Context& ctx_;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::string ini_;
  bool glfwInit_ = false, vulkanInit_ = false;
};

}  // namespace spt::viewer
