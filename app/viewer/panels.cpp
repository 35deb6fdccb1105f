#include "app/viewer/panels.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "app/viewer/estimate_runner.h"
#include "app/viewer/exporter.h"
#include "app/viewer/param_ui.h"
#include "app/viewer/preset_browser.h"
#include "app/viewer/structure_tiles.h"
#include "app/viewer/texture_tiles.h"
#include "app/viewer/tile_cache.h"
#include "app/viewer/viewer_app.h"
#include "engine/pptbf/params.h"

namespace spt::viewer {

namespace {
void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}
}  // namespace

Panels::Panels(ViewerApp& app) : app_(app) {}
Panels::~Panels() { delete browser_; }

void Panels::draw() {
  statusBar();
  structurePanel();
  parametersPanel();
  texturePanel();
  exportPanel();
  messagesPanel();
}

void Panels::statusBar() {
  const ImGuiIO& io = ImGui::GetIO();
  const float h = ImGui::GetFrameHeight() + 6;
  ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - h));
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, h));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
  double x = 0, y = 0;
  const ViewCamera& c = app_.camera();
  if (app_.cursorWorld(x, y)) ImGui::Text("x %11.2f  y %11.2f", x, y);
  else ImGui::Text("x %11s  y %11s", "-", "-");
  ImGui::SameLine(0, 24);
  ImGui::Text("%.5g world units/px", c.scale);
  ImGui::SameLine(0, 24);
  ImGui::Text("%s", modeName(app_.mode()));
  ImGui::SameLine(0, 24);
  if (app_.viewComplete()) ImGui::TextColored(ImVec4(0.6f, 0.9f, 0.6f, 1), "complete");
  else ImGui::TextColored(ImVec4(0.95f, 0.8f, 0.4f, 1), "computing: %d tiles", app_.tilesPending());
  ImGui::SameLine(0, 24);
  ImGui::Text("cache %zu tiles, %.0f / %.0f MiB | %.1f ms/frame", app_.cache().tileCount(),
              double(app_.cache().bytesUsed()) / (1 << 20), double(app_.cache().budgetBytes()) / (1 << 20),
              app_.lastFrameMs());
  ImGui::SameLine(0, 24);
  ImGui::TextDisabled("H: hide panels");
  ImGui::End();
}

void Panels::structurePanel() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  // Room below for the (collapsed) texture panel's title and the status bar.
  const float below = 2 * ImGui::GetFrameHeight() + 6 + 16;
  ImGui::SetNextWindowSize(ImVec2(340, std::min(560.0f, io.DisplaySize.y - 8 - below)), ImGuiCond_FirstUseEver);
  ImGui::Begin("Structure");
  int m = int(app_.mode());
  const char* names[] = {"field", "binary", "distance", "labels", "guidance", "chi", "texture"};
  if (ImGui::Combo("mode", &m, names, 7)) app_.setMode(ViewMode(m));
  tooltip("What the view shows (keys 1..7)");
  const ViewerDocument& d = app_.document();
  ImGui::TextWrapped("%s %s%s", d.paramsSource.c_str(), d.paramsName.c_str(), d.paramsEdited ? " (edited)" : "");
  if (ImGui::CollapsingHeader("Presets", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (!browser_) browser_ = new PresetBrowser(app_.computeContextOptions());
    const std::string picked = browser_->draw(d.paramsSource == "preset" ? d.paramsName : "");
    if (!picked.empty()) app_.setPreset(picked);
  }
  ImGui::SetNextItemWidth(-70);
  ImGui::InputTextWithHint("##paramsfile", "parameter file (or drop it)", paramsPath_, sizeof paramsPath_);
  ImGui::SameLine();
  if (ImGui::Button("load")) app_.setParamsFile(paramsPath_);
  ImGui::Separator();
  float t = float(app_.structureTiles().foregroundFraction());
  if (ImGui::SliderFloat("threshold", &t, 0.0f, 1.0f, "%.4f")) app_.setThreshold(t);
  tooltip("Foreground fraction t of the statistics window (spt render --threshold), 0..1");
  float chi = float(d.chi);
  if (ImGui::SliderFloat("chi", &chi, 0.0f, 1.0f, "%.3f")) app_.setChi(chi);
  tooltip("Guidance weight outside the epsilon band, 0..1 (guidance / chi / texture modes)");
  float eps = float(d.epsilon);
  if (ImGui::SliderFloat("epsilon", &eps, 0.0f, 0.5f, "%.4f")) app_.setEpsilon(eps);
  tooltip("Half-width of the band around the threshold where chi = 0, 0..0.5 (a fraction of the PPTBF values)");
  int labels = d.labels;
  if (ImGui::SliderInt("labels", &labels, 1, 64)) app_.setLabels(labels);
  tooltip("Label count N of the labels and guidance modes, 1..256");
  int seed = int(d.seed);
  if (ImGui::InputInt("seed", &seed)) app_.setSeed(std::max(seed, 0));
  tooltip("Synthesis seed (texture mode)");
  ImGui::End();
}

void Panels::parametersPanel() {
  ImGui::SetNextWindowPos(ImVec2(ImGui::GetIO().DisplaySize.x - 368, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(360, 520), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  ImGui::Begin("PPTBF parameters");
  const pptbf::Params& p = app_.document().params;
  const char* group = "";
  for (int i = 0; i < pptbf::kParamCount; ++i) {
    const pptbf::ParamInfo& info = pptbf::paramInfo(i);
    const ParamUi& ui = paramUi(i);
    if (std::strcmp(group, ui.group) != 0) {
      group = ui.group;
      ImGui::Separator();
      ImGui::TextDisabled("%s", group);
    }
    ImGui::PushID(i);
    char label[64];
    std::snprintf(label, sizeof label, "%s", info.name);
    char tip[256];
    std::snprintf(tip, sizeof tip, "p[%d] %s\n%s\nallowed %s%g .. %g%s", i, info.name, ui.tooltip, info.loOpen ? "(" : "[",
                  double(info.lo), double(info.hi), info.isInteger ? " (integer)" : "");
    if (!ui.choices.empty()) {
      int v = int(p.p[size_t(i)]);
      if (ImGui::Combo(label, &v, ui.choices.data(), int(ui.choices.size()))) app_.setParam(i, v);
    } else if (info.isInteger) {
      int v = int(p.p[size_t(i)]);
      if (ImGui::SliderInt(label, &v, int(ui.uiLo), int(ui.uiHi), "%d", ImGuiSliderFlags_AlwaysClamp)) app_.setParam(i, v);
    } else {
      float v = p.p[size_t(i)];
      // Ctrl+click types a value; it is clamped to the allowed range by setParam.
      if (ImGui::SliderFloat(label, &v, ui.uiLo, ui.uiHi, "%.4g")) app_.setParam(i, v);
    }
    tooltip(tip);
    ImGui::PopID();
  }
  ImGui::End();
}

void Panels::texturePanel() {
  // Under the structure panel, its title above the status bar.
  const float y = ImGui::GetIO().DisplaySize.y - (2 * ImGui::GetFrameHeight() + 6 + 8);
  ImGui::SetNextWindowPos(ImVec2(8, std::min(576.0f, y)), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(340, 150), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  ImGui::Begin("Texture");
  const ViewerDocument& d = app_.document();
  ImGui::SetNextItemWidth(-70);
  ImGui::InputTextWithHint("##exemplar", d.exemplar.empty() ? "exemplar image (or drop it)" : d.exemplar.c_str(),
                           exemplarPath_, sizeof exemplarPath_);
  ImGui::SameLine();
  if (ImGui::Button("load##e")) app_.setExemplar(exemplarPath_);
  ImGui::SetNextItemWidth(-70);
  ImGui::InputTextWithHint("##structure", d.structure.empty() ? "its binary structure" : d.structure.c_str(),
                           structurePath_, sizeof structurePath_);
  ImGui::SameLine();
  if (ImGui::Button("load##s")) app_.setStructure(structurePath_);
  EstimateRunner& est = app_.estimator();
  if (est.busy()) {
    ImGui::Text("estimating: step %d/%d, best distance %.4f", est.step(), est.steps(), est.best());
  } else if (ImGui::Button("estimate from exemplar")) {
    app_.startEstimate();
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("spt estimate of the structure: PPTBF parameters, scale and threshold (about 30 s, in the background)");
  TextureTiles* tex = app_.textureTiles();
  if (tex && tex->configured())
    ImGui::Text("%s, scale %.5g", tex->building() ? "analysing the exemplar..." : tex->ready() ? "ready" : "-", tex->scale());
  ImGui::End();
}

void Panels::exportPanel() {
  ImGui::SetNextWindowPos(ImVec2(356, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330, 190), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
  ImGui::Begin("File and export");
  if (ImGui::Button("copy command")) {
    const std::string cmd = app_.copyCommand();
    ImGui::SetClipboardText(cmd.c_str());
    std::printf("%s\n", cmd.c_str());
    std::fflush(stdout);
    app_.reportInfo("copied: " + cmd);
  }
  tooltip("The spt render / spt synth command that makes exactly this view (Ctrl+C)");
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("##save", savePath_, sizeof savePath_);
  ImGui::SameLine();
  if (ImGui::Button("save params")) app_.saveParams(savePath_);
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("##recipe", recipePath_, sizeof recipePath_);
  ImGui::SameLine();
  if (ImGui::Button("save recipe")) app_.saveRecipe(recipePath_);
  ImGui::Separator();
  ImGui::SetNextItemWidth(-1);
  ImGui::InputTextWithHint("##export", "file.png / .exr (texture: a directory)", exportPath_, sizeof exportPath_);
  ImGui::SetNextItemWidth(140);
  ImGui::InputInt2("size", exportSize_);
  ImGui::SameLine();
  if (ImGui::Button("view")) {
    exportSize_[0] = app_.camera().width;
    exportSize_[1] = app_.camera().height;
    exportScale_ = float(app_.camera().scale);
  }
  ImGui::SetNextItemWidth(140);
  ImGui::InputFloat("scale", &exportScale_, 0, 0, "%.5g");
  tooltip("World units per pixel (structure modes); the top-left stays the view's");
  exportSize_[0] = std::clamp(exportSize_[0], 1, 65536);
  exportSize_[1] = std::clamp(exportSize_[1], 1, 65536);
  if (!(exportScale_ > 0) || !std::isfinite(exportScale_)) exportScale_ = 1;
  Exporter& ex = app_.exporter();
  if (ex.busy()) {
    ImGui::ProgressBar(float(ex.progress()), ImVec2(-1, 0));
  } else if (ImGui::Button("export")) {
    app_.startExport(exportPath_, exportSize_[0], exportSize_[1], exportScale_);
  }
  ImGui::End();
}

void Panels::messagesPanel() {
  const auto& msgs = app_.messages();
  if (msgs.empty()) return;
  const double now = app_.nowMs();
  bool any = false;
  for (const auto& m : msgs) any = any || now - m.atMs < 10000;
  if (!any) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, io.DisplaySize.y - ImGui::GetFrameHeight() - 14),
                          ImGuiCond_Always, ImVec2(0.5f, 1));
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("##messages", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing);
  int shown = 0;
  for (auto it = msgs.rbegin(); it != msgs.rend() && shown < 5; ++it) {
    if (now - it->atMs > 10000) break;
    ImGui::PushStyleColor(ImGuiCol_Text, it->error ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.8f, 0.92f, 0.8f, 1));
    ImGui::TextUnformatted(it->text.c_str());
    ImGui::PopStyleColor();
    ++shown;
  }
  ImGui::End();
}

}  // namespace spt::viewer
