#pragma once
// QuietStderr: a scope in which nothing reaches stderr (for third-party libraries that print).
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace spt::io {

// Silences stderr while it lives: libpng's default error handler prints "libpng error: ..."
// itself (when reading a broken file, or closing a PNG abandoned before its pixel data), and
// a failure must give one line. The reason is not lost: OIIO's geterror() carries it into our
// IoError. Single-threaded use only (it redirects file descriptor 2 of the process).
class QuietStderr {
 public:
  QuietStderr() {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~QuietStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace spt::io
