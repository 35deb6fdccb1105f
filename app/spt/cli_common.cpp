#include "app/spt/cli_common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace spt::cli {

namespace {
bool parseInt(const std::string& s, long& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtol(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}
bool parseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(out);
}
}  // namespace

Size2 parseSize(const std::string& text, const std::string& what) {
  const size_t x = text.find_first_of("xX");
  long w = 0, h = 0;
  if (x == std::string::npos || !parseInt(text.substr(0, x), w) || !parseInt(text.substr(x + 1), h))
    throw InputError(what + " '" + text + "': expected WIDTHxHEIGHT, e.g. 400x400");
  if (w < 1 || h < 1 || w > 65536 || h > 65536)
    throw InputError(what + " '" + text + "': width and height must be integers in 1..65536");
  return {int(w), int(h)};
}

Vec2d parsePair(const std::string& text, const std::string& what) {
  const size_t c = text.find(',');
  double a = 0, b = 0;
  if (c == std::string::npos || !parseDouble(text.substr(0, c), a) || !parseDouble(text.substr(c + 1), b))
    throw InputError(what + " '" + text + "': expected X,Y with two finite numbers, e.g. 0,0");
  if (std::fabs(a) > 1e15 || std::fabs(b) > 1e15)
    throw InputError(what + " '" + text + "': coordinates must lie in [-1e15, 1e15]");
  return {a, b};
}

double parseNumber(const std::string& text, const std::string& what, double lo, double hi) {
  double v = 0;
  if (!parseDouble(text, v)) throw InputError(what + " '" + text + "': expected a finite number");
  if (v < lo || v > hi)
    throw InputError(what + " = " + text + ": must be in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return v;
}

pptbf::PercentileMode parsePercentileMode(const std::string& text) {
  if (text == "reference") return pptbf::PercentileMode::Reference;
  if (text == "exact") return pptbf::PercentileMode::Exact;
  throw InputError("--percentile '" + text + "': must be reference or exact");
}

void checkMemoryBudget(uint64_t bytes, const std::string& what) {
  const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
  const uint64_t physical = pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : (8ull << 30);
  const uint64_t limit = physical / 2;
  if (bytes > limit) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s needs %.1f GiB of memory, more than the %.1f GiB allowed (half of this machine's RAM); use a smaller --size",
                  what.c_str(), double(bytes) / double(1ull << 30), double(limit) / double(1ull << 30));
    throw InputError(buf);
  }
}

vk::ContextOptions contextOptions(const Globals& g) {
  vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
  if (!g.device.empty()) o.device = g.device;
  if (g.validation) o.validation = true;
  return o;
}

Progress::Progress(std::string label, uint64_t total, bool quiet)
    : label_(std::move(label)), total_(total ? total : 1), enabled_(!quiet && isatty(2)) {}

Progress::~Progress() { finish(); }

void Progress::advance(uint64_t n) {
  done_ += n;
  if (done_ > total_) done_ = total_;
  draw();
}

void Progress::set(uint64_t done) {
  done_ = done > total_ ? total_ : done;
  draw();
}

void Progress::draw() {
  if (!enabled_) return;
  const int percent = int(100 * done_ / total_);
  if (percent == lastPercent_) return;
  lastPercent_ = percent;
  const int width = 30, filled = percent * width / 100;
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), filled,
               "##############################", width - filled, "", percent);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_) return;
  if (lastPercent_ >= 0) std::fprintf(stderr, "\n");
  enabled_ = false;
}

}  // namespace spt::cli
