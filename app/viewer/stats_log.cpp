#include "app/viewer/stats_log.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace spt::viewer {

StatsLog::StatsLog(const std::string& path) : file_(std::fopen(path.c_str(), "w")) {
  if (!file_) throw std::invalid_argument("--stats " + path + ": cannot write (" + std::strerror(errno) + ")");
}

StatsLog::~StatsLog() {
  if (file_) std::fclose(file_);
}

void StatsLog::frame(const FrameStats& f) {
  if (f.minimized) {
    const nlohmann::json j = {{"frame", f.frame}, {"t_ms", f.tMs}, {"frame_ms", f.frameMs}, {"minimized", true}};
    std::fprintf(file_, "%s\n", j.dump().c_str());
    std::fflush(file_);
    return;
  }
  const nlohmann::json j = {{"frame", f.frame},
                            {"t_ms", f.tMs},
                            {"frame_ms", f.frameMs},
                            {"tiles_pending", f.tilesPending},
                            {"tiles_done", f.tilesDone},
                            {"cache_hits", f.cacheHits},
                            {"unfilled_ms", f.unfilledMs},
                            {"complete", f.complete},
                            {"wait_ms", f.waitMs},
                            {"present_ms", f.presentMs},
                            {"scheduled_ms", f.scheduledMs},
                            {"phase_ms", f.phaseMs},
                            {"draws", {f.conversions, f.copies, f.resamples}}};
  std::fprintf(file_, "%s\n", j.dump().c_str());
  std::fflush(file_);
}

void StatsLog::event(const std::string& name, double latencyMs) {
  const nlohmann::json j = {{"event", name}, {"latency_ms", latencyMs}};
  std::fprintf(file_, "%s\n", j.dump().c_str());
  std::fflush(file_);
}

void StatsLog::mark(const std::string& name, uint64_t frame) {
  const nlohmann::json j = {{"mark", name}, {"frame", frame}};
  std::fprintf(file_, "%s\n", j.dump().c_str());
  std::fflush(file_);
}

}  // namespace spt::viewer

namespace spt::viewer {

void StatsLog::error(const std::string& message, uint64_t frame) {
  const nlohmann::json j = {{"error", message}, {"frame", frame}};
  std::fprintf(file_, "%s\n", j.dump().c_str());
  std::fflush(file_);
}

}  // namespace spt::viewer
