#pragma once
// warmUpPrograms: compiles, once per machine, every PPTBF shader variant a set of parameter files
// can use, so that their first render needs no JIT compile. lavapipe compiles a pipeline when it
// first runs (on its queue's one thread, 1–5 s for a pptbf variant) and keeps the machine code in
// Mesa's disk cache; spt remembers which programs ran (vk::Context::programIsWarm). The variants
// the files need are grouped (files that specialize alike share one), and `threads` workers, each
// with a Vulkan context (a queue) of its own, compile them side by side. `spt presets warm` runs
// it for the 147 published files (scripts/demo.sh and scripts/test.sh do, once).
#include <functional>
#include <span>

#include "engine/pptbf/params.h"
#include "engine/vk/context.h"

namespace spt::pptbf {

struct WarmUpReport {
  size_t files = 0, variants = 0;  // distinct specialized variants
  double seconds = 0;
};
// progress(done, total) after each variant. sharedOnly: only the programs every file shares (the
// general shader, which renders any file until its own variants are warm, and the cache
// pre-passes): seconds instead of minutes. Both include the general programs of the transition's
// side stages and its compose pass (TransitionPass).
WarmUpReport warmUpPrograms(const vk::ContextOptions& options, std::span<const Params> files, int threads,
                            const std::function<void(size_t, size_t)>& progress = {}, bool sharedOnly = false);

}  // namespace spt::pptbf
