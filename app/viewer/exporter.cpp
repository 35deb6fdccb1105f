#include "app/viewer/exporter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/spt/synth_output.h"
#include "engine/io/atomic_file.h"
#include "engine/io/staged_dir.h"
#include "engine/synthesis/session.h"
#include "engine/io/image_io.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/structure/structure_pipeline.h"

namespace spt::viewer {
namespace fs = std::filesystem;

namespace {
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

bool isExr(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr";
}
}  // namespace

Exporter::Exporter(vk::ContextOptions options) : options_(std::move(options)) {
  options_.makeSurface = nullptr;  // compute only
  options_.instanceExtensions.clear();
  options_.deviceExtensions.clear();
}

Exporter::~Exporter() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool Exporter::start(ExportJob job, std::string& error) {
  if (busy_) {
    error = "an export is already running";
    return false;
  }
  if (job.mode != ViewMode::Texture) {
    if (job.window.width < 1 || job.window.height < 1 || job.window.width > 65536 || job.window.height > 65536 ||
        uint64_t(job.window.width) * job.window.height > (uint64_t(1) << 30)) {
      error = "export " + job.path + ": size " + std::to_string(job.window.width) + "x" +
              std::to_string(job.window.height) + " must be 1..65536 per side and at most 2^30 pixels";
      return false;
    }
    if (!(job.window.scale > 0) || !std::isfinite(job.window.scale)) {
      error = "export " + job.path + ": the scale must be a positive number";
      return false;
    }
  }
  if (job.mode == ViewMode::Texture) {
    if (job.width < 1 || job.height < 1 || uint64_t(job.width) * job.height > (uint64_t(1) << 30)) {
      error = "export " + job.path + ": size " + std::to_string(job.width) + "x" + std::to_string(job.height) +
              " must be 1 to 2^30 pixels";
      return false;
    }
  } else {
    try {
      io::checkWritable(job.path);
    } catch (const std::exception& e) {
      error = e.what();
      return false;
    }
  }
  if (thread_.joinable()) thread_.join();
  busy_ = true;
  cancel_ = false;
  progress_ = 0;
  thread_ = std::thread([this, job = std::move(job)] { run(job); });
  return true;
}

std::optional<std::string> Exporter::takeResult(bool& failed) {
  std::lock_guard<std::mutex> lock(mutex_);
  failed = failed_;
  return std::exchange(result_, std::nullopt);
}

// What `spt synth` does (app/spt/cmd_synth.cpp), on the same engine and the same writers.
void Exporter::runTexture(const ExportJob& job) {
  synthesis::Session::Builder b;
  b.exemplar(job.exemplar).structure(job.structure);
  if (job.paramsSource == "preset") b.preset(job.paramsName);
  else b.params(job.paramsName);
  b.size(job.width, job.height).origin(job.originX, job.originY);
  if (job.threshold) b.threshold(*job.threshold);
  b.chi(job.chi).epsilon(job.epsilon).seed(job.seed);
  synthesis::Recipe recipe = b.recipe();
  std::vector<std::string> names{"coords.exr", "structure.png", "band.png", "recipe.json", "albedo.png", "albedo.exr"};
  std::vector<fs::path> inputs{recipe.exemplar, recipe.structure};
  if (recipe.paramsSource == "file") inputs.push_back(recipe.paramsName);
  io::StagedDirectory out(job.path, names, inputs);
  synthesis::SessionInputs in = synthesis::loadInputs(recipe, false);
  recipe.exemplarHash = in.exemplarHash;
  recipe.structureHash = in.structureHash;
  if (recipe.scaleIsDefault) recipe.scale = synthesis::defaultScale(in.exemplar.width);
  recipe.synth.levels = 0;
  vk::Context ctx(options_);
  synthesis::Session session(ctx, recipe, std::move(in));
  const int band = std::min(recipe.tile, recipe.height);
  if (cancel_) throw Cancelled();
  cli::SynthOutputs files(out, session, recipe.width, band);
  const int tilesX = (recipe.width + recipe.tile - 1) / recipe.tile, tilesY = (recipe.height + recipe.tile - 1) / recipe.tile;
  int done = 0;
  session.runTiled(session.window(), recipe.tile, [&](const synthesis::SessionTile& t) {
    if (cancel_) throw Cancelled();
    files.add(t);
    progress_ = 0.95 * double(++done) / double(tilesX * tilesY);
  });
  files.finish();
  io::writeTextFile(out.file("recipe.json"), recipe.toJson().dump(2) + "\n");
  out.commit();
}

void Exporter::run(ExportJob job) {
  std::string message;
  bool failed = false;
  if (job.mode == ViewMode::Texture) {
    try {
      runTexture(job);
      message = "exported " + std::to_string(job.width) + "x" + std::to_string(job.height) + " texture to " + job.path;
    } catch (const std::exception& e) {
      failed = true;
      message = "export " + job.path + ": " + e.what();
    }
    progress_ = 1.0;
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = message;
    failed_ = failed;
    busy_ = false;
    return;
  }
  try {
    // What `spt render` does for --binary / --field (app/spt/cmd_render.cpp), on the same engine.
    vk::Context ctx(options_);
    pptbf::FieldRenderer renderer(ctx);
    const pptbf::Window& window = job.window;
    const uint64_t pixels = uint64_t(window.width) * uint64_t(window.height);
    pptbf::FieldImage img = renderer.render(job.params, window, false, [&](uint64_t done, uint64_t total) {
      if (cancel_) throw Cancelled();
      progress_ = 0.9 * double(done) / double(std::max<uint64_t>(total, 1));
    });
    const pptbf::FieldImage stats = renderer.render(job.params, structure::referenceStatisticsWindow(), false);
    const pptbf::ThresholdStats st = pptbf::computeThresholdStats(stats.value, job.params.threshold);
    if (job.mode == ViewMode::Field) {
      if (isExr(job.path)) {
        io::writeFloatBottomUp(job.path, window.width, window.height, 1, img.value);
      } else {
        std::vector<uint8_t> bytes(pixels);
        for (uint64_t k = 0; k < pixels; ++k) bytes[k] = pptbf::fieldByte(img.value[k], st);
        io::writeGray8BottomUp(job.path, window.width, window.height, bytes);
      }
    } else {
      std::vector<uint8_t> bytes(pixels);
      for (uint64_t k = 0; k < pixels; ++k) bytes[k] = pptbf::binaryAt(img.value[k], st) ? 255 : 0;
      io::writeGray8BottomUp(job.path, window.width, window.height, bytes);
    }
    message = "exported " + std::to_string(window.width) + "x" + std::to_string(window.height) + " to " + job.path;
  } catch (const std::exception& e) {
    failed = true;
    message = "export " + job.path + ": " + e.what();
  }
  progress_ = 1.0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    result_ = message;
    failed_ = failed;
  }
  busy_ = false;
}

}  // namespace spt::viewer
