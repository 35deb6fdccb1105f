#include "app/viewer/glfw_window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <utility>

#include "engine/vk/check.h"

namespace spt::viewer {
namespace {
std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}
}  // namespace

GlfwWindow::GlfwWindow(int width, int height, const std::string& title, bool visible) {
  if (!glfwInit())
    throw std::runtime_error("cannot open a window: " + lastGlfwError() + " (is DISPLAY set? under CI use xvfb-run)");
  if (!glfwVulkanSupported()) {
    glfwTerminate();
    throw std::runtime_error("cannot open a window: GLFW finds no Vulkan loader");
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string e = lastGlfwError();
    glfwTerminate();
    throw std::runtime_error("cannot open a window: " + e);
  }
  glfwSetWindowUserPointer(window_, this);
  glfwSetDropCallback(window_, &GlfwWindow::onDrop);
  glfwSetScrollCallback(window_, &GlfwWindow::onScroll);
}

GlfwWindow::~GlfwWindow() {
  if (window_) glfwDestroyWindow(window_);
  glfwTerminate();
}

std::vector<const char*> GlfwWindow::requiredInstanceExtensions() {
  uint32_t n = 0;
  const char** names = glfwGetRequiredInstanceExtensions(&n);
  if (!names) throw std::runtime_error("GLFW cannot make Vulkan surfaces here: " + lastGlfwError());
  return std::vector<const char*>(names, names + n);
}

VkSurfaceKHR GlfwWindow::createSurface(VkInstance instance) const {
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  vk::check(glfwCreateWindowSurface(instance, window_, nullptr, &surface), "glfwCreateWindowSurface");
  return surface;
}

bool GlfwWindow::shouldClose() const { return glfwWindowShouldClose(window_); }
void GlfwWindow::requestClose() { glfwSetWindowShouldClose(window_, GLFW_TRUE); }
void GlfwWindow::framebufferSize(int& width, int& height) const { glfwGetFramebufferSize(window_, &width, &height); }
bool GlfwWindow::iconified() const { return glfwGetWindowAttrib(window_, GLFW_ICONIFIED) != 0; }
void GlfwWindow::setSize(int width, int height) { glfwSetWindowSize(window_, width, height); }
void GlfwWindow::iconify() { glfwIconifyWindow(window_); }
void GlfwWindow::restore() { glfwRestoreWindow(window_); }

std::vector<std::string> GlfwWindow::takeDroppedFiles() { return std::exchange(dropped_, {}); }
double GlfwWindow::takeScroll() { return std::exchange(scroll_, 0.0); }

void GlfwWindow::onDrop(GLFWwindow* w, int count, const char** paths) {
  auto* self = static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w));
  for (int i = 0; i < count; ++i) self->dropped_.emplace_back(paths[i]);
}

void GlfwWindow::onScroll(GLFWwindow* w, double, double dy) {
  static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w))->scroll_ += dy;
}

}  // namespace spt::viewer
