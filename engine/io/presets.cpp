#include "engine/io/presets.h"

#include <algorithm>

namespace spt::io {

extern const PresetEntry kPresetEntries[];

std::span<const PresetEntry> presets() {
  size_t n = 0;
  while (kPresetEntries[n].name) ++n;
  return {kPresetEntries, n};
}

const PresetEntry* findPreset(std::string_view name) {
  constexpr std::string_view suffix = "_pptbf_params.txt";
  if (name.size() > suffix.size() && name.substr(name.size() - suffix.size()) == suffix)
    name.remove_suffix(suffix.size());
  for (const PresetEntry& p : presets())
    if (name == p.name) return &p;
  return nullptr;
}

namespace {
size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::vector<std::string> similarPresets(std::string_view name, size_t max) {
  std::vector<std::pair<size_t, std::string>> scored;
  for (const PresetEntry& p : presets()) {
    std::string_view n = p.name;
    // A name without its class matches the part after the slash.
    const size_t slash = n.find('/');
    size_t d = editDistance(name, n);
    if (name.find('/') == std::string_view::npos && slash != std::string_view::npos)
      d = std::min(d, editDistance(name, n.substr(slash + 1)));
    if (n.find(name) != std::string_view::npos) d = 0;
    scored.emplace_back(d, p.name);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (size_t i = 0; i < scored.size() && out.size() < max; ++i) out.push_back(scored[i].second);
  return out;
}

}  // namespace spt::io
