// spt presets list [--class C] | spt presets show NAME | spt presets warm [--jobs N]
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/presets.h"
#include "engine/pptbf/warm_up.h"

namespace spt::cli {

void addPresetsCommand(CLI::App& app, Globals& g) {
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

  auto* warm = cmd->add_subcommand(
      "warm", "Compile, once per machine, every shader variant the published files use (their first render then "
              "needs no JIT compile; run by scripts/demo.sh)");
  auto jobs = std::make_shared<int>(int(std::max(1u, std::thread::hardware_concurrency())));
  warm->add_option("--jobs", *jobs, "Parallel compilers (each with a Vulkan queue of its own)")->capture_default_str();
  auto shared = std::make_shared<bool>(false);
  warm->add_flag("--shared-only", *shared,
                 "Only the general shader and the cache pre-passes (any file renders with them until its own variants "
                 "are compiled): seconds instead of minutes");
  warm->callback([jobs, shared, &g] {
    if (*jobs < 1 || *jobs > 64) throw InputError("--jobs " + std::to_string(*jobs) + ": must be in 1..64");
    std::vector<pptbf::Params> files;
    for (const io::PresetEntry& p : io::presets()) files.push_back(pptbf::parseParams(p.text, p.name));
    std::unique_ptr<Progress> bar;
    const pptbf::WarmUpReport r = pptbf::warmUpPrograms(
        contextOptions(g), files, *jobs,
        [&](size_t done, size_t total) {
          if (!bar) bar = std::make_unique<Progress>("warm", total, g.quiet);
          bar->set(done);
        },
        *shared);
    if (bar) bar->finish();
    if (!g.quiet) {
      if (*shared) std::fprintf(stderr, "spt: the shared shader programs are compiled (%.1f s)\n", r.seconds);
      else std::fprintf(stderr, "spt: %zu shader variants for the %zu published files are compiled (%.1f s)\n",
                        r.variants, r.files, r.seconds);
    }
  });
}

std::string unknownPresetMessage(const std::string& name) {
  std::string msg = "--preset '" + name + "': no such preset (see 'spt presets list'); closest:";
  for (const std::string& s : io::similarPresets(name)) msg += " " + s;
  return msg;
}

}  // namespace spt::cli
