#include "support/xvfb.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace spt::test {
namespace {
pid_t gPid = -1;
std::string gDisplay;
}  // namespace

std::string ensureXvfb(int width, int height) {
  if (gPid > 0) return "";
  int fds[2];
  if (pipe(fds) != 0) return "pipe failed";
  const std::string screen = std::to_string(width) + "x" + std::to_string(height) + "x24";
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const std::string fd = std::to_string(fds[1]);
    execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(), "-nolisten", "tcp", "-noreset",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  // Xvfb writes the display number it chose once it accepts connections.
  std::string number;
  char c;
  while (read(fds[0], &c, 1) == 1 && c != '\n') number += c;
  close(fds[0]);
  if (number.empty()) {
    int status = 0;
    waitpid(pid, &status, 0);
    return "Xvfb did not start (install xvfb; scripts/bootstrap.sh does)";
  }
  gPid = pid;
  gDisplay = ":" + number;
  setenv("DISPLAY", gDisplay.c_str(), 1);
  std::atexit(stopXvfb);
  return "";
}

void stopXvfb() {
  if (gPid <= 0) return;
  kill(gPid, SIGTERM);
  int status = 0;
  waitpid(gPid, &status, 0);
  gPid = -1;
}

}  // namespace spt::test
