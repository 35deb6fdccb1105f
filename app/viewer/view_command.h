#pragma once
// `spt view`: the interactive viewer, a subcommand of the spt executable (app/viewer/).
#include <CLI/CLI.hpp>

#include "app/spt/cli_common.h"

namespace spt::cli {

void addViewCommand(CLI::App& app, Globals& globals);
// `spt bench view`: the viewer's targets (issue 14 item 7) from a fixed script.
void addBenchView(CLI::App& bench, Globals& globals);

}  // namespace spt::cli
