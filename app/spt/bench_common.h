#pragma once
// Shared by the bench subcommands: medians, a JSON report written atomically, size lists.
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"

namespace spt::cli {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// CPU time of this process (all its threads), ms. On lavapipe the device's work is this
// process's CPU work, and unlike wall or device time it does not count the time a shared machine
// gave to other guests.
inline double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

inline double nowMs() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

// "256,512" → {256, 512}; each in [lo, hi]; InputError naming `what` otherwise.
std::vector<int> parseIntList(const std::string& text, const std::string& what, int lo, int hi);
// "a,b,c" → {"a","b","c"} (empty items rejected).
std::vector<std::string> parseNameList(const std::string& text, const std::string& what);
// The published presets called `names` (InputError with suggestions for an unknown one).
std::vector<pptbf::Params> loadPresets(const std::vector<std::string>& names);
// Writes the report atomically (pretty JSON).
void writeJsonReport(const std::string& path, const nlohmann::json& report);

}  // namespace spt::cli
