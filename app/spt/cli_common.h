#pragma once
// Shared pieces of the spt command line: argument parsers with one-line errors, the exit-code
// policy (2 = bad input, 1 = internal/GPU failure), and the Vulkan context options.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "engine/pptbf/normalize.h"
#include "engine/vk/context.h"

namespace spt::cli {

// Bad input from the user: printed as one line, exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Size2 { int width = 0, height = 0; };
struct Vec2d { double x = 0, y = 0; };

// "WxH" with 1 <= W,H <= 65536; `what` names the option in the error.
Size2 parseSize(const std::string& text, const std::string& what);
// "X,Y" as two finite doubles.
Vec2d parsePair(const std::string& text, const std::string& what);
// A finite double in [lo, hi] (inclusive); `what` names the option.
double parseNumber(const std::string& text, const std::string& what, double lo, double hi);

// "reference" | "exact" for --percentile.
pptbf::PercentileMode parsePercentileMode(const std::string& text);

// Refuses a job whose host memory need exceeds what this machine can give, before any work.
void checkMemoryBudget(uint64_t bytes, const std::string& what);

// Global options every subcommand sees.
struct Globals {
  std::string device;    // --device
  bool validation = false;  // --validation
  bool quiet = false;       // --quiet
};
vk::ContextOptions contextOptions(const Globals& g);

// Progress on stderr for long work (a bar on a terminal, nothing when not a terminal or quiet).
class Progress {
 public:
  Progress(std::string label, uint64_t total, bool quiet);
  ~Progress();
  void advance(uint64_t n = 1);
  void set(uint64_t done);
  void finish();

 private:
  void draw();
  std::string label_;
  uint64_t total_, done_ = 0;
  bool enabled_;
  int lastPercent_ = -1;
};

}  // namespace spt::cli
