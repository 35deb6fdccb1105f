#include "app/viewer/viewer_app.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "app/viewer/compositor.h"
#include "app/viewer/estimate_runner.h"
#include "app/viewer/exporter.h"
#include "app/viewer/glfw_window.h"
#include "app/viewer/imgui_layer.h"
#include "app/viewer/panels.h"
#include "app/viewer/script.h"
#include "app/viewer/stats_log.h"
#include "app/viewer/structure_tiles.h"
#include "app/viewer/swapchain.h"
#include "app/viewer/texture_tiles.h"
#include "app/viewer/tile_cache.h"
#include "app/viewer/variant_warmer.h"
#include "app/viewer/view_planner.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/presets.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/synthesis/recipe.h"
#include "engine/vk/check.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamps.h"

namespace spt::viewer {
namespace fs = std::filesystem;

namespace {

std::string iniPath() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir = xdg && *xdg ? fs::path(xdg) / "spt" : home && *home ? fs::path(home) / ".config" / "spt" : fs::path();
  if (dir.empty()) return "";
  std::error_code ec;
  fs::create_directories(dir, ec);
  return ec ? "" : (dir / "view_imgui.ini").string();
}

}  // namespace


ViewerApp::ViewerApp(const ViewerOptions& o) : options_(o), start_(std::chrono::steady_clock::now()) {
  // Everything the user typed is checked before the window opens.
  if (!o.script.empty()) script_ = std::make_unique<Script>(Script::load(o.script));
  if (o.paramsFile.empty()) {
    const io::PresetEntry* e = io::findPreset(o.preset);
    if (!e) throw std::invalid_argument("--preset '" + o.preset + "': unknown (spt presets list)");
    doc_.paramsSource = "preset";
    doc_.paramsName = e->name;
    doc_.params = pptbf::parseParams(e->text, "preset " + std::string(e->name));
  } else {
    doc_.paramsSource = "file";
    doc_.paramsName = fs::absolute(o.paramsFile).lexically_normal().string();
    doc_.params = pptbf::loadParams(o.paramsFile);
  }
  doc_.threshold = o.threshold;
  doc_.chi = o.chi;
  doc_.epsilon = o.epsilon;
  doc_.labels = o.labels;
  doc_.seed = o.seed;
  if (!o.stats.empty()) stats_ = std::make_unique<StatsLog>(o.stats);

  window_ = std::make_unique<GlfwWindow>(o.width, o.height, "spt view");
  start_ = std::chrono::steady_clock::now();  // t_ms counts from the window's opening
  const bool debug = std::getenv("SPT_VIEW_DEBUG") != nullptr;
  auto phase = [&](const char* what) {
    if (debug) std::fprintf(stderr, "spt view: %s at %.0f ms\n", what, nowMs());
  };
  vk::ContextOptions co = o.context;
  co.instanceExtensions = GlfwWindow::requiredInstanceExtensions();
  co.makeSurface = [this](VkInstance instance) { return window_->createSurface(instance); };
  ctx_ = std::make_unique<vk::Context>(co);
  phase("context");
  int fw = 0, fh = 0;
  window_->framebufferSize(fw, fh);
  swapchain_ = std::make_unique<Swapchain>(*ctx_, std::max(fw, 1), std::max(fh, 1), o.vsync);
  phase("swapchain");
  imgui_ = std::make_unique<ImGuiLayer>(*ctx_, *window_, *swapchain_, script_ ? "" : iniPath());
  phase("imgui");
  compositor_ = std::make_unique<Compositor>(*ctx_);
  cache_ = std::make_unique<TileCache>(*ctx_, o.cacheMiB << 20, structure::JfaConfig{});
  structure_ = std::make_unique<StructureTiles>(*ctx_, *cache_);
  phase("tiles");
  texture_ = std::make_unique<TextureTiles>(*ctx_, *cache_);
  exporter_ = std::make_unique<Exporter>(o.context);
  estimator_ = std::make_unique<EstimateRunner>(o.context);
  warmer_ = std::make_unique<VariantWarmer>(*ctx_, o.context);
  panels_ = std::make_unique<Panels>(*this);
  panelsVisible_ = !o.hidePanels;

  camera_.width = int(swapchain_->extent().width);
  camera_.height = int(swapchain_->extent().height);
  camera_.scale = std::clamp(o.scale, ViewCamera::kMinScale, ViewCamera::kMaxScale);
  camera_.ox = o.originX;
  camera_.oy = o.originY;
  camera_.snap();
  mode_ = o.mode == ViewMode::Texture ? ViewMode::Binary : o.mode;  // texture: setMode below, once the files are in
  structure_->setChi(doc_.chi);
  structure_->setEpsilon(doc_.epsilon);
  structure_->setLabels(doc_.labels);
  if (doc_.threshold) structure_->setForegroundFraction(*doc_.threshold);
  applyParams(doc_.params, false);
  if (!o.exemplar.empty()) setExemplar(o.exemplar);
  if (!o.structure.empty()) setStructure(o.structure);
  if (o.mode == ViewMode::Texture) setMode(ViewMode::Texture);
  lastFrameStartMs_ = nowMs();
}

ViewerApp::~ViewerApp() {
  warmer_.reset();
  if (ctx_) ctx_->waitIdle();
  panels_.reset();
  exporter_.reset();
  estimator_.reset();
  texture_.reset();
  structure_.reset();
  cache_.reset();
  compositor_.reset();
  frameTimestamps_.reset();
  imgui_.reset();
  swapchain_.reset();
  ctx_.reset();
  window_.reset();
}

double ViewerApp::nowMs() const {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
}

bool ViewerApp::viewSettled() const {
  return viewComplete_ && structure_->inFlight() == 0 && texture_->inFlight() == 0 && !texture_->building() &&
         !texture_->busy() && !exporter_->busy() && screenshotPaths_.empty() && windowShotPaths_.empty();
}

bool ViewerApp::idle() const { return viewSettled() && !estimator_->busy(); }

double ViewerApp::budgetMs() const {
  if (options_.budgetMs > 0) return options_.budgetMs;
  // While the user drags or zooms, frames stay short; otherwise larger submissions waste less of
  // the device on frame overhead (each frame waits for its own draw behind the queued work).
  const bool software = ctx_->isSoftware();
  if (interacting_) return software ? 18.0 : 6.0;
  return software ? 100.0 : 16.0;
}

void ViewerApp::reportError(const std::string& message) {
  lastError_ = message;
  messages_.push_back({message, true, nowMs()});
  if (messages_.size() > 50) messages_.pop_front();
  if (stats_) stats_->error(message, frame_);
  std::fprintf(stderr, "spt view: error: %s\n", message.c_str());
  std::fflush(stderr);
}

void ViewerApp::reportInfo(const std::string& message) {
  messages_.push_back({message, false, nowMs()});
  if (messages_.size() > 50) messages_.pop_front();
}

// ---- the frame ----

int ViewerApp::run() {
  while (!quit_) frame();
  ctx_->waitIdle();
  structure_->drain();
  int code = 0;
  if (script_ && script_->failed()) code = 4;
  if (ctx_->validationErrorCount() > 0) {
    std::fprintf(stderr, "spt view: %u Vulkan validation error(s)\n", ctx_->validationErrorCount());
    code = 3;
  }
  return code;
}

void ViewerApp::handleResize() {
  int fw = 0, fh = 0;
  window_->framebufferSize(fw, fh);
  if (fw <= 0 || fh <= 0) return;
  const VkExtent2D e = swapchain_->extent();
  if (swapchainStale_ || uint32_t(fw) != e.width || uint32_t(fh) != e.height) {
    swapchain_->recreate(fw, fh);
    imgui_->setMinImageCount(swapchain_->minImageCount());
    swapchainStale_ = false;
    camera_.resize(int(swapchain_->extent().width), int(swapchain_->extent().height));
  }
}

void ViewerApp::handleInput() {
  ImGuiIO& io = ImGui::GetIO();
  GLFWwindow* w = window_->handle();
  for (const std::string& p : window_->takeDroppedFiles()) dropFiles({p});
  int ww = 0, wh = 0;
  glfwGetWindowSize(w, &ww, &wh);
  const double toFbX = ww > 0 ? double(camera_.width) / ww : 1.0, toFbY = wh > 0 ? double(camera_.height) / wh : 1.0;
  double cx = 0, cy = 0;
  glfwGetCursorPos(w, &cx, &cy);
  const bool down = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  if (down && !dragging_ && !io.WantCaptureMouse) {
    dragging_ = true;
    dragX_ = cx;
    dragY_ = cy;
  }
  if (!down) dragging_ = false;
  if (dragging_) {
    const double dx = std::round((cx - dragX_) * toFbX), dy = std::round((cy - dragY_) * toFbY);
    if (dx != 0 || dy != 0) {
      pan(dx, dy);
      dragX_ += dx / toFbX;
      dragY_ += dy / toFbY;
    }
  }
  const double scroll = window_->takeScroll();
  if (scroll != 0 && !io.WantCaptureMouse) zoom(std::pow(2.0, 0.25 * scroll), std::floor(cx * toFbX), std::floor(cy * toFbY));
  if (!io.WantCaptureKeyboard) {
    // Dear ImGui 1.86 indexes keys by the GLFW key codes.
    if (ImGui::IsKeyPressed(GLFW_KEY_H, false)) togglePanels();
    // Arrow keys pan at 600 screen pixels per second.
    const double step = std::max(1.0, std::round(600.0 * std::min(lastFrameMs_, 100.0) / 1000.0));
    double kx = 0, ky = 0;
    if (glfwGetKey(w, GLFW_KEY_LEFT) == GLFW_PRESS) kx += step;
    if (glfwGetKey(w, GLFW_KEY_RIGHT) == GLFW_PRESS) kx -= step;
    if (glfwGetKey(w, GLFW_KEY_UP) == GLFW_PRESS) ky += step;
    if (glfwGetKey(w, GLFW_KEY_DOWN) == GLFW_PRESS) ky -= step;
    if (kx != 0 || ky != 0) pan(kx, ky);
    if (ImGui::IsKeyPressed(GLFW_KEY_HOME, false)) {
      camera_.ox = camera_.oy = 0;
      camera_.scale = 1;
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_C, false) && io.KeyCtrl) {
      const std::string cmd = copyCommand();
      glfwSetClipboardString(w, cmd.c_str());
      std::printf("%s\n", cmd.c_str());
      std::fflush(stdout);
      reportInfo("copied: " + cmd);
    }
    if (ImGui::IsKeyPressed(GLFW_KEY_EQUAL, true) || ImGui::IsKeyPressed(GLFW_KEY_KP_ADD, true))
      zoom(std::pow(2.0, 0.25), camera_.width / 2, camera_.height / 2);
    if (ImGui::IsKeyPressed(GLFW_KEY_MINUS, true) || ImGui::IsKeyPressed(GLFW_KEY_KP_SUBTRACT, true))
      zoom(std::pow(2.0, -0.25), camera_.width / 2, camera_.height / 2);
    for (int k = 0; k < 7; ++k)
      if (ImGui::IsKeyPressed(GLFW_KEY_1 + k, false)) setMode(kAllModes[k]);
  }
  if (ImGui::IsAnyItemActive()) lastInteractionMs_ = nowMs();  // a slider being dragged
  interacting_ = dragging_ || nowMs() - lastInteractionMs_ < 300.0;
}

void ViewerApp::frame() {
  const double t0 = nowMs();
  lastFrameMs_ = t0 - lastFrameStartMs_;
  lastFrameStartMs_ = t0;
  glfwPollEvents();
  if (window_->shouldClose()) quit_ = true;
  int fw = 0, fh = 0;
  window_->framebufferSize(fw, fh);
  if (fw <= 0 || fh <= 0 || window_->iconified()) {
    // Minimized: nothing to draw or present; the script and the device work go on.
    if (script_) script_->step(*this);
    structure_->poll();
    if (auto err = texture_->poll()) reportError(*err);
    if (stats_) {
      FrameStats f;
      f.frame = frame_;
      f.tMs = nowMs();
      f.frameMs = lastFrameMs_;
      f.minimized = true;
      stats_->frame(f);
    }
    ++frame_;
    if (!quit_) glfwWaitEventsTimeout(0.02);
    return;
  }
  handleResize();

  imgui_->newFrame();
  handleInput();
  if (script_) script_->step(*this);
  if (panelsVisible_) panels_->draw();
  structure_->poll();
  if (auto err = texture_->poll()) reportError(*err);
  {
    bool failed = false;
    if (auto r = exporter_->takeResult(failed)) failed ? reportError(*r) : reportInfo(*r);
  }
  if (auto e = estimator_->take()) {
    if (e->failed) {
      reportError(e->message);
    } else if (setParamsFile(e->paramsFile)) {
      doc_.scale = e->scale;
      updateTexture();
      if (mode_ == ViewMode::Texture) {
        camera_.scale = e->scale;  // one screen pixel = one texture pixel, as setMode does
        camera_.snap();
      }
      reportInfo(e->message);
    }
  }

  PlanInputs in;
  in.camera = camera_;
  in.mode = mode_;
  in.structureGeneration = structure_->generation();
  in.textureGeneration = texture_->generation();
  in.textureScale = texture_->scale();
  in.textureChannels = texture_->channels();
  in.nLabels = doc_.labels;
  auto complete = [&](const Tile& t) {
    if (t.key.kind == TileKind::Texture) return t.textureDone && t.key.generation == texture_->generation();
    return structure_->complete(t);
  };
  auto showable = [&](const Tile& t) {
    if (t.key.kind == TileKind::Texture) return t.textureDone;
    return StructureTiles::drawable(t);
  };
  ViewPlan plan = planView(in, *cache_, frame_, complete, showable);
  // While nobody waits for a change (no edit pending, no interaction, no screenshot), this frame's
  // tile work is submitted right after its draw instead of before it: the device (one queue; on
  // lavapipe the same CPU cores) then runs it while the frame presents and the next one is
  // prepared, where it had idled ≈ 25 % of a texture first view. A change keeps the order
  // (work, then draw) so that its frame shows it at once.
  const bool ahead = !interacting_ && events_.empty() && screenshotPaths_.empty() && windowShotPaths_.empty();
  if (ahead) {
    render(plan, [&] { schedule(plan); });
  } else if (!dragging_ && !plan.previewWanted.empty() && plan.fine.empty()) {
    // A new generation with nothing of it on screen (an edit, the first view): its previews alone
    // (a 32² tile each, about the view's pixels at 1/8 resolution), with the preview threshold,
    // then the draw that shows them; the rest of the frame's work after the draw.
    schedulePreviews(plan);
    plan = planView(in, *cache_, frame_, complete, showable);
    if (events_.empty()) {
      render(plan, [&] { schedule(plan); });  // the first view: the device draws while the work is recorded
    } else {
      // An edit waits for this frame: its fine tiles are recorded after the present (with a new
      // shader variant that records its pipelines: 70 ms and more on lavapipe, which delayed it).
      render(plan);
      schedule(plan);
    }
  } else {
    schedule(plan);
    // Planned again: what the work just submitted completes (previews of an edit, the new
    // generation's tiles) is drawn by this frame, not the next (one frame less per change).
    plan = planView(in, *cache_, frame_, complete, showable);
    render(plan);
  }
  structure_->poll();  // what finished before this frame's draw counts for this frame

  // Completeness, coverage, latencies, stats.
  int done = 0;
  bool covered = true, coveredCurrent = true;
  for (size_t i = 0; i < plan.visiblePositions.size(); ++i) {
    const Tile* t = cache_->find(plan.visiblePositions[i]);
    if (t && complete(*t)) {
      ++done;
      if (!completeSerials_.count(t->serial)) {
        completeSerials_[t->serial] = true;
        ++tilesDone_;
      }
    }
    covered = covered && plan.positionCovered[i];
    coveredCurrent = coveredCurrent && plan.positionCurrent[i];
  }
  viewComplete_ = structure_->statsExact() && done == plan.visibleFine &&
                  (mode_ != ViewMode::Texture || texture_->ready());
  tilesPending_ = plan.visibleFine - done + int(plan.previewWanted.size());
  // Per visible position, how long it has shown nothing.
  const double now = nowMs();
  double unfilled = 0;
  std::map<std::pair<int64_t, int64_t>, double> stillUncovered;
  for (size_t i = 0; i < plan.visiblePositions.size(); ++i) {
    const auto pos = std::make_pair(plan.visiblePositions[i].tx, plan.visiblePositions[i].ty);
    auto it = uncoveredSince_.find(pos);
    const double since = it == uncoveredSince_.end() ? now : it->second;
    if (!plan.positionCovered[i]) stillUncovered[pos] = since;
    unfilled = std::max(unfilled, now - since);
  }
  uncoveredSince_ = std::move(stillUncovered);
  // A change's latency ends when the frame that shows it is presented (not after the work this
  // frame records behind it).
  updateEvents(viewComplete_, coveredCurrent, presentedAtMs_ >= t0 ? presentedAtMs_ : nowMs());
  if (stats_) {
    FrameStats f;
    f.frame = frame_;
    f.tMs = now;
    f.frameMs = lastFrameMs_;
    f.tilesPending = tilesPending_;
    f.tilesDone = tilesDone_;
    f.cacheHits = done;
    f.unfilledMs = unfilled;
    f.complete = viewComplete_;
    f.waitMs = waitMs_;
    f.presentMs = presentMs_;
    f.scheduledMs = scheduledMs_;
    f.phaseMs = framePhaseMs_;
    f.conversions = compositor_->conversions();
    f.copies = compositor_->copies();
    f.resamples = compositor_->resamples();
    stats_->frame(f);
  }
  ++frame_;
  // Nothing to do and nobody waiting: sleep until an event instead of spinning (also while an
  // estimate runs on its thread: the frames would only take CPU from it; its progress shows at 4 Hz).
  if (viewSettled() && !script_ && !interacting_) glfwWaitEventsTimeout(0.25);
}

}  // namespace spt::viewer
