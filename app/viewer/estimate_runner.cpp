#include "app/viewer/estimate_runner.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "app/spt/estimate_job.h"
#include "engine/io/atomic_file.h"
#include "engine/synthesis/recipe.h"

namespace spt::viewer {
namespace fs = std::filesystem;

std::string viewerCacheDirectory() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const fs::path dir = xdg && *xdg ? fs::path(xdg) / "spt" / "view"
                       : home && *home ? fs::path(home) / ".cache" / "spt" / "view"
                                       : fs::temp_directory_path() / "spt-view";
  std::error_code ec;
  fs::create_directories(dir, ec);
  return dir.string();
}

EstimateRunner::EstimateRunner(vk::ContextOptions options) : options_(std::move(options)) {
  options_.makeSurface = nullptr;  // compute only
  options_.instanceExtensions.clear();
  options_.deviceExtensions.clear();
}

EstimateRunner::~EstimateRunner() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool EstimateRunner::start(const std::string& structure, const estimator::EstimateOptions& options, std::string& error) {
  if (busy_) {
    error = "an estimate is already running";
    return false;
  }
  if (structure.empty()) {
    error = "estimate: load an exemplar structure first (set structure FILE)";
    return false;
  }
  if (thread_.joinable()) thread_.join();
  busy_ = true;
  step_ = 0;
  steps_ = options.iterations;
  best_ = 0;
  thread_ = std::thread([this, structure, options] { run(structure, options); });
  return true;
}

void EstimateRunner::run(std::string structure, estimator::EstimateOptions options) {
  EstimateOutcomeForView out;
  try {
    const estimator::PackedImage s = cli::loadEstimateStructure(structure, true);
    vk::Context ctx(options_);
    const cli::EstimateOutcome e = cli::runEstimateJob(ctx, s, structure, "", options, true, [this](int d, int n, double b) {
      if (cancel_) throw std::runtime_error("cancelled");
      step_ = d;
      steps_ = n;
      best_ = b;
    });
    const std::string text = e.final.params.toText();
    const fs::path dir = fs::path(viewerCacheDirectory()) / ("estimate-" + synthesis::textHash(text));
    fs::create_directories(dir);
    io::writeTextFile(dir / "params.txt", text);
    io::writeTextFile(dir / "estimate.json", e.json.dump(2) + "\n");
    out.paramsFile = (dir / "params.txt").string();
    out.scale = e.final.scale;
    char buf[256];
    std::snprintf(buf, sizeof buf, "estimated: distance %.4f (best database match %.4f), scale %.5g, threshold %.4f -> %s",
                  e.result.best.objective, e.result.bestMatch.objective, e.final.scale, double(e.final.params.threshold),
                  out.paramsFile.c_str());
    out.message = buf;
  } catch (const std::exception& ex) {
    out.failed = true;
    out.message = std::string("estimate: ") + ex.what();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = out;
  }
  busy_ = false;
}

std::optional<EstimateOutcomeForView> EstimateRunner::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<EstimateOutcomeForView> r = std::move(result_);
  result_.reset();
  return r;
}

}  // namespace spt::viewer
