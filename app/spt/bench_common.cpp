#include "app/spt/bench_common.h"

#include <sstream>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/io/presets.h"

namespace spt::cli {

std::vector<std::string> parseNameList(const std::string& text, const std::string& what) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) throw InputError(what + " '" + text + "': empty item in the list");
    out.push_back(item);
  }
  if (out.empty()) throw InputError(what + ": empty list");
  return out;
}

std::vector<int> parseIntList(const std::string& text, const std::string& what, int lo, int hi) {
  std::vector<int> out;
  for (const std::string& s : parseNameList(text, what)) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (!end || *end || v < lo || v > hi)
      throw InputError(what + " '" + s + "': must be an integer in " + std::to_string(lo) + ".." +
                       std::to_string(hi));
    out.push_back(int(v));
  }
  return out;
}

std::vector<pptbf::Params> loadPresets(const std::vector<std::string>& names) {
  std::vector<pptbf::Params> params;
  for (const std::string& n : names) {
    const io::PresetEntry* e = io::findPreset(n);
    if (!e) throw InputError(unknownPresetMessage(n));
    params.push_back(pptbf::parseParams(e->text, "preset " + n));
  }
  return params;
}

void writeJsonReport(const std::string& path, const nlohmann::json& report) {
  io::checkWritable(path);
  io::writeTextFile(path, report.dump(2) + "\n");
}

}  // namespace spt::cli
