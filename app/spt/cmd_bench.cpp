// spt bench: headless benchmarks (table on stdout, JSON with --json). Each stage adds its own
// subcommand: bench pptbf (here), bench structure, bench synth.
#include "app/spt/bench_common.h"
#include "app/spt/commands.h"
#ifdef SPT_WITH_VIEWER
#include "app/viewer/view_command.h"
#endif

namespace spt::cli {

void addBenchCommand(CLI::App& app, Globals& g) {
  auto* bench = app.add_subcommand("bench", "Benchmarks: device time (timestamp queries), wall time, JSON report");
  bench->require_subcommand(1);
  addBenchPptbf(*bench, g);
  addBenchTransition(*bench, g);
  addBenchStructure(*bench, g);
  addBenchSynth(*bench, g);
#ifdef SPT_WITH_VIEWER
  addBenchView(*bench, g);
#endif
}

}  // namespace spt::cli
