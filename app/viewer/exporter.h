#pragma once
// Exporter: the current view, or a larger region at any size, written to PNG / EXR in the
// background — on a thread with its own Vulkan context (the window's queue stays free), by the
// same code paths as `spt render` (FieldRenderer + the statistics window + binaryAt / fieldByte)
// and `spt synth` (synthesis::Session + the same outputs), so the files are identical to theirs.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/viewer/view_mode.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/vk/context.h"

namespace spt::viewer {

struct ExportJob {
  std::string path;       // .png or .exr (field: raw floats); texture: a directory (spt synth --out)
  ViewMode mode = ViewMode::Binary;
  pptbf::Params params;   // with params.threshold = the foreground fraction in use
  pptbf::Window window;   // structure modes: world window
  // Texture mode: spt synth's inputs.
  std::string exemplar, structure;
  int originX = 0, originY = 0, width = 0, height = 0;
  std::optional<double> threshold;
  double chi = 1, epsilon = 0.02;
  uint32_t seed = 1;
  int labels = 1;
  std::string paramsSource, paramsName;  // "preset" + name | "file" + path (texture recipes)
};

class Exporter {
 public:
  explicit Exporter(vk::ContextOptions options);
  ~Exporter();  // cancels a running export (nothing is written) and waits for its thread
  // Refuses (false, `error` set) while another export runs or when the job is invalid.
  bool start(ExportJob job, std::string& error);
  bool busy() const { return busy_.load(); }
  double progress() const { return progress_.load(); }
  // The outcome of the last finished export, once: "" while running or already taken.
  std::optional<std::string> takeResult(bool& failed);
  // Stops a running export at its next band / tile: nothing is written (the viewer quits).
  void cancel() { cancel_ = true; }

 private:
  void run(ExportJob job);
  void runTexture(const ExportJob& job);
  vk::ContextOptions options_;
  std::thread thread_;
  std::atomic<bool> busy_{false}, cancel_{false};
  std::atomic<double> progress_{0};
  std::mutex mutex_;
  std::optional<std::string> result_;
  bool failed_ = false;
};

}  // namespace spt::viewer
