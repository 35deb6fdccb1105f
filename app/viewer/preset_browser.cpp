#include "app/viewer/preset_browser.h"

#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/synthesis/recipe.h"
#include "engine/vk/buffer.h"
#include "engine/vk/sequence.h"

namespace spt::viewer {
namespace fs = std::filesystem;

namespace {
fs::path defaultCacheDir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (xdg && *xdg) return fs::path(xdg) / "spt" / "thumbnails";
  if (home && *home) return fs::path(home) / ".cache" / "spt" / "thumbnails";
  return fs::temp_directory_path() / "spt-thumbnails";
}
std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::vector<std::string> categories() {
  std::set<std::string> c;
  for (const auto& p : io::presets()) {
    const std::string n = p.name;
    c.insert(n.substr(0, n.find('/')));
  }
  std::vector<std::string> v{"all"};
  v.insert(v.end(), c.begin(), c.end());
  return v;
}
}  // namespace

PresetBrowser::PresetBrowser(vk::ContextOptions options) : options_(std::move(options)), cacheDir_(defaultCacheDir()) {
  options_.makeSurface = nullptr;
  options_.instanceExtensions.clear();
  options_.deviceExtensions.clear();
  thread_ = std::thread([this] { worker(); });
}

PresetBrowser::~PresetBrowser() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

size_t PresetBrowser::thumbnailsReady() {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t n = 0;
  for (const auto& [k, t] : thumbs_) n += t.ready;
  return n;
}

bool PresetBrowser::render(const std::string& name, std::vector<uint8_t>& bits) {
  const io::PresetEntry* e = io::findPreset(name);
  if (!e) return false;
  const std::string text = e->text;
  const fs::path file = cacheDir_ / (synthesis::textHash(text) + ".pbm");
  // P5 grey map on disk: kSize² bytes 0/1 after the header.
  if (std::ifstream in{file, std::ios::binary}) {
    std::string magic;
    int w = 0, h = 0, maxv = 0;
    in >> magic >> w >> h >> maxv;
    in.get();
    if (magic == "P5" && w == kSize && h == kSize) {
      bits.resize(size_t(kSize) * kSize);
      in.read(reinterpret_cast<char*>(bits.data()), std::streamsize(bits.size()));
      if (in) return true;
    }
  }
  if (!ctx_) {  // the worker's own context, made at its first render
    ctx_ = std::make_unique<vk::Context>(options_);
    pass_ = std::make_unique<pptbf::PptbfPass>(*ctx_, kSize, kSize);
    // One shader for every file: the general one, compiled once (no JIT per file's variant).
    pass_->setVariants(pptbf::PptbfPass::Variants::General);
    readback_ = std::make_unique<vk::Buffer>(*ctx_, size_t(kSize) * kSize * 4, vk::MemoryUse::Readback);
  }
  vk::Context& ctx = *ctx_;
  pptbf::PptbfPass& pass = *pass_;
  const pptbf::Params params = pptbf::parseParams(text, name);
  pass.setParams(params);
  const pptbf::Window w{0, 0, 400.0 / kSize, kSize, kSize};  // the reference window, subsampled
  ctx.submit([&](vk::Sequence& seq) {
    pass.record(seq, w);
    vk::recordCopy(seq, pass.field(), *readback_, size_t(kSize) * kSize * 4);
    vk::transferBarrier(seq);
  });
  const auto* v = static_cast<const float*>(readback_->mapped());
  const std::vector<float> field(v, v + kSize * kSize);
  const pptbf::ThresholdStats st = pptbf::computeThresholdStats(field, params.threshold);
  bits.assign(size_t(kSize) * kSize, 0);
  for (int j = 0; j < kSize; ++j)
    for (int i = 0; i < kSize; ++i) bits[size_t(kSize - 1 - j) * kSize + i] = pptbf::binaryAt(field[size_t(j) * kSize + i], st) ? 1 : 0;
  std::error_code ec;
  fs::create_directories(cacheDir_, ec);
  std::string data = "P5\n" + std::to_string(kSize) + " " + std::to_string(kSize) + "\n1\n";
  data.append(bits.begin(), bits.end());
  try {
    io::writeTextFile(file, data);
  } catch (const std::exception&) {
    // A read-only cache: the thumbnail is rendered again next time.
  }
  return true;
}

void PresetBrowser::worker() {
  for (;;) {
    std::string name;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) break;
      name = queue_.front();
      queue_.pop_front();
    }
    std::vector<uint8_t> bits;
    bool ok = false;
    try {
      ok = render(name, bits);
    } catch (const std::exception&) {
      ok = false;  // no thumbnail; the list still works
    }
    if (!ok) {
      std::lock_guard<std::mutex> lock(mutex_);
      thumbs_[name].ready = false;
      continue;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    Thumb& t = thumbs_[name];
    t.ready = ok;
    t.bits = std::move(bits);
  }
  // The worker's Vulkan objects die on its own thread, before the browser.
  readback_.reset();
  pass_.reset();
  ctx_.reset();
}

void PresetBrowser::drawThumb(const Thumb& t) {
  const float px = 1.5f;  // screen pixels per thumbnail pixel
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p, ImVec2(p.x + kSize * px, p.y + kSize * px), IM_COL32(20, 20, 20, 255));
  if (t.ready) {
    // White runs of each row as rectangles (a binary image needs few).
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize;) {
        if (!t.bits[size_t(y) * kSize + x]) {
          ++x;
          continue;
        }
        int e = x;
        while (e < kSize && t.bits[size_t(y) * kSize + e]) ++e;
        dl->AddRectFilled(ImVec2(p.x + x * px, p.y + y * px), ImVec2(p.x + e * px, p.y + (y + 1) * px),
                          IM_COL32(235, 235, 235, 255));
        x = e;
      }
  }
  ImGui::Dummy(ImVec2(kSize * px, kSize * px));
}

std::string PresetBrowser::draw(const std::string& current) {
  static const std::vector<std::string> cats = categories();
  std::string picked;
  ImGui::SetNextItemWidth(110);
  if (ImGui::BeginCombo("##category", cats[size_t(category_)].c_str())) {
    for (int i = 0; i < int(cats.size()); ++i)
      if (ImGui::Selectable(cats[size_t(i)].c_str(), i == category_)) category_ = i;
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1);
  ImGui::InputTextWithHint("##search", "search presets", search_, sizeof search_);
  const std::string needle = lower(search_);
  std::vector<const io::PresetEntry*> shown;
  for (const auto& p : io::presets()) {
    const std::string n = p.name;
    if (category_ > 0 && n.rfind(cats[size_t(category_)] + "/", 0) != 0) continue;
    if (!needle.empty() && lower(n).find(needle) == std::string::npos) continue;
    shown.push_back(&p);
  }
  ImGui::BeginChild("##presets", ImVec2(0, 220), true);
  ImGuiListClipper clipper;
  clipper.Begin(int(shown.size()), 32 * 1.5f + ImGui::GetStyle().ItemSpacing.y);
  while (clipper.Step())
    for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
      const std::string name = shown[size_t(i)]->name;
      Thumb copy;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        Thumb& t = thumbs_[name];
        if (!t.requested) {
          t.requested = true;
          queue_.push_back(name);
          wake_.notify_one();
        }
        copy = t;
      }
      ImGui::PushID(i);
      drawThumb(copy);
      ImGui::SameLine();
      if (ImGui::Selectable(name.c_str(), name == current, 0, ImVec2(0, 32 * 1.5f))) picked = name;
      ImGui::PopID();
    }
  ImGui::EndChild();
  ImGui::Text("%zu of %zu presets", shown.size(), io::presets().size());
  return picked;
}

}  // namespace spt::viewer
