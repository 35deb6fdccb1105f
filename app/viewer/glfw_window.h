#pragma once
// GlfwWindow: the viewer's window (GLFW, no client API: Vulkan presents into it). Owns the GLFW
// library for its lifetime, collects what the frame loop asks for between frames (dropped files,
// scroll, framebuffer size) and makes the window's VkSurfaceKHR for the engine's Context.
#include <vulkan/vulkan.h>

#include <string>
#include <vector>

struct GLFWwindow;

namespace spt::viewer {

class GlfwWindow {
 public:
  // Throws std::runtime_error (one line) when there is no display or no Vulkan loader.
  GlfwWindow(int width, int height, const std::string& title, bool visible = true);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;

  GLFWwindow* handle() const { return window_; }
  // Instance extensions GLFW needs for a surface (VK_KHR_surface + the platform's).
  static std::vector<const char*> requiredInstanceExtensions();
  VkSurfaceKHR createSurface(VkInstance instance) const;

  bool shouldClose() const;
  void requestClose();
  // Framebuffer size in pixels (0 × 0 while minimized).
  void framebufferSize(int& width, int& height) const;
  bool iconified() const;
  void setSize(int width, int height);
  void iconify();
  void restore();

  // Input gathered since the last take*() (GLFW callbacks; Dear ImGui chains onto them).
  std::vector<std::string> takeDroppedFiles();
  double takeScroll();

 private:
  static void onDrop(GLFWwindow* w, int count, const char** paths);
  static void onScroll(GLFWwindow* w, double dx, double dy);
  GLFWwindow* window_ = nullptr;
  std::vector<std::string> dropped_;
  double scroll_ = 0;
};

}  // namespace spt::viewer
