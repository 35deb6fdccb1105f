#pragma once
// EstimateRunner: the viewer's "estimate from exemplar" action — `spt estimate` of the
// document's exemplar structure (app/spt/estimate_job.h, the same job and files) on a thread with
// its own Vulkan context, so the window stays interactive. Its parameters and estimate.json are
// saved in the viewer's cache directory; the viewer then loads them as a parameter file and uses
// the estimated scale for the texture.
#include <atomic>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "engine/vk/context.h"
#include "estimator/estimate.h"

namespace spt::viewer {

struct EstimateOutcomeForView {
  bool failed = false;
  std::string message;      // one line: the error, or what was estimated
  std::string paramsFile;   // the estimated parameter file
  double scale = 0;         // world units per exemplar (= texture output) pixel
};

class EstimateRunner {
 public:
  explicit EstimateRunner(vk::ContextOptions options);
  ~EstimateRunner();  // stops a running estimate after its current step and waits for it
  // Refuses (false, `error` set) while another estimate runs.
  bool start(const std::string& structure, const estimator::EstimateOptions& options, std::string& error);
  bool busy() const { return busy_.load(); }
  int step() const { return step_.load(); }
  int steps() const { return steps_.load(); }
  double best() const { return best_.load(); }
  // The finished estimate, once.
  std::optional<EstimateOutcomeForView> take();

 private:
  void run(std::string structure, estimator::EstimateOptions options);
  vk::ContextOptions options_;
  std::thread thread_;
  std::atomic<bool> busy_{false}, cancel_{false};
  std::atomic<int> step_{0}, steps_{0};
  std::atomic<double> best_{0};
  std::mutex mutex_;
  std::optional<EstimateOutcomeForView> result_;
};

// The viewer's cache directory ($XDG_CACHE_HOME/spt/view, else ~/.cache/spt/view, else a temp one).
std::string viewerCacheDirectory();

}  // namespace spt::viewer
