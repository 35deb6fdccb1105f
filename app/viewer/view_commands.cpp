// ViewerApp's bridges to the command line: the `spt render` / `spt structure render` / `spt synth`
// command of the current view, the recipe of texture mode, and exports in the background.
#include <charconv>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/viewer/estimate_runner.h"
#include "app/viewer/exporter.h"
#include "app/viewer/structure_tiles.h"
#include "app/viewer/texture_tiles.h"
#include "app/viewer/viewer_app.h"
#include "engine/io/atomic_file.h"
#include "engine/synthesis/recipe.h"

namespace spt::viewer {
namespace fs = std::filesystem;

namespace {
// The shortest decimal that reads back as the same double.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
std::string shellQuoted(const std::string& s) {
  if (s.find_first_of(" '\"\\$`") == std::string::npos) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

std::string ViewerApp::copyCommand(const std::string& outName) {
  const auto [source, name] = paramsForCommands();
  const std::string params = source == "preset" ? "--preset " + name : "--params " + shellQuoted(name);
  const std::string threshold = doc_.threshold ? " --threshold " + num(*doc_.threshold) : "";
  const ViewCamera& c = camera_;
  const std::string size = std::to_string(c.width) + "x" + std::to_string(c.height);
  if (mode_ == ViewMode::Texture) {
    // spt synth's window is in output pixels of its scale s0; the view shows it at c.scale.
    const double s0 = texture_->scale();
    const int w = int(std::ceil(c.width * c.scale / s0)), h = int(std::ceil(c.height * c.scale / s0));
    return "spt synth --exemplar " + shellQuoted(doc_.exemplar) + " --structure " + shellQuoted(doc_.structure) + " " + params +
           " --size " + std::to_string(w) + "x" + std::to_string(h) + " --origin " + num(std::round(c.ox / s0)) + "," +
           num(std::round(c.oy / s0)) + " --scale " + num(s0) + threshold + " --chi " + num(doc_.chi) + " --epsilon " +
           num(doc_.epsilon) + " --seed " + std::to_string(doc_.seed) + " --out " +
           shellQuoted(outName.empty() ? "view_synth" : outName);
  }
  const std::string window = " --size " + size + " --origin " + num(c.ox) + "," + num(c.oy) + " --scale " + num(c.scale);
  if (mode_ == ViewMode::Field || mode_ == ViewMode::Binary)
    return "spt render " + params + window + threshold + (mode_ == ViewMode::Field ? " --field " : " --binary ") +
           shellQuoted(outName.empty() ? "view.png" : outName);
  return "spt structure render " + params + window + threshold + " --labels-count " + std::to_string(doc_.labels) +
         " --chi " + num(doc_.chi) + " --epsilon " + num(doc_.epsilon) + " --out " +
         shellQuoted(outName.empty() ? "view_structure" : outName);
}

bool ViewerApp::saveRecipe(const std::string& path) {
  const synthesis::Session* s = texture_->session();
  if (!s || !texture_->ready()) {
    reportError("save recipe " + path + ": texture mode is not ready (exemplar and structure, then wait for the analysis)");
    return false;
  }
  try {
    synthesis::Recipe r = s->recipe();
    const double s0 = texture_->scale();
    r.width = int(std::ceil(camera_.width * camera_.scale / s0));
    r.height = int(std::ceil(camera_.height * camera_.scale / s0));
    r.originX = int(std::round(camera_.ox / s0));
    r.originY = int(std::round(camera_.oy / s0));
    io::writeTextFile(path, r.toJson().dump(2) + "\n");
    reportInfo("saved " + path + " (spt synth --recipe " + path + " --out DIR)");
    return true;
  } catch (const std::exception& e) {
    reportError(e.what());
    return false;
  }
}

bool ViewerApp::startEstimate(int iterations) {
  estimator::EstimateOptions o;
  if (iterations >= 0) o.iterations = iterations;
  o.timeBudget = 55;
  o.seed = doc_.seed;
  std::string error;
  if (!estimator_->start(doc_.structure, o, error)) {
    reportError(error);
    return false;
  }
  reportInfo("estimating the parameters of " + doc_.structure + " in the background");
  return true;
}

bool ViewerApp::startExport(const std::string& path, int width, int height, double scale) {
  ExportJob job;
  job.path = path;
  job.mode = mode_;
  if (!std::isfinite(scale) || scale <= 0) {
    reportError("export " + path + ": the scale must be a positive number");
    return false;
  }
  if (mode_ == ViewMode::Texture) {
    if (!texture_->configured()) {
      reportError("export " + path + ": texture mode needs an exemplar and a structure");
      return false;
    }
    const double s0 = texture_->scale();
    const auto [source, name] = paramsForCommands();
    job.exemplar = doc_.exemplar;
    job.structure = doc_.structure;
    job.paramsSource = source;
    job.paramsName = name;
    job.threshold = doc_.threshold;
    job.chi = doc_.chi;
    job.epsilon = doc_.epsilon;
    job.seed = doc_.seed;
    job.width = width;
    job.height = height;
    // The same top-left output pixel as the view (the export may be larger).
    job.originX = int(std::round(camera_.ox / s0));
    job.originY = int(std::round((camera_.oy + camera_.height * camera_.scale) / s0)) - height;
  } else {
    job.params = doc_.params;
    job.params.threshold = float(structure_->foregroundFraction());
    // The same top-left world point as the view, `scale` world units per pixel.
    const double top = camera_.oy + camera_.height * camera_.scale;
    job.window = pptbf::Window{camera_.ox, std::round((top - height * scale) / scale) * scale, scale, width, height};
  }
  std::string error;
  if (!exporter_->start(std::move(job), error)) {
    reportError(error);
    return false;
  }
  reportInfo("exporting " + std::to_string(width) + "x" + std::to_string(height) + " to " + path);
  return true;
}

}  // namespace spt::viewer
