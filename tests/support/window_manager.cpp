#include "support/window_manager.h"

#include <X11/Xatom.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <poll.h>

#include <atomic>
#include <thread>

namespace spt::test {

namespace {
std::atomic<bool> gRedirectRefused{false};
int onXError(Display*, XErrorEvent* e) {
  // BadAccess on the root's SubstructureRedirect: another manager. Anything else (a window that
  // went away between its event and our request) is expected and ignored.
  if (e->error_code == BadAccess) gRedirectRefused = true;
  return 0;
}
}  // namespace

struct TestWindowManager::State {
  Display* display = nullptr;
  Atom wmState = None, wmChangeState = None;
  std::atomic<bool> stop{false};
  std::atomic<int> iconified{0}, mapped{0};
  std::thread thread;

  void setState(Window w, long state) {
    const long data[2] = {state, long(None)};
    XChangeProperty(display, w, wmState, wmState, 32, PropModeReplace, reinterpret_cast<const unsigned char*>(data), 2);
  }

  void handle(XEvent& ev) {
    switch (ev.type) {
      case MapRequest:
        XMapWindow(display, ev.xmaprequest.window);
        setState(ev.xmaprequest.window, NormalState);
        ++mapped;
        break;
      case ConfigureRequest: {
        const XConfigureRequestEvent& r = ev.xconfigurerequest;
        XWindowChanges c{};
        c.x = r.x;
        c.y = r.y;
        c.width = r.width;
        c.height = r.height;
        c.border_width = r.border_width;
        c.sibling = r.above;
        c.stack_mode = r.detail;
        XConfigureWindow(display, r.window, unsigned(r.value_mask), &c);
        break;
      }
      case ClientMessage:
        if (ev.xclient.message_type == wmChangeState && ev.xclient.format == 32 && ev.xclient.data.l[0] == IconicState) {
          XUnmapWindow(display, ev.xclient.window);
          setState(ev.xclient.window, IconicState);
          ++iconified;
        }
        break;
      default:
        break;
    }
  }

  void loop() {
    pollfd p{ConnectionNumber(display), POLLIN, 0};
    while (!stop) {
      while (XPending(display) > 0) {
        XEvent ev;
        XNextEvent(display, &ev);
        handle(ev);
      }
      XFlush(display);
      poll(&p, 1, 10);
    }
  }
};

std::string TestWindowManager::start() {
  if (s_) return "";
  Display* d = XOpenDisplay(nullptr);
  if (!d) return "the test window manager cannot open the display";
  XSetErrorHandler(onXError);
  gRedirectRefused = false;
  XSelectInput(d, DefaultRootWindow(d), SubstructureRedirectMask | SubstructureNotifyMask);
  XSync(d, False);
  if (gRedirectRefused) {
    XCloseDisplay(d);
    return "another window manager runs on this display";
  }
  s_ = new State;
  s_->display = d;
  s_->wmState = XInternAtom(d, "WM_STATE", False);
  s_->wmChangeState = XInternAtom(d, "WM_CHANGE_STATE", False);
  s_->thread = std::thread([st = s_] { st->loop(); });
  return "";
}

void TestWindowManager::stop() {
  if (!s_) return;
  s_->stop = true;
  s_->thread.join();
  XCloseDisplay(s_->display);
  delete s_;
  s_ = nullptr;
}

int TestWindowManager::iconified() const { return s_ ? s_->iconified.load() : 0; }
int TestWindowManager::mapped() const { return s_ ? s_->mapped.load() : 0; }

}  // namespace spt::test
