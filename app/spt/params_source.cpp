#include "app/spt/params_source.h"

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/presets.h"

namespace spt::cli {

void ParamsSource::addOptions(CLI::App& cmd) {
  auto* p = cmd.add_option("--params", paramsFile, "PPTBF parameter file (the published two-line format)");
  auto* q = cmd.add_option("--preset", preset, "A published structure, e.g. cells/stones_seg_scrop (spt presets list)");
  p->excludes(q);
}

pptbf::Params ParamsSource::load() const {
  if (paramsFile.empty() && preset.empty())
    throw InputError("no structure given: use --params FILE or --preset NAME");
  if (!preset.empty()) {
    const io::PresetEntry* e = io::findPreset(preset);
    if (!e) throw InputError(unknownPresetMessage(preset));
    return pptbf::parseParams(e->text, "preset " + std::string(e->name));
  }
  return pptbf::loadParams(paramsFile);
}

std::vector<std::filesystem::path> ParamsSource::inputFiles() const {
  if (paramsFile.empty()) return {};
  return {paramsFile};
}

std::string ParamsSource::describe() const {
  return preset.empty() ? paramsFile : "preset " + preset;
}

}  // namespace spt::cli
