// ViewerApp's actions (UI, keys, script): each checks its input, reports one line on bad input
// and changes nothing then.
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
  const fs::path dir = viewerCacheDirectory();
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
  in.scale = doc_.scale;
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
    doc_.scale.reset();  // an estimate's scale belongs to its parameters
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
    doc_.scale.reset();  // an estimate's scale belongs to its parameters (set again after loading one)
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

void ViewerApp::updateEvents(bool complete, bool covered, double now) {  // now: when the frame was shown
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


}  // namespace spt::viewer
