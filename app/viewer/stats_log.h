#pragma once
// StatsLog: `spt view --stats FILE`, one JSON object per line — per frame
//   {"frame", "t_ms", "frame_ms", "tiles_pending", "tiles_done", "cache_hits", "unfilled_ms", "complete"}
// (and "minimized": true for frames of a minimized window, which draw nothing)
// and per `set` (or UI edit) {"event": NAME, "latency_ms"}: the time until a frame presented the
// change completely ("NAME:preview": until every part of the view showed the new content at least
// as a coarse preview).
#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace spt::viewer {

struct FrameStats {
  uint64_t frame = 0;
  double tMs = 0, frameMs = 0;
  int tilesPending = 0;
  uint64_t tilesDone = 0;
  int cacheHits = 0;
  double unfilledMs = 0;
  bool complete = false;
  double waitMs = 0, presentMs = 0;  // host waits for the frame's sequence and for present
  double scheduledMs = 0;            // estimated device ms of the work submitted this frame
  std::array<double, 4> phaseMs{};   // the frame's own device time: clear + conversions, draws, copy, ImGui
  int conversions = 0, copies = 0, resamples = 0;  // the compositor's work this frame
  bool minimized = false;  // the window was minimized (or 0×0): nothing drawn or presented
};

class StatsLog {
 public:
  explicit StatsLog(const std::string& path);  // throws std::invalid_argument if it cannot be written
  ~StatsLog();
  StatsLog(const StatsLog&) = delete;
  StatsLog& operator=(const StatsLog&) = delete;
  void frame(const FrameStats& f);
  void event(const std::string& name, double latencyMs);
  // {"mark": NAME, "frame"}: where a script phase starts (benchmarks cut the frames by it).
  void mark(const std::string& name, uint64_t frame);
  // {"error": MESSAGE, "frame"}: a message the window showed (and stderr got) as an error.
  void error(const std::string& message, uint64_t frame);

 private:
  std::FILE* file_ = nullptr;
};

}  // namespace spt::viewer
