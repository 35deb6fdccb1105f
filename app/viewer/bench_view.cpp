// spt bench view: the viewer's targets (issue 14 item 7), each measured by running the viewer
// itself (a window: run under a display, e.g. xvfb-run) on a fixed script and reading its --stats:
//   structure run (binary mode, --preset, 1280×720): first_view_ms, pan_cached_p50/p95_ms,
//     pan_new_p95_ms + unfilled_max_ms (a 600 px/s drag into unseen plane), threshold_latency_ms,
//     param_preview_ms / param_full_ms (a float and an integer parameter that selects another
//     specialized PPTBF variant), chi_latency_ms (guidance mode);
//   texture run (texture mode, the asphalt exemplar): texture_first_view_ms, texture_pan_p95_ms.
// Each script runs once to warm the pipeline cache (unless --no-warmup), then once measured.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <unistd.h>

#include "app/spt/bench_common.h"
#include "app/spt/commands.h"
#include "app/viewer/view_command.h"
#include "app/viewer/viewer_app.h"
#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"

namespace spt::cli {
namespace fs = std::filesystem;

namespace {

struct BenchViewArgs {
  std::string preset = "cells/stones_seg_scrop";
  std::string exemplarDir = "tests/data/exemplars/asphalt";
  std::string size = "1280x720";
  std::string json, keep;
  bool noWarmup = false, noTexture = false;
};

struct Run {
  std::vector<nlohmann::json> frames;
  std::map<std::string, uint64_t> marks;
  std::vector<std::pair<std::string, double>> events;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double k = p * double(v.size() - 1);
  const size_t i = size_t(std::floor(k));
  const double f = k - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

Run runScript(viewer::ViewerOptions o, const std::string& script, const fs::path& dir, const std::string& name) {
  const fs::path s = dir / (name + ".script"), st = dir / (name + ".jsonl");
  std::ofstream(s) << script;
  o.script = s.string();
  o.stats = st.string();
  {
    viewer::ViewerApp app(o);
    const int code = app.run();
    if (code != 0) throw std::runtime_error("bench view: the " + name + " run ended with code " + std::to_string(code));
  }
  Run r;
  std::ifstream in(st);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("mark")) r.marks[j["mark"]] = j["frame"];
    else if (j.contains("event")) r.events.emplace_back(j["event"], j["latency_ms"]);
    else if (!j.contains("error") && !j.value("minimized", false)) r.frames.push_back(j);
  }
  return r;
}

// frame_ms of the frames in [mark a, mark b).
std::vector<double> frameTimes(const Run& r, const std::string& a, const std::string& b, const char* field = "frame_ms") {
  std::vector<double> v;
  const uint64_t f0 = r.marks.at(a), f1 = r.marks.at(b);
  for (const auto& f : r.frames) {
    const uint64_t n = f["frame"];
    if (n > f0 && n <= f1) v.push_back(f[field]);  // frame_ms of frame n is the interval ending at it
  }
  return v;
}

double firstCompleteMs(const Run& r) {
  for (const auto& f : r.frames)
    if (f["complete"]) return f["t_ms"];
  return NAN;
}

std::vector<double> eventLatencies(const Run& r, const std::string& name) {
  std::vector<double> v;
  for (const auto& [n, ms] : r.events)
    if (n == name) v.push_back(ms);
  return v;
}

const char* kStructureScript = R"(mark first
wait-idle 120000
drag -400 0 20
wait-idle 60000
drag 400 0 20
wait-idle 60000
mark pan_cached
drag -400 0 40
drag 400 0 40
mark pan_cached_end
wait-idle 60000
mark pan_new
drag-for -6000 0 10000
mark pan_new_end
wait-idle 120000
set threshold 0.5
wait-idle 60000
set threshold 0.7
wait-idle 60000
set threshold 0.618103
wait-idle 60000
set jittering 0.7
wait-idle 60000
set jittering 0.855492
wait-idle 60000
set feature_bombing 2
wait-idle 60000
set feature_bombing 1
wait-idle 60000
set mode guidance
wait-idle 120000
set chi 0.5
wait-idle 60000
set chi 0.8
wait-idle 60000
set chi 1
wait-idle 60000
quit
)";

const char* kTextureScript = R"(mark first
wait-idle 600000
mark pan
drag-for -1800 0 3000
mark pan_end
quit
)";

void runBenchView(const BenchViewArgs& a, const Globals& g) {
  if (!io::findPreset(a.preset)) throw InputError(unknownPresetMessage(a.preset));
  const Size2 size = parseSize(a.size, "--size");
  if (!a.json.empty()) io::checkWritable(a.json);
  const fs::path ex = fs::path(a.exemplarDir);
  if (!a.noTexture)
    for (const char* f : {"exemplar.png", "structure.png", "pptbf_params.txt"})
      if (!fs::exists(ex / f))
        throw InputError("--exemplar-dir " + a.exemplarDir + ": no " + f + " (run from the repository root, or give the directory)");
  const fs::path dir = fs::temp_directory_path() / ("spt-bench-view-" + std::to_string(::getpid()));
  fs::create_directories(dir);

  viewer::ViewerOptions base;
  base.width = size.width;
  base.height = size.height;
  base.context = contextOptions(g);
  base.hidePanels = false;
  viewer::ViewerOptions st = base;
  st.preset = a.preset;
  viewer::ViewerOptions tx = base;
  tx.paramsFile = (ex / "pptbf_params.txt").string();
  tx.exemplar = (ex / "exemplar.png").string();
  tx.structure = (ex / "structure.png").string();
  tx.mode = viewer::ViewMode::Texture;

  if (!a.noWarmup) {
    std::fprintf(stderr, "bench view: warm-up runs (pipeline cache)...\n");
    runScript(st, kStructureScript, dir, "warm_structure");
    if (!a.noTexture) runScript(tx, kTextureScript, dir, "warm_texture");
  }
  std::fprintf(stderr, "bench view: measured runs...\n");
  const Run s = runScript(st, kStructureScript, dir, "structure");
  nlohmann::json m;
  m["first_view_ms"] = firstCompleteMs(s);
  const auto cached = frameTimes(s, "pan_cached", "pan_cached_end");
  m["pan_cached_p50_ms"] = percentile(cached, 0.5);
  m["pan_cached_p95_ms"] = percentile(cached, 0.95);
  const auto panNew = frameTimes(s, "pan_new", "pan_new_end");
  m["pan_new_p95_ms"] = percentile(panNew, 0.95);
  const auto unfilled = frameTimes(s, "pan_new", "pan_new_end", "unfilled_ms");
  m["unfilled_max_ms"] = unfilled.empty() ? NAN : *std::max_element(unfilled.begin(), unfilled.end());
  m["threshold_latency_ms"] = median(eventLatencies(s, "threshold"));
  m["chi_latency_ms"] = median(eventLatencies(s, "chi"));
  const double floatPreview = median(eventLatencies(s, "jittering:preview")),
               intPreview = median(eventLatencies(s, "feature bombing:preview"));
  const double floatFull = median(eventLatencies(s, "jittering")), intFull = median(eventLatencies(s, "feature bombing"));
  m["param_preview_ms"] = std::max(floatPreview, intPreview);
  m["param_full_ms"] = std::max(floatFull, intFull);
  m["param_preview_float_ms"] = floatPreview;
  m["param_preview_integer_ms"] = intPreview;
  m["param_full_float_ms"] = floatFull;
  m["param_full_integer_ms"] = intFull;
  if (!a.noTexture) {
    const Run t = runScript(tx, kTextureScript, dir, "texture");
    m["texture_first_view_ms"] = firstCompleteMs(t);
    m["texture_pan_p95_ms"] = percentile(frameTimes(t, "pan", "pan_end"), 0.95);
  }
  if (!a.keep.empty()) {
    std::error_code ec;
    fs::create_directories(a.keep, ec);
    for (const char* n : {"structure.jsonl", "texture.jsonl"})
      if (fs::exists(dir / n)) fs::copy_file(dir / n, fs::path(a.keep) / n, fs::copy_options::overwrite_existing, ec);
  }
  fs::remove_all(dir);

  struct Target {
    const char* name;
    double limit;
  };
  const Target targets[] = {{"first_view_ms", 1000},        {"pan_cached_p50_ms", 16},    {"pan_cached_p95_ms", 33},
                            {"pan_new_p95_ms", 50},         {"unfilled_max_ms", 250},     {"threshold_latency_ms", 100},
                            {"chi_latency_ms", 100},        {"param_preview_ms", 150},    {"param_full_ms", 1500},
                            {"texture_first_view_ms", 6000}, {"texture_pan_p95_ms", 50}};
  std::printf("%-24s %10s %8s %s\n", "metric", "measured", "target", "");
  for (const Target& t : targets) {
    if (!m.contains(t.name)) continue;
    const double v = m[t.name];
    std::printf("%-24s %10.1f %8.0f %s\n", t.name, v, t.limit, v <= t.limit ? "met" : "MISSED");
  }
  std::string load = "?";
  if (std::ifstream f{"/proc/loadavg"}) {  // the 1, 5 and 15 minute averages only
    double l1 = 0, l5 = 0, l15 = 0;
    if (f >> l1 >> l5 >> l15) {
      char b[64];
      std::snprintf(b, sizeof b, "%.2f %.2f %.2f", l1, l5, l15);
      load = b;
    }
  }
  std::printf("(%s, %dx%d, load average %s)\n", a.preset.c_str(), size.width, size.height, load.c_str());
  m["size"] = a.size;
  m["preset"] = a.preset;
  m["load_average"] = load;
  if (!a.json.empty()) writeJsonReport(a.json, m);
}

}  // namespace

void addBenchView(CLI::App& bench, Globals& g) {
  auto a = std::make_shared<BenchViewArgs>();
  auto* cmd = bench.add_subcommand("view", "The viewer's interactive targets from fixed scripts (needs a display: xvfb-run)");
  cmd->add_option("--preset", a->preset, "Structure of the structure run")->capture_default_str();
  cmd->add_option("--exemplar-dir", a->exemplarDir, "Directory with exemplar.png, structure.png, pptbf_params.txt")
      ->capture_default_str();
  cmd->add_option("--size", a->size, "Window size")->capture_default_str();
  cmd->add_option("--json", a->json, "Write the metrics as JSON");
  cmd->add_flag("--no-warmup", a->noWarmup, "Skip the warm-up runs");
  cmd->add_option("--keep-stats", a->keep, "Keep the runs' --stats files in this directory");
  cmd->add_flag("--no-texture", a->noTexture, "Skip the texture run");
  cmd->callback([a, &g] { runBenchView(*a, g); });
}

}  // namespace spt::cli
