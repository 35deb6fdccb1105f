#include "app/viewer/panels.h"

#include <imgui.h>

#include <cmath>
#include <cstdio>

#include "app/viewer/exporter.h"
#include "app/viewer/structure_tiles.h"
#include "app/viewer/tile_cache.h"
#include "app/viewer/viewer_app.h"

namespace spt::viewer {

Panels::Panels(ViewerApp& app) : app_(app) {}
Panels::~Panels() = default;

void Panels::draw() {
  statusBar();
  structurePanel();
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
  if (app_.cursorWorld(x, y)) ImGui::Text("x %.2f  y %.2f", x, y);
  else ImGui::Text("x -  y -");
  ImGui::SameLine(200);
  ImGui::Text("scale %.4g world units/px (%.4gx)", c.scale, 1.0 / c.scale);
  ImGui::SameLine(480);
  ImGui::Text("%s | %s", modeName(app_.mode()), app_.viewComplete() ? "complete" : "computing");
  ImGui::SameLine(680);
  ImGui::Text("tiles pending %d | cache %zu tiles, %.0f MiB | %.1f ms/frame", app_.tilesPending(), app_.cache().tileCount(),
              double(app_.cache().bytesUsed()) / (1 << 20), app_.lastFrameMs());
  ImGui::End();
}

void Panels::structurePanel() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(330, 420), ImGuiCond_FirstUseEver);
  ImGui::Begin("Structure");
  int m = int(app_.mode());
  const char* names[] = {"field", "binary", "distance", "labels", "guidance", "chi", "texture"};
  if (ImGui::Combo("mode", &m, names, 7)) app_.setMode(ViewMode(m));
  const ViewerDocument& d = app_.document();
  ImGui::TextWrapped("%s %s%s", d.paramsSource.c_str(), d.paramsName.c_str(), d.paramsEdited ? " (edited)" : "");
  float t = float(app_.structureTiles().foregroundFraction());
  if (ImGui::SliderFloat("threshold", &t, 0.0f, 1.0f, "%.4f")) app_.setThreshold(t);
  float chi = float(d.chi);
  if (ImGui::SliderFloat("chi", &chi, 0.0f, 1.0f, "%.3f")) app_.setChi(chi);
  float eps = float(d.epsilon);
  if (ImGui::SliderFloat("epsilon", &eps, 0.0f, 0.5f, "%.4f")) app_.setEpsilon(eps);
  int labels = d.labels;
  if (ImGui::SliderInt("labels", &labels, 1, 32)) app_.setLabels(labels);
  ImGui::End();
}

void Panels::messagesPanel() {
  const auto& msgs = app_.messages();
  if (msgs.empty()) return;
  const double now = app_.nowMs();
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 8, 8), ImGuiCond_Always, ImVec2(1, 0));
  ImGui::SetNextWindowBgAlpha(0.8f);
  bool any = false;
  for (const auto& m : msgs) any = any || now - m.atMs < 8000 || m.error;
  if (!any) return;
  ImGui::Begin("##messages", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing);
  int shown = 0;
  for (auto it = msgs.rbegin(); it != msgs.rend() && shown < 6; ++it) {
    if (now - it->atMs > 15000) break;
    ImGui::PushStyleColor(ImGuiCol_Text, it->error ? ImVec4(1, 0.4f, 0.35f, 1) : ImVec4(0.8f, 0.9f, 0.8f, 1));
    ImGui::TextUnformatted(it->text.c_str());
    ImGui::PopStyleColor();
    ++shown;
  }
  ImGui::End();
}

void Panels::parametersPanel() {}
void Panels::texturePanel() {}
void Panels::exportPanel() {}

}  // namespace spt::viewer
