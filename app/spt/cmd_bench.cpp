// spt bench: headless benchmarks (table on stdout, JSON with --json). Each stage adds its own
// subcommand: bench pptbf (here), bench structure, bench synth.
#include "app/spt/bench_common.h"
#include "app/spt/commands.h"

namespace spt::cli {

void addBenchCommand(CLI::App& app, Globals& g) {
  auto* bench = app.add_subcommand("bench", "Benchmarks: device time (timestamp queries), wall time, JSON report");
  bench->require_subcommand(1);
  addBenchPptbf(*bench, g);
  addBenchStructure(*bench, g);
  addBenchSynth(*bench, g);
}

}  // namespace spt::cli
