#pragma once
// Panels: the viewer's Dear ImGui user interface (issue 14 item 5): the status bar, the
// structure panel (preset browser, every PPTBF parameter by its paper name, threshold, χ, ε,
// labels, seed), the texture panel (exemplar, structure), export, messages. H hides them all.
#include <string>

namespace spt::viewer {

class ViewerApp;
class PresetBrowser;

class Panels {
 public:
  explicit Panels(ViewerApp& app);
  ~Panels();
  // Emits this frame's widgets (between ImGui::NewFrame and ImGui::Render).
  void draw();

 private:
  void statusBar();
  void structurePanel();
  void parametersPanel();
  void texturePanel();
  void exportPanel();
  void messagesPanel();
  ViewerApp& app_;
  PresetBrowser* browser_ = nullptr;
  char exemplarPath_[1024] = "";
  char structurePath_[1024] = "";
  char paramsPath_[1024] = "";
  char savePath_[1024] = "params.txt";
  char recipePath_[1024] = "recipe.json";
  char exportPath_[1024] = "export.png";
  int exportSize_[2] = {1280, 720};
  float exportScale_ = 1.0f;
};

}  // namespace spt::viewer
