#include "app/viewer/script.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "app/viewer/estimate_runner.h"
#include "app/viewer/exporter.h"
#include "app/viewer/viewer_app.h"

namespace spt::viewer {
namespace {

struct Arity {
  size_t min, max;
};
const std::map<std::string, Arity>& verbs() {
  static const std::map<std::string, Arity> v = {
      {"wait-idle", {0, 1}}, {"wait-frames", {1, 1}}, {"sleep", {1, 1}},       {"drag", {2, 3}},
      {"drag-for", {3, 3}},  {"zoom", {3, 3}},        {"set", {2, 64}},        {"screenshot", {1, 1}}, {"screenshot-window", {1, 1}},
      {"resize", {2, 2}},    {"minimize", {0, 0}},    {"restore", {0, 0}},     {"panels", {1, 1}},
      {"drop", {1, 64}},     {"export", {3, 4}},      {"wait-export", {0, 0}}, {"print-command", {0, 0}},
      {"quit", {0, 0}}, {"mark", {1, 1}},      {"estimate", {0, 1}},    {"wait-estimate", {0, 0}}};
  return v;
}

double number(const ScriptAction& a, size_t i, const std::string& name) {
  const std::string& s = a.args[i];
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
    throw std::invalid_argument(name + ":" + std::to_string(a.line) + ": " + a.verb + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

Script Script::load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file.string() + ": cannot read the script");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), file.string());
}

Script Script::parse(const std::string& text, const std::string& name) {
  Script s;
  s.name_ = name;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    ScriptAction a;
    a.line = n;
    if (!(words >> a.verb) || a.verb[0] == '#') continue;
    for (std::string w; words >> w;) a.args.push_back(w);
    auto it = verbs().find(a.verb);
    if (it == verbs().end()) {
      std::string known;
      for (const auto& [v, arity] : verbs()) known += (known.empty() ? "" : ", ") + v;
      throw std::invalid_argument(name + ":" + std::to_string(n) + ": unknown action '" + a.verb + "' (actions: " + known + ")");
    }
    if (a.args.size() < it->second.min || a.args.size() > it->second.max)
      throw std::invalid_argument(name + ":" + std::to_string(n) + ": " + a.verb + " takes " +
                                  std::to_string(it->second.min) +
                                  (it->second.max != it->second.min ? " to " + std::to_string(it->second.max) : "") +
                                  " argument(s), got " + std::to_string(a.args.size()));
    // Numbers are checked now, so that a bad script fails before the window opens.
    const std::string& v = a.verb;
    if (v == "wait-idle" || v == "wait-frames" || v == "sleep" || v == "drag" || v == "drag-for" || v == "zoom" ||
        v == "resize" || v == "estimate")
      for (size_t i = 0; i < a.args.size(); ++i) number(a, i, name);
    if (v == "export")
      for (size_t i = 1; i < a.args.size(); ++i) number(a, i, name);
    if (v == "panels" && a.args[0] != "on" && a.args[0] != "off")
      throw std::invalid_argument(name + ":" + std::to_string(n) + ": panels takes on or off");
    s.actions_.push_back(std::move(a));
  }
  return s;
}

void Script::step(ViewerApp& app) {
  while (next_ < actions_.size()) {
    const ScriptAction& a = actions_[next_];
    const std::string& v = a.verb;
    const double now = app.nowMs();
    const bool fresh = !started_;
    if (!started_) {
      started_ = true;
      startMs_ = now;
      doneX_ = doneY_ = 0;
    }
    auto finish = [&] {
      ++next_;
      started_ = false;
    };
    if (v == "wait-idle") {
      const double timeout = a.args.empty() ? 120000.0 : number(a, 0, name_);
      if (app.idle()) {
        finish();
        continue;
      }
      if (now - startMs_ > timeout) {
        app.reportError(name_ + ":" + std::to_string(a.line) + ": wait-idle timed out after " +
                        std::to_string(int(timeout)) + " ms");
        failed_ = true;
        finish();
        continue;
      }
      return;
    }
    if (v == "wait-frames") {
      if (fresh) framesLeft_ = int(number(a, 0, name_));
      if (framesLeft_-- > 0) return;
      framesLeft_ = 0;
      finish();
      continue;
    }
    if (v == "sleep") {
      if (now - startMs_ < number(a, 0, name_)) return;
      finish();
      continue;
    }
    if (v == "drag" || v == "drag-for") {
      const double dx = number(a, 0, name_), dy = number(a, 1, name_);
      double f;  // fraction of the drag done by now
      if (v == "drag") {
        const int frames = a.args.size() > 2 ? std::max(1, int(number(a, 2, name_))) : 1;
        if (framesTotal_ == 0) framesTotal_ = frames, framesLeft_ = frames;
        --framesLeft_;
        f = double(framesTotal_ - framesLeft_) / framesTotal_;
      } else {
        const double ms = std::max(1.0, number(a, 2, name_));
        f = std::min(1.0, (now - startMs_) / ms);
      }
      // Whole pixels: the cumulative target, rounded, minus what was applied.
      const double tx = std::round(dx * f), ty = std::round(dy * f);
      app.pan(tx - doneX_, ty - doneY_);
      doneX_ = tx;
      doneY_ = ty;
      if (f >= 1.0) {
        framesTotal_ = framesLeft_ = 0;
        finish();
      }
      return;  // one step per frame
    }
    if (v == "zoom") {
      app.zoom(number(a, 0, name_), number(a, 1, name_), number(a, 2, name_));
      finish();
      return;
    }
    if (v == "set") {
      std::string value;
      for (size_t i = 1; i < a.args.size(); ++i) value += (i > 1 ? " " : "") + a.args[i];
      app.setByName(a.args[0], value);
      finish();
      return;  // the change takes effect at the next frame
    }
    if (v == "screenshot") {
      app.requestScreenshot(a.args[0]);
      finish();
      return;
    }
    if (v == "screenshot-window") {
      app.requestWindowScreenshot(a.args[0]);
      finish();
      return;
    }
    if (v == "resize") {
      app.resizeWindow(int(number(a, 0, name_)), int(number(a, 1, name_)));
      finish();
      return;
    }
    if (v == "minimize") {
      app.minimizeWindow();
      finish();
      return;
    }
    if (v == "restore") {
      app.restoreWindow();
      finish();
      return;
    }
    if (v == "panels") {
      if ((a.args[0] == "on") != app.panelsVisible()) app.togglePanels();
      finish();
      continue;
    }
    if (v == "drop") {
      app.dropFiles(a.args);
      finish();
      return;
    }
    if (v == "export") {
      const double scale = a.args.size() > 3 ? number(a, 3, name_) : app.camera().scale;
      app.startExport(a.args[0], int(number(a, 1, name_)), int(number(a, 2, name_)), scale);
      finish();
      return;
    }
    if (v == "estimate") {
      app.startEstimate(a.args.empty() ? -1 : int(number(a, 0, name_)));
      finish();
      return;
    }
    if (v == "wait-estimate") {
      if (app.estimator().busy()) return;
      finish();
      return;  // its result is adopted at the next frame
    }
    if (v == "wait-export") {
      if (app.exporter().busy()) return;
      finish();
      continue;
    }
    if (v == "print-command") {
      std::printf("%s\n", app.copyCommand().c_str());
      std::fflush(stdout);
      finish();
      continue;
    }
    if (v == "mark") {
      app.markStats(a.args[0]);
      finish();
      continue;
    }
    if (v == "quit") {
      app.requestQuit();
      finish();
      return;
    }
    finish();
  }
}

}  // namespace spt::viewer
