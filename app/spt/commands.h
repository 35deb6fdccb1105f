#pragma once
// Subcommand registration: each cmd_*.cpp adds one subcommand to the CLI11 app.
#include <CLI/CLI.hpp>

#include <string>

#include "app/spt/cli_common.h"
#include "engine/structure/structure_make.h"

namespace spt::cli {

void addPresetsCommand(CLI::App& app, Globals& globals);
void addRenderCommand(CLI::App& app, Globals& globals);
void addMorphCommand(CLI::App& app, Globals& globals);
void addStructureCommand(CLI::App& app, Globals& globals);
void addBenchStructure(CLI::App& bench, Globals& globals);
void addBenchCommand(CLI::App& app, Globals& globals);
void addBenchPptbf(CLI::App& bench, Globals& globals);
void addBenchTransition(CLI::App& bench, Globals& globals);
void addSynthCommand(CLI::App& app, Globals& globals);
void addBenchSynth(CLI::App& bench, Globals& globals);
void addDbCommand(CLI::App& app, Globals& globals);
void addEstimateCommand(CLI::App& app, Globals& globals);

std::string unknownPresetMessage(const std::string& name);

// `spt structure make`'s job with its checks (one-line InputError: unreadable, uniform, one-colour
// result), without writing: also `spt synth --estimate`'s structure when none is given.
structure::MadeStructure makeCheckedStructure(const std::string& photo, const structure::MakeOptions& options);

}  // namespace spt::cli
