#pragma once
// PresetBrowser: the 147 published structures by category, with a search box and thumbnails.
// A thumbnail is the binary structure of the reference window at 32×32 (thresholded by its own
// percentile: a preview), rendered lazily when its row scrolls into view by a worker thread with
// its own Vulkan context (the window's queue stays free), and cached on disk
// ($XDG_CACHE_HOME/spt/thumbnails, keyed by the file's content).
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/vk/context.h"

namespace spt::pptbf {
class PptbfPass;
}
namespace spt::vk {
class Buffer;
}

namespace spt::viewer {

class PresetBrowser {
 public:
  explicit PresetBrowser(vk::ContextOptions options);
  ~PresetBrowser();
  PresetBrowser(const PresetBrowser&) = delete;
  PresetBrowser& operator=(const PresetBrowser&) = delete;
  // The browser's widgets in the current ImGui window; returns the preset clicked ("" if none).
  std::string draw(const std::string& current);
  // Thumbnails rendered or read so far (tests).
  size_t thumbnailsReady();

 private:
  static constexpr int kSize = 32;
  struct Thumb {
    bool requested = false, ready = false;
    std::vector<uint8_t> bits;  // kSize², 1 = foreground, top row first
  };
  void worker();
  bool render(const std::string& name, std::vector<uint8_t>& bits);
  void drawThumb(const Thumb& t);
  vk::ContextOptions options_;
  std::filesystem::path cacheDir_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::string> queue_;
  std::map<std::string, Thumb> thumbs_;
  bool stop_ = false;
  std::unique_ptr<vk::Context> ctx_;  // the worker's (made and destroyed on its thread)
  std::unique_ptr<pptbf::PptbfPass> pass_;
  std::unique_ptr<vk::Buffer> readback_;
  std::thread thread_;
  char search_[128] = "";
  int category_ = 0;
};

}  // namespace spt::viewer
