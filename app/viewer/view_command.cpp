// spt view: the command line of the interactive viewer (the window is app/viewer/viewer_app.h).
#include "app/viewer/view_command.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "app/spt/commands.h"
#include "app/viewer/viewer_app.h"
#include "engine/io/presets.h"

namespace spt::cli {

namespace {

struct ViewArgs {
  std::string preset, params, mode = "binary", size = "1280x720", origin = "0,0", scale = "1", threshold, chi = "1",
                              epsilon = "0.02", seed = "1", labels = "1", exemplar, structure, script, stats,
                              cacheMiB = "512", budgetMs = "0";
  bool vsync = false, hidePanels = false;
};

const char* kFooter = R"(
Mouse and keys:
  left drag, arrow keys   pan (the content follows the mouse)
  wheel, + / -            zoom about the cursor (1/8 to 64 world units per pixel; 4 steps per octave)
  1 .. 7                  modes: field, binary, distance, labels, guidance, chi, texture
  H                       hide / show every panel (the view alone)
  Home                    back to the origin at scale 1
  Ctrl+C                  copy (and print) the spt render / spt synth command of the current view
  drop files              .txt = a parameter file; *structure*/*binary* images = the exemplar's
                          structure; other images = the exemplar
Script actions (--script FILE, one per line; '#' comments):
  wait-idle [TIMEOUT_MS] | wait-frames N | sleep MS | drag DX DY [FRAMES] | drag-for DX DY MS |
  zoom FACTOR X Y | set NAME VALUE | screenshot PATH | screenshot-window PATH | resize W H | minimize | restore |
  panels on|off | drop PATH... | export PATH W H [SCALE] | wait-export | print-command | mark NAME | quit
  set NAME: threshold, chi, epsilon, labels, seed, mode, preset, params, exemplar, structure, p0..p27
  or a parameter by name with '_' for spaces (jittering, window_shape, ...).
--stats FILE: one JSON object per line: per frame {"frame", "t_ms", "frame_ms", "tiles_pending",
  "tiles_done", "cache_hits", "unfilled_ms", "complete"}; per set {"event": NAME, "latency_ms"}
  (until the view shows the change completely; NAME:preview until all of it shows the new content);
  {"error": MESSAGE, "frame"} per error shown; frames of a minimized window are {"frame", "t_ms",
  "frame_ms", "minimized": true}.)";

void runView(const ViewArgs& a, const Globals& g) {
  viewer::ViewerOptions o;
  if (!a.params.empty()) o.paramsFile = a.params;
  if (!a.preset.empty()) {
    if (!io::findPreset(a.preset)) throw InputError(unknownPresetMessage(a.preset));
    o.preset = a.preset;
  }
  const auto mode = viewer::parseMode(a.mode);
  if (!mode) throw InputError("--mode '" + a.mode + "': must be field, binary, distance, labels, guidance, chi or texture");
  o.mode = *mode;
  const Size2 size = parseSize(a.size, "--size");
  if (size.width > 16384 || size.height > 16384) throw InputError("--size " + a.size + ": at most 16384x16384");
  o.width = size.width;
  o.height = size.height;
  const Vec2d origin = parsePair(a.origin, "--origin");
  if (std::abs(origin.x) > 1e15 || std::abs(origin.y) > 1e15) throw InputError("--origin " + a.origin + ": within ±1e15");
  o.originX = origin.x;
  o.originY = origin.y;
  o.scale = parseNumber(a.scale, "--scale", viewer::ViewCamera::kMinScale, viewer::ViewCamera::kMaxScale);
  if (!a.threshold.empty()) o.threshold = parseNumber(a.threshold, "--threshold", 0.0, 1.0);
  o.chi = parseNumber(a.chi, "--chi", 0.0, 1.0);
  o.epsilon = parseNumber(a.epsilon, "--epsilon", 0.0, 0.5);
  const double seed = parseNumber(a.seed, "--seed", 0, 4294967295.0);
  if (seed != std::floor(seed)) throw InputError("--seed " + a.seed + ": must be an integer");
  o.seed = uint32_t(seed);
  o.labels = int(parseNumber(a.labels, "--labels", 1, 256));
  o.exemplar = a.exemplar;
  o.structure = a.structure;
  o.script = a.script;
  o.stats = a.stats;
  o.cacheMiB = size_t(parseNumber(a.cacheMiB, "--cache-mib", 16, 1 << 20));
  o.budgetMs = parseNumber(a.budgetMs, "--budget-ms", 0, 1000);
  o.vsync = a.vsync;
  o.hidePanels = a.hidePanels;
  o.context = contextOptions(g);
  int code = 0;
  try {
    viewer::ViewerApp app(o);
    code = app.run();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());  // a bad script or file: one line, exit code 2
  }
  if (code != 0) std::exit(code);
}

}  // namespace

void addViewCommand(CLI::App& app, Globals& g) {
  auto a = std::make_shared<ViewArgs>();
  auto* cmd = app.add_subcommand("view", "Interactive viewer: pan, zoom and edit the infinite structure and texture (GLFW + Dear ImGui)");
  cmd->footer(kFooter);
  auto* p = cmd->add_option("--params", a->params, "PPTBF parameter file (the published two-line format)");
  auto* q = cmd->add_option("--preset", a->preset, "A published structure (default cells/stones_seg_scrop; spt presets list)");
  p->excludes(q);
  cmd->add_option("--mode", a->mode, "field, binary, distance, labels, guidance, chi or texture")->capture_default_str();
  cmd->add_option("--size", a->size, "Window size WxH in pixels")->capture_default_str();
  cmd->add_option("--origin", a->origin, "World position X,Y of the view's bottom-left pixel (y up; spt render's units)")
      ->capture_default_str();
  cmd->add_option("--scale", a->scale, "World units per screen pixel (1/8 .. 64)")->capture_default_str();
  cmd->add_option("--threshold", a->threshold, "Override the file's threshold (foreground fraction in [0,1])");
  cmd->add_option("--chi", a->chi, "Guidance weight chi in [0,1] outside the epsilon band")->capture_default_str();
  cmd->add_option("--epsilon", a->epsilon, "Half-width of the chi band around the threshold (0..0.5)")->capture_default_str();
  cmd->add_option("--labels", a->labels, "Label count N (1..256) of the labels and guidance modes")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Synthesis seed (texture mode)")->capture_default_str();
  cmd->add_option("--exemplar", a->exemplar, "Exemplar colour image (texture mode)");
  cmd->add_option("--structure", a->structure, "The exemplar's binary structure (texture mode)");
  cmd->add_option("--script", a->script, "Run one action per line (see below), e.g. for tests and screenshots");
  cmd->add_option("--stats", a->stats, "Write per-frame and per-change statistics (JSON lines)");
  cmd->add_option("--cache-mib", a->cacheMiB, "Device memory budget of the tile cache in MiB")->capture_default_str();
  cmd->add_option("--budget-ms", a->budgetMs, "Device work per frame in ms (0 = automatic: 18 while interacting, 100 otherwise on a CPU device)")
      ->capture_default_str();
  cmd->add_flag("--vsync", a->vsync, "Present with vertical sync (FIFO)");
  cmd->add_flag("--hide-panels", a->hidePanels, "Start with every panel hidden (the H key)");
  cmd->callback([a, &g] { runView(*a, g); });
}

}  // namespace spt::cli
