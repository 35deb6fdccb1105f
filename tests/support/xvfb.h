#pragma once
// A private X server (Xvfb) for tests that open windows: started once per test process on a free
// display (Xvfb -displayfd), DISPLAY set for the children, stopped at exit.
#include <string>

namespace spt::test {

// Starts Xvfb (if not already) and sets DISPLAY; returns "" or a one-line reason it could not.
std::string ensureXvfb(int width = 1920, int height = 1200);
void stopXvfb();

}  // namespace spt::test
