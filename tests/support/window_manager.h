#pragma once
// A minimal ICCCM window manager on the tests' Xvfb (tests/support/xvfb.h), so that minimizing a
// window really happens there: without a manager, XIconifyWindow (glfwIconifyWindow) is a
// message to nobody and the window stays as it is. This one does what a desktop's manager does
// for the requests the viewer makes:
//   MapRequest                      map the window, WM_STATE = Normal;
//   WM_CHANGE_STATE(Iconic) message unmap the window, WM_STATE = Iconic (GLFW: iconified);
//   ConfigureRequest                apply it as asked (resizes).
// It runs on a thread of the test process with its own X connection, while a test needs it.
#include <string>

namespace spt::test {

class TestWindowManager {
 public:
  // Starts managing the display of $DISPLAY; "" or a one-line reason it could not (another
  // manager is running, no display).
  std::string start();
  void stop();
  ~TestWindowManager() { stop(); }
  // Windows iconified and mapped by request so far (the test checks the manager took part).
  int iconified() const;
  int mapped() const;

 private:
  struct State;
  State* s_ = nullptr;
};

}  // namespace spt::test
