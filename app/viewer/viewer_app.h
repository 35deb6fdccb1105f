#pragma once
// ViewerApp: `spt view`, the interactive window on the infinite semi-procedural texture.
// One frame: events and input → the UI and the script → the tiles' device work within the frame's
// compute budget → the view composited from the tile cache → ImGui on top → present. Everything it
// shows comes from the engine's passes (PptbfPass, ThresholdPass / StructurePipeline, the
// Synthesizer of a synthesis::Session); see tile_cache.h, structure_tiles.h, texture_tiles.h.
#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "app/viewer/compositor.h"
#include "app/viewer/view_camera.h"
#include "app/viewer/view_mode.h"
#include "engine/pptbf/params.h"
#include "engine/vk/context.h"
#include "engine/vk/timestamps.h"

namespace spt::viewer {

class GlfwWindow;
class Swapchain;
class ImGuiLayer;
class Compositor;
class TileCache;
class StructureTiles;
class TextureTiles;
class Script;
class StatsLog;
class Panels;
class Exporter;
class EstimateRunner;
class VariantWarmer;
struct ViewPlan;

struct ViewerOptions {
  std::string preset = "cells/stones_seg_scrop";
  std::string paramsFile;  // wins over preset
  ViewMode mode = ViewMode::Binary;
  int width = 1280, height = 720;
  std::string script, stats;
  std::string exemplar, structure;
  double originX = 0, originY = 0, scale = 1;
  std::optional<double> threshold;
  double chi = 1.0, epsilon = 0.02;
  uint32_t seed = 1;
  int labels = 1;
  size_t cacheMiB = 512;
  double budgetMs = 0;  // per-frame compute budget; 0 = automatic (by device)
  bool vsync = false;
  bool hidePanels = false;
  vk::ContextOptions context;
};

// The user's document: what `spt render` / `spt synth` would be given.
struct ViewerDocument {
  std::string paramsSource = "preset";  // "preset" | "file"
  std::string paramsName;               // preset name or file path
  pptbf::Params params{};
  bool paramsEdited = false;            // differs from the preset / file
  std::optional<double> threshold;      // a foreground fraction overriding the file's
  double chi = 1.0, epsilon = 0.02;
  int labels = 1;
  uint32_t seed = 1;
  std::string exemplar, structure;
  int exemplarWidth = 0;
  std::optional<double> scale;          // the texture's scale when estimated (else 400 / exemplar width)
};

class ViewerApp {
 public:
  explicit ViewerApp(const ViewerOptions& options);
  ~ViewerApp();
  // Runs until the window closes or `quit`; returns the process exit code (3 if the validation
  // layer reported errors).
  int run();

  // ---- actions (UI, keys, script) ----
  // Each returns false and reports one line (UI + stderr) on bad input; nothing is changed then.
  bool setMode(ViewMode m);
  bool setPreset(const std::string& name);
  bool setParamsFile(const std::string& path);
  bool setParam(int index, double value);  // p[index], clamped to its range
  bool setThreshold(double t);
  bool setChi(double chi);
  bool setEpsilon(double epsilon);
  bool setLabels(int n);
  bool setSeed(double seed);
  bool setExemplar(const std::string& path);
  bool setStructure(const std::string& path);
  // NAME VALUE from the script or the command line ("threshold", "chi", "mode", a parameter name).
  bool setByName(const std::string& name, const std::string& value);
  void dropFiles(const std::vector<std::string>& paths);
  void pan(double dx, double dy);
  void zoom(double factor, double sx, double sy);
  void requestScreenshot(const std::string& path);
  void requestWindowScreenshot(const std::string& path);  // the view with its panels
  void requestQuit() { quit_ = true; }
  void markStats(const std::string& name);
  void resizeWindow(int w, int h);
  void minimizeWindow();
  void restoreWindow();
  bool saveParams(const std::string& path);
  bool saveRecipe(const std::string& path);
  // The `spt render` / `spt synth` / `spt structure render` command that makes the current view.
  std::string copyCommand(const std::string& outName = "");
  bool startExport(const std::string& path, int width, int height, double scale);
  // "Estimate from exemplar": spt estimate of the exemplar's structure in the background; when it
  // finishes, its parameter file and scale become the document's (iterations < 0: the default).
  bool startEstimate(int iterations = -1);
  void reportError(const std::string& message);
  void reportInfo(const std::string& message);

  // ---- state ----
  const ViewCamera& camera() const { return camera_; }
  ViewCamera& camera() { return camera_; }
  ViewMode mode() const { return mode_; }
  const ViewerDocument& document() const { return doc_; }
  bool viewComplete() const { return viewComplete_; }
  bool idle() const;  // the view is complete and nothing is in flight (an estimate included)
  bool panelsVisible() const { return panelsVisible_; }
  void togglePanels() { panelsVisible_ = !panelsVisible_; }
  double nowMs() const;
  uint64_t frameIndex() const { return frame_; }
  vk::Context& context() { return *ctx_; }
  // The user's device options (for the helper threads' own contexts: thumbnails, exports).
  const vk::ContextOptions& computeContextOptions() const { return options_.context; }
  StructureTiles& structureTiles() { return *structure_; }
  TextureTiles* textureTiles() { return texture_.get(); }
  TileCache& cache() { return *cache_; }
  Exporter& exporter() { return *exporter_; }
  EstimateRunner& estimator() { return *estimator_; }
  struct Message {
    std::string text;
    bool error;
    double atMs;
  };
  const std::deque<Message>& messages() const { return messages_; }
  const std::string& lastError() const { return lastError_; }
  double lastFrameMs() const { return lastFrameMs_; }
  int tilesPending() const { return tilesPending_; }
  // The world position under the mouse (valid when the mouse is over the view).
  bool cursorWorld(double& x, double& y) const;

 private:
  void frame();
  bool viewSettled() const;  // idle() but for a running estimate
  void handleInput();
  void handleResize();
  void schedule(ViewPlan& plan);
  // An edit's previews: the preview threshold (waited for) and every wanted preview, with its
  // binary, in one submission (before the frame's draw).
  std::vector<Tile*> textureJob(Tile& first, const std::vector<TileKey>& pool);
  void schedulePreviews(const ViewPlan& plan);
  void render(ViewPlan& plan, const std::function<void()>& afterSubmit = {});
  void applyParams(const pptbf::Params& p, bool edited);
  void markEvent(const std::string& name, bool withPreview);
  void updateEvents(bool complete, bool covered, double shownMs);  // shownMs: when this frame was presented
  void updateTexture();
  // The parameter file commands and the texture session read: the preset / file, or (edited)
  // the current set saved in the cache directory.
  std::pair<std::string, std::string> paramsForCommands();
  double budgetMs() const;

  ViewerOptions options_;
  ViewerDocument doc_;
  std::unique_ptr<GlfwWindow> window_;
  std::unique_ptr<vk::Context> ctx_;
  std::unique_ptr<Swapchain> swapchain_;
  std::unique_ptr<ImGuiLayer> imgui_;
  std::unique_ptr<Compositor> compositor_;
  std::unique_ptr<TileCache> cache_;
  std::unique_ptr<StructureTiles> structure_;
  std::unique_ptr<TextureTiles> texture_;
  std::unique_ptr<Script> script_;
  std::unique_ptr<StatsLog> stats_;
  std::unique_ptr<Panels> panels_;
  std::unique_ptr<Exporter> exporter_;
  std::unique_ptr<EstimateRunner> estimator_;
  std::unique_ptr<VariantWarmer> warmer_;
  ViewCamera camera_;
  ViewMode mode_ = ViewMode::Binary;
  bool quit_ = false, panelsVisible_ = true, viewComplete_ = false, swapchainStale_ = false;
  bool interacting_ = false;
  bool generalUntilWarm_ = false;  // the PPTBF pass runs the general shader until the warmer is done
  double lastInteractionMs_ = -1e9;
  uint64_t frame_ = 0;
  std::chrono::steady_clock::time_point start_;
  double lastFrameStartMs_ = 0, lastFrameMs_ = 0;
  int tilesPending_ = 0;
  uint64_t tilesDone_ = 0;
  std::map<uint64_t, bool> completeSerials_;  // tiles counted as done (by serial)
  std::vector<std::string> screenshotPaths_, windowShotPaths_;
  std::deque<Message> messages_;
  std::string lastError_;
  struct PendingEvent {
    std::string name;
    double startMs;
    bool preview;  // also report when the view is first covered by the new content
  };
  std::vector<PendingEvent> events_;
  std::map<std::pair<int64_t, int64_t>, double> uncoveredSince_;  // per visible tile position
  double unfilledMs_ = 0;
  double waitMs_ = 0, presentMs_ = 0, scheduledMs_ = 0;  // of the last frame (stats)
  double presentedAtMs_ = -1;  // when the last frame was presented (nowMs); -1 before the first
  std::array<double, 4> framePhaseMs_{};  // device: clear, draws, copy, ImGui
  // Last frame's draws per view position, for incremental frames (same camera: only positions
  // whose draws changed are drawn again).
  ViewCamera lastDrawnCamera_{};
  ViewMode lastDrawnMode_ = ViewMode::Binary;
  std::map<std::tuple<int, int, int64_t, int64_t>, std::vector<TileDraw>> lastDraws_;
  bool haveLastDraws_ = false;
  std::unique_ptr<vk::Timestamps> frameTimestamps_;
  bool dragging_ = false;
  double dragX_ = 0, dragY_ = 0;
};

}  // namespace spt::viewer
