// spt presets list [--class C] | spt presets show NAME
#include <cstdio>
#include <iostream>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/presets.h"

namespace spt::cli {

void addPresetsCommand(CLI::App& app, Globals&) {
  auto* cmd = app.add_subcommand("presets", "The published PPTBF parameter library (147 files)");
  cmd->require_subcommand(1);

  auto* list = cmd->add_subcommand("list", "List preset names (<class>/<name>)");
  auto cls = std::make_shared<std::string>();
  list->add_option("--class", *cls, "Only this class (cells, dots, folds, grains, lines, maps, networks, piles, tilings, waves)");
  list->callback([cls] {
    size_t n = 0;
    for (const io::PresetEntry& p : io::presets()) {
      std::string_view name = p.name;
      if (!cls->empty() && name.substr(0, name.find('/')) != *cls) continue;
      std::cout << name << "\n";
      ++n;
    }
    if (n == 0 && !cls->empty()) throw InputError("--class '" + *cls + "': no preset in that class");
  });

  auto* show = cmd->add_subcommand("show", "Print a preset's parameter file");
  auto name = std::make_shared<std::string>();
  show->add_option("NAME", *name, "Preset name, e.g. cells/stones_seg_scrop")->required();
  show->callback([name] {
    const io::PresetEntry* p = io::findPreset(*name);
    if (!p) throw InputError(unknownPresetMessage(*name));
    std::cout << p->text;
  });
}

std::string unknownPresetMessage(const std::string& name) {
  std::string msg = "--preset '" + name + "': no such preset (see 'spt presets list'); closest:";
  for (const std::string& s : io::similarPresets(name)) msg += " " + s;
  return msg;
}

}  // namespace spt::cli
