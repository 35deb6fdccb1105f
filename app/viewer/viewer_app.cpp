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

// byte(v) = #{k ≥ 1 : v ≥ t[k]}: t[k] = the smallest float whose fieldByte is ≥ k (fieldByte is
// non-decreasing in v, so a binary search over the positive floats' bit patterns finds it).
std::array<float, 256> fieldThresholds(const pptbf::ThresholdStats& st) {
  std::array<float, 256> t{};
  t[0] = 0.0f;
  for (int k = 1; k < 256; ++k) {
    uint32_t lo = 0, hi = 0x7F800000u;  // +0 .. +inf
    while (lo < hi) {
      const uint32_t mid = lo + (hi - lo) / 2;
      float f;
      std::memcpy(&f, &mid, 4);
      if (pptbf::fieldByte(f, st) >= k) hi = mid;
      else lo = mid + 1;
    }
    std::memcpy(&t[k], &lo, 4);
  }
  return t;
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

bool ViewerApp::idle() const {
  return viewComplete_ && structure_->inFlight() == 0 && texture_->inFlight() == 0 && !texture_->building() &&
         !texture_->busy() && !exporter_->busy() && screenshotPaths_.empty() && windowShotPaths_.empty();
}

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
  std::fprintf(stderr, "spt view: error: %s\n", message.c_str());
  std::fflush(stderr);
}

void ViewerApp::reportInfo(const std::string& message) {
  messages_.push_back({message, false, nowMs()});
  if (messages_.size() > 50) messages_.pop_front();
}

// ---- actions ----

void ViewerApp::applyParams(const pptbf::Params& p, bool edited) {
  doc_.params = p;
  doc_.paramsEdited = edited;
  structure_->setParams(p);
  if (warmer_) {
    warmer_->request(p);
    // Pipelines not made yet: the general shader (same pixels) until the warmer has made them.
    generalUntilWarm_ = !warmer_->ready(p);
    structure_->pass().setVariants(generalUntilWarm_ ? pptbf::PptbfPass::Variants::General
                                                     : pptbf::PptbfPass::Variants::Specialized);
  }
  updateTexture();
}

std::pair<std::string, std::string> ViewerApp::paramsForCommands() {
  if (!doc_.paramsEdited) return {doc_.paramsSource, doc_.paramsName};
  // The edited set, saved once per content (its threshold line is the file's own: an override
  // travels as --threshold).
  const std::string text = doc_.params.toText();
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  fs::path dir = xdg && *xdg ? fs::path(xdg) / "spt" / "view" : home && *home ? fs::path(home) / ".cache" / "spt" / "view"
                                                                            : fs::temp_directory_path() / "spt-view";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path file = dir / ("params-" + synthesis::textHash(text) + ".txt");
  if (!fs::exists(file)) {
    try {
      io::writeTextFile(file, text);
    } catch (const std::exception& e) {
      reportError(e.what());
    }
  }
  return {"file", file.string()};
}

void ViewerApp::updateTexture() {
  if (!texture_) return;
  TextureInputs in;
  in.exemplar = doc_.exemplar;
  in.structure = doc_.structure;
  in.exemplarWidth = doc_.exemplarWidth;
  if (texture_->configured() || (!in.exemplar.empty() && !in.structure.empty())) {
    auto [source, name] = paramsForCommands();
    in.paramsSource = source;
    in.paramsName = name;
  }
  in.threshold = doc_.threshold;
  in.chi = doc_.chi;
  in.epsilon = doc_.epsilon;
  in.seed = doc_.seed;
  texture_->setInputs(in);
}

bool ViewerApp::setMode(ViewMode m) {
  if (m == ViewMode::Texture && (doc_.exemplar.empty() || doc_.structure.empty())) {
    reportError("texture mode needs an exemplar and its structure (set exemplar FILE, set structure FILE)");
    return false;
  }
  if (m == ViewMode::Texture && mode_ != ViewMode::Texture) {
    // One screen pixel = one texture output pixel (spt synth's), on its lattice.
    camera_.scale = texture_->scale();
    camera_.snap();
  }
  mode_ = m;
  markEvent("mode", false);
  return true;
}

bool ViewerApp::setPreset(const std::string& name) {
  const io::PresetEntry* e = io::findPreset(name);
  if (!e) {
    std::string hint;
    for (const std::string& s : io::similarPresets(name)) hint += (hint.empty() ? " (did you mean " : ", ") + s;
    reportError("preset '" + name + "': unknown" + (hint.empty() ? "" : hint + "?)"));
    return false;
  }
  try {
    pptbf::Params p = pptbf::parseParams(e->text, "preset " + std::string(e->name));
    doc_.paramsSource = "preset";
    doc_.paramsName = e->name;
    doc_.threshold.reset();
    structure_->resetThreshold();
    applyParams(p, false);
    markEvent("preset", true);
    return true;
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
}

bool ViewerApp::setParamsFile(const std::string& path) {
  try {
    pptbf::Params p = pptbf::loadParams(path);
    doc_.paramsSource = "file";
    doc_.paramsName = fs::absolute(path).lexically_normal().string();
    doc_.threshold.reset();
    structure_->resetThreshold();
    applyParams(p, false);
    markEvent("params", true);
    return true;
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
}

bool ViewerApp::setParam(int index, double value) {
  if (index < 0 || index >= pptbf::kParamCount) {
    reportError("parameter index " + std::to_string(index) + ": must be 0..27");
    return false;
  }
  const pptbf::ParamInfo& info = pptbf::paramInfo(index);
  if (!std::isfinite(value)) {
    reportError(std::string("p[") + std::to_string(index) + "] " + info.name + ": not a finite number");
    return false;
  }
  // Clamped to the allowed range (integers rounded); an open lower bound moves just inside it.
  double v = std::clamp(value, double(info.lo), double(info.hi));
  if (info.isInteger) v = std::round(v);
  if (info.loOpen && v <= info.lo) v = std::nextafter(info.lo, info.hi);
  pptbf::Params p = doc_.params;
  p.p[index] = float(v);
  if (p == doc_.params) return true;
  try {
    p.validate("viewer");
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
  applyParams(p, true);
  markEvent(info.name, true);
  return true;
}

bool ViewerApp::setThreshold(double t) {
  if (!std::isfinite(t)) {
    reportError("threshold: not a finite number (allowed 0..1)");
    return false;
  }
  t = std::clamp(t, 0.0, 1.0);
  doc_.threshold = t;
  structure_->setForegroundFraction(t);
  updateTexture();
  markEvent("threshold", false);
  return true;
}

bool ViewerApp::setChi(double c) {
  if (!std::isfinite(c)) {
    reportError("chi: not a finite number (allowed 0..1)");
    return false;
  }
  doc_.chi = std::clamp(c, 0.0, 1.0);
  structure_->setChi(doc_.chi);
  updateTexture();
  markEvent("chi", false);
  return true;
}

bool ViewerApp::setEpsilon(double e) {
  if (!std::isfinite(e)) {
    reportError("epsilon: not a finite number (allowed 0..0.5)");
    return false;
  }
  doc_.epsilon = std::clamp(e, 0.0, 0.5);
  structure_->setEpsilon(doc_.epsilon);
  updateTexture();
  markEvent("epsilon", false);
  return true;
}

bool ViewerApp::setLabels(int n) {
  doc_.labels = std::clamp(n, 1, 256);
  structure_->setLabels(doc_.labels);
  markEvent("labels", false);
  return true;
}

bool ViewerApp::setSeed(double s) {
  if (!std::isfinite(s) || s < 0 || s > 4294967295.0 || s != std::floor(s)) {
    reportError("seed: must be an integer in 0..4294967295");
    return false;
  }
  doc_.seed = uint32_t(s);
  updateTexture();
  markEvent("seed", false);
  return true;
}

bool ViewerApp::setExemplar(const std::string& path) {
  try {
    const io::Image im = io::readImage(path, size_t(1) << 26);
    if (std::min(im.width, im.height) < 8) throw std::invalid_argument(path + ": smaller than 8x8");
    doc_.exemplarWidth = im.width;
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
  doc_.exemplar = fs::absolute(path).lexically_normal().string();
  reportInfo("exemplar: " + doc_.exemplar);
  updateTexture();
  markEvent("exemplar", false);
  return true;
}

bool ViewerApp::setStructure(const std::string& path) {
  try {
    io::Image im = io::readImage(path, size_t(1) << 26);
    (void)im;
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
  doc_.structure = fs::absolute(path).lexically_normal().string();
  reportInfo("structure: " + doc_.structure);
  updateTexture();
  markEvent("structure", false);
  return true;
}

namespace {
std::string canonicalName(std::string s) {
  for (char& c : s) c = c == '_' || c == '-' ? ' ' : char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
bool parseDouble(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}
}  // namespace

bool ViewerApp::setByName(const std::string& rawName, const std::string& value) {
  const std::string name = canonicalName(rawName);
  double v = 0;
  const bool isNumber = parseDouble(value, v);
  auto needNumber = [&](const char* range) {
    if (isNumber) return true;
    reportError("set " + rawName + " '" + value + "': not a number (allowed " + range + ")");
    return false;
  };
  if (name == "mode") {
    auto m = parseMode(value);
    if (!m) {
      reportError("set mode '" + value + "': unknown (field, binary, distance, labels, guidance, chi, texture)");
      return false;
    }
    return setMode(*m);
  }
  if (name == "preset") return setPreset(value);
  if (name == "params") return setParamsFile(value);
  if (name == "exemplar") return setExemplar(value);
  if (name == "structure") return setStructure(value);
  if (name == "threshold") return needNumber("0..1") && setThreshold(v);
  if (name == "chi") return needNumber("0..1") && setChi(v);
  if (name == "epsilon") return needNumber("0..0.5") && setEpsilon(v);
  if (name == "labels") return needNumber("1..256") && setLabels(int(v));
  if (name == "seed") return needNumber("0..4294967295") && setSeed(v);
  int index = -1;
  if (name.size() >= 2 && name[0] == 'p' && std::isdigit(static_cast<unsigned char>(name[1]))) {
    double i = 0;
    if (parseDouble(name.substr(1), i)) index = int(i);
  }
  for (int i = 0; i < pptbf::kParamCount && index < 0; ++i)
    if (name == pptbf::paramInfo(i).name) index = i;
  if (index < 0 || index >= pptbf::kParamCount) {
    reportError("set " + rawName + ": unknown name (threshold, chi, epsilon, labels, seed, mode, preset, params, "
                "exemplar, structure, p0..p27 or a parameter name such as jittering)");
    return false;
  }
  const pptbf::ParamInfo& info = pptbf::paramInfo(index);
  if (!isNumber) {
    reportError("set " + rawName + " '" + value + "': not a number (allowed " + std::to_string(info.lo) + ".." +
                std::to_string(info.hi) + ")");
    return false;
  }
  return setParam(index, v);
}

void ViewerApp::dropFiles(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) {
    std::string ext = fs::path(p).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".txt") {
      setParamsFile(p);
    } else if (fs::path(p).filename().string().find("structure") != std::string::npos ||
               fs::path(p).filename().string().find("binary") != std::string::npos) {
      setStructure(p);
    } else if (ext == ".png" || ext == ".exr" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff") {
      setExemplar(p);
    } else {
      reportError(p + ": not a parameter file (.txt) or an image (.png, .exr, .jpg, .tif)");
    }
  }
}

void ViewerApp::pan(double dx, double dy) {
  camera_.pan(dx, dy);
  lastInteractionMs_ = nowMs();
}

void ViewerApp::zoom(double factor, double sx, double sy) {
  if (mode_ == ViewMode::Texture) {
    // Texture tiles exist at the synthesis scale only: from 8× magnified to 2× reduced.
    const double s0 = texture_->scale();
    camera_.zoomAbout(factor, sx, sy, s0 / 8, s0 * 2);
  } else {
    camera_.zoomAbout(factor, sx, sy);
  }
  lastInteractionMs_ = nowMs();
}

void ViewerApp::requestScreenshot(const std::string& path) { screenshotPaths_.push_back(path); }
void ViewerApp::markStats(const std::string& name) {
  if (stats_) stats_->mark(name, frame_);
}
void ViewerApp::requestWindowScreenshot(const std::string& path) {
  if (!swapchain_->canRead()) {
    reportError("screenshot-window " + path + ": this window's images cannot be read back (no transfer-src usage)");
    return;
  }
  windowShotPaths_.push_back(path);
}
void ViewerApp::resizeWindow(int w, int h) { window_->setSize(std::max(w, 1), std::max(h, 1)); }
void ViewerApp::minimizeWindow() { window_->iconify(); }
void ViewerApp::restoreWindow() { window_->restore(); }

bool ViewerApp::cursorWorld(double& x, double& y) const {
  double cx = 0, cy = 0;
  glfwGetCursorPos(window_->handle(), &cx, &cy);
  int ww = 0, wh = 0;
  glfwGetWindowSize(window_->handle(), &ww, &wh);
  if (cx < 0 || cy < 0 || cx >= ww || cy >= wh || ww <= 0 || wh <= 0) return false;
  // Window coordinates → framebuffer pixels (they differ on high-DPI screens).
  const double fx = cx * camera_.width / ww, fy = cy * camera_.height / wh;
  x = camera_.worldX(std::floor(fx));
  y = camera_.worldY(std::floor(fy));
  return true;
}

bool ViewerApp::saveParams(const std::string& path) {
  try {
    pptbf::Params p = doc_.params;
    p.threshold = float(structure_->foregroundFraction());
    io::writeTextFile(path, p.toText());
    reportInfo("saved " + path);
    return true;
  } catch (const std::exception& ex) {
    reportError(ex.what());
    return false;
  }
}

// ---- events and latencies ----

void ViewerApp::markEvent(const std::string& name, bool withPreview) {
  events_.push_back({name, nowMs(), withPreview});
  lastInteractionMs_ = nowMs();  // short frames while the change comes in (its preview first)
}

void ViewerApp::updateEvents(bool complete, bool covered) {
  const double now = nowMs();
  for (auto it = events_.begin(); it != events_.end();) {
    if (it->preview && covered) {
      if (stats_) stats_->event(it->name + ":preview", now - it->startMs);
      it->preview = false;
    }
    if (complete) {
      if (stats_) stats_->event(it->name, now - it->startMs);
      it = events_.erase(it);
    } else {
      ++it;
    }
  }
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
    // Minimized: nothing to draw; the script and the device work go on.
    if (script_) script_->step(*this);
    structure_->poll();
    glfwWaitEventsTimeout(0.02);
    ++frame_;
    if (script_ && script_->finished() && !quit_ && options_.script.size()) {}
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
    return StructureTiles::showable(t);
  };
  ViewPlan plan = planView(in, *cache_, frame_, complete, showable);
  schedule(plan);
  render(plan);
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
  updateEvents(viewComplete_, coveredCurrent);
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
  // Nothing to do and nobody waiting: sleep until an event instead of spinning.
  if (idle() && !script_ && !interacting_) glfwWaitEventsTimeout(0.25);
}

void ViewerApp::schedule(ViewPlan& plan) {
  const double budget = budgetMs();
  double left = budget;
  struct Done {
    double& left;
    double budget;
    double& out;
    ~Done() { out = budget - left; }
  } done{left, budget, scheduledMs_};
  // Order: the preview threshold, the previews, the exact threshold, the fine tiles.
  if (!structure_->statsReady()) left -= structure_->advanceStats(left, true);
  auto work = [&](const TileKey& key) {
    if (key.kind == TileKind::Texture) {
      Tile& t = cache_->get(key);
      t.lastUsedFrame = frame_;
      // A synthesis is recorded in parts and submitted over frames, at least one part per frame.
      while (left > 0 && (texture_->busy() || texture_->startTile(t, frame_))) {
        left -= std::max(texture_->continueJob(left), 0.5);
        if (!texture_->busy()) break;
      }
      return;
    }
    Tile& t = cache_->get(key);
    t.lastUsedFrame = frame_;
    while (left > 0.5 && structure_->needsWork(t)) {
      const double c = structure_->advanceTile(t, left, frame_);
      if (c <= 0) break;
      left -= c;
    }
  };
  // A texture job whose tile is no longer wanted (left the view, or an older generation) stops.
  if (const TileKey* job = texture_->jobTile()) {
    const bool wanted = std::find(plan.fineWanted.begin(), plan.fineWanted.end(), *job) != plan.fineWanted.end() ||
                        std::find(plan.prefetch.begin(), plan.prefetch.end(), *job) != plan.prefetch.end();
    if (!wanted) texture_->dropJob();
  }
  // Cheap first (fields already there, new settings), then the previews, then the fine tiles,
  // then the ring around the view.
  {
    std::vector<Tile*> stale;
    for (const TileKey& k : plan.fineWanted)
      if (Tile* t = cache_->find(k); t && t->fieldDone()) stale.push_back(t);
    for (const TileKey& k : plan.previewWanted)
      if (Tile* t = cache_->find(k); t && t->fieldDone()) stale.push_back(t);
    left -= structure_->restructure(stale, left);
  }
  for (const TileKey& k : plan.previewWanted) work(k);
  if (!structure_->statsExact() && left > 0) left -= structure_->advanceStats(left);
  for (const TileKey& k : plan.fineWanted) work(k);
  bool allSubmitted = true;
  for (const TileKey& k : plan.fineWanted)
    if (Tile* t = cache_->find(k); !t || t->rowsSubmitted < t->rows || t->rows == 0) allSubmitted = false;
  if (generalUntilWarm_ && !interacting_ && warmer_->ready(doc_.params)) {
    generalUntilWarm_ = false;
    structure_->pass().setVariants(pptbf::PptbfPass::Variants::Specialized);
  }
  // Once the first view is complete and nobody waits: the general shader's code, built once.
  if (viewComplete_ && !interacting_) warmer_->warmGeneral(doc_.params);
  // Speculative work last and small: a change the user makes next must not queue behind it.
  if (allSubmitted) {
    left = std::min(left, 25.0);
    for (const TileKey& k : plan.prefetch) work(k);
  }
}

void ViewerApp::render(ViewPlan& plan) {
  uint32_t image = 0;
  if (!swapchain_->acquire(image)) {
    ImGui::Render();
    swapchainStale_ = true;
    return;
  }
  ViewParams vp;
  if (const auto* th = structure_->threshold()) vp.fieldThreshold = fieldThresholds(th->stats());
  vp.previewForeground = texture_->previewForeground();
  vp.previewBackground = texture_->previewBackground();
  vk::Sequence seq(*ctx_);
  if (!frameTimestamps_) frameTimestamps_ = std::make_unique<vk::Timestamps>(*ctx_, 5);
  frameTimestamps_->reset(seq);
  frameTimestamps_->write(seq, 0);
  // Incremental frame: the same camera and display as the last frame → only the positions whose
  // draws changed (a tile completed, a preview replaced) are drawn again, with the fine tiles
  // around them (a preview's rectangle may reach a pixel into its neighbours).
  const bool bgra = swapchain_->isBgra();
  bool incremental = haveLastDraws_ && camera_ == lastDrawnCamera_ && mode_ == lastDrawnMode_ &&
                     compositor_->canKeep(camera_.width, camera_.height, bgra, vp);
  std::vector<std::vector<const TileDraw*>> perPosition(plan.visiblePositions.size());
  for (const TileDraw& d : plan.previews) perPosition[size_t(d.position)].push_back(&d);
  for (const TileDraw& d : plan.fine) perPosition[size_t(d.position)].push_back(&d);
  std::vector<bool> redraw(plan.visiblePositions.size(), !incremental);
  std::map<std::tuple<int, int, int64_t, int64_t>, std::vector<TileDraw>> draws;
  std::map<std::pair<int64_t, int64_t>, size_t> index;
  for (size_t i = 0; i < plan.visiblePositions.size(); ++i) {
    const TileKey& k = plan.visiblePositions[i];
    const auto key = std::make_tuple(int(k.kind), k.level, k.tx, k.ty);
    std::vector<TileDraw>& now = draws[key];
    for (const TileDraw* d : perPosition[i]) now.push_back(*d);
    index[{k.tx, k.ty}] = i;
    if (!incremental) continue;
    auto it = lastDraws_.find(key);
    bool same = it != lastDraws_.end() && it->second.size() == now.size();
    for (size_t j = 0; same && j < now.size(); ++j) same = now[j].sameAs(it->second[j]);
    redraw[i] = !same;
    if (!same && now.empty()) incremental = false;  // a place lost its content: clear and redraw all
  }
  if (!incremental) redraw.assign(redraw.size(), true);
  std::vector<bool> fineToo = redraw;
  for (size_t i = 0; i < redraw.size(); ++i) {
    if (!redraw[i]) continue;
    const TileKey& k = plan.visiblePositions[i];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (auto it = index.find({k.tx + dx, k.ty + dy}); it != index.end()) fineToo[it->second] = true;
  }
  compositor_->begin(seq, camera_.width, camera_.height, bgra, vp, !incremental);
  for (const TileDraw& d : plan.previews) compositor_->prepare(seq, d);
  for (const TileDraw& d : plan.fine) compositor_->prepare(seq, d);
  compositor_->displaysReady(seq);
  frameTimestamps_->write(seq, 1);
  for (const TileDraw& d : plan.previews)
    if (redraw[size_t(d.position)]) compositor_->draw(seq, camera_, d);
  compositor_->layerBarrier(seq);  // the fine tiles win where a preview's rectangle reaches into them
  for (const TileDraw& d : plan.fine)
    if (fineToo[size_t(d.position)]) compositor_->draw(seq, camera_, d);
  lastDraws_ = std::move(draws);
  lastDrawnCamera_ = camera_;
  lastDrawnMode_ = mode_;
  haveLastDraws_ = true;
  frameTimestamps_->write(seq, 2);
  // A view screenshot takes precedence this frame; a window screenshot waits for the next.
  const bool shot = !screenshotPaths_.empty();
  const bool windowShot = !shot && !windowShotPaths_.empty();
  if (shot) compositor_->copyToReadback(seq);
  compositor_->copyToImage(seq, swapchain_->image(image));
  frameTimestamps_->write(seq, 3);
  VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  rp.renderPass = swapchain_->renderPass();
  rp.framebuffer = swapchain_->framebuffer(image);
  rp.renderArea.extent = swapchain_->extent();
  vkCmdBeginRenderPass(seq, &rp, VK_SUBPASS_CONTENTS_INLINE);
  imgui_->render(seq);
  vkCmdEndRenderPass(seq);
  if (windowShot) compositor_->copyImageToReadback(seq, swapchain_->image(image));
  frameTimestamps_->write(seq, 4);
  const double tSubmit = nowMs();
  seq.submit();
  seq.wait();
  waitMs_ = nowMs() - tSubmit;
  if (frameTimestamps_->supported())
    for (int i = 0; i < 4; ++i) framePhaseMs_[i] = frameTimestamps_->elapsedMs(i, i + 1);
  if (shot || windowShot) {
    const std::vector<uint8_t> rgb = compositor_->readbackRgb();
    for (const std::string& path : shot ? screenshotPaths_ : windowShotPaths_) {
      try {
        io::Image img;
        img.width = compositor_->width();
        img.height = compositor_->height();
        img.channels = 3;
        img.pixels.resize(rgb.size());
        for (size_t k = 0; k < rgb.size(); ++k) img.pixels[k] = float(rgb[k]) / 255.0f;
        io::writeImage(path, img, io::PixelType::U8);
      } catch (const std::exception& ex) {
        reportError("screenshot " + path + ": " + ex.what());
      }
    }
    (shot ? screenshotPaths_ : windowShotPaths_).clear();
  }
  const double tPresent = nowMs();
  if (!swapchain_->present(image)) swapchainStale_ = true;
  presentMs_ = nowMs() - tPresent;
}


}  // namespace spt::viewer
