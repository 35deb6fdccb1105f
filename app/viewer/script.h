#pragma once
// Script: `spt view --script FILE`, one action per line (tests, benchmarks, screenshots).
//   wait-idle [TIMEOUT_MS]   until the view is complete and no work is in flight (default 120000)
//   wait-frames N            N frames
//   sleep MS                 wall-clock time, frames keep running
//   drag DX DY [FRAMES]      a left-button drag by DX right and DY down over FRAMES frames (1):
//                            the content follows the mouse
//   drag-for DX DY MS        the same drag spread over MS milliseconds of wall time (steady speed)
//   zoom FACTOR X Y          wheel zoom by FACTOR (> 1 zooms in) about screen pixel (X, Y)
//   set NAME VALUE           threshold, chi, epsilon, labels, seed, mode, preset, params, exemplar,
//                            structure, or a PPTBF parameter by name (e.g. "jitter", "window shape"
//                            written with '_' for spaces: window_shape) or p0 … p27
//   screenshot PATH          the view alone (no panels), PNG, at the next frame
//   screenshot-window PATH   the whole window with its panels (when the surface can be read back)
//   resize W H | minimize | restore
//   panels on|off            the H key
//   drop PATH...             as if files were dropped on the window
//   export PATH W H [SCALE]  the current view's window at W×H (and world units per pixel SCALE)
//   wait-export              until the export finished
//   estimate [ITERATIONS]    "estimate from exemplar" (spt estimate in the background)
//   wait-estimate            until it finished (its parameters and scale are the document's next frame)
//   print-command            prints the `spt render` / `spt synth` command of the view
//   mark NAME                a {"mark": NAME, "frame"} line in --stats (benchmark phases)
//   quit
// Blank lines and lines starting with '#' are ignored. A bad line is refused before the window
// opens (FILE:LINE: reason).
#include <filesystem>
#include <string>
#include <vector>

namespace spt::viewer {

class ViewerApp;

struct ScriptAction {
  int line = 0;
  std::string verb;
  std::vector<std::string> args;
};

class Script {
 public:
  // Throws std::invalid_argument ("FILE:LINE: ...") for a missing file or a bad line.
  static Script load(const std::filesystem::path& file);
  static Script parse(const std::string& text, const std::string& name);

  // Runs actions until one must wait for later frames; called once per frame.
  void step(ViewerApp& app);
  bool finished() const { return next_ >= actions_.size(); }
  // A wait-idle that timed out (the run's exit code is then non-zero).
  bool failed() const { return failed_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<ScriptAction> actions_;
  size_t next_ = 0;
  // State of the action in progress.
  bool started_ = false;
  int framesLeft_ = 0, framesTotal_ = 0;
  double startMs_ = 0, durationMs_ = 0;
  double doneX_ = 0, doneY_ = 0;
  bool failed_ = false;
};

}  // namespace spt::viewer
