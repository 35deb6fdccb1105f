#pragma once
// Plain C++ reference of every synthesis kernel, mirroring shaders/synth_*.comp line by line
// (same integer arithmetic, same candidate order), for the GPU == reference tests. Slow; meant
// for small windows.
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <vector>

#include "engine/synthesis/common.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"

namespace spt::synthesis::reference {

// One level's coordinate map over its plan rectangle: s[(y − y0)·w + (x − x0)], finest exemplar
// pixels (column, row from the bottom).
struct LevelState {
  Rect rect;
  std::vector<glm::ivec2> s;
};

// synth_init.comp: structure-guided block initialization at the coarsest level.
void initialize(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan,
                const std::vector<glm::vec4>& guidance, LevelState& out);
// The jitter offset ⌊spacing·r·H(p) + ½⌋ of synth_upsample.comp (before clamping).
glm::ivec2 jitterOffset(const Params& p, int level, int spacing, glm::ivec2 pos);
// synth_upsample.comp: parent == nullptr jitters `out` in place (coarsest level).
void upsampleJitter(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan,
                    const LevelState* parent, LevelState& out);
// synth_correct.comp + synth_commit.comp: one sub-pass of parity class `parity` (0/1, 0/1).
void correctionSubPass(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan, int pass,
                       glm::ivec2 parity, const std::vector<glm::vec4>& guidance, LevelState& state);

// The whole pipeline for one window: the window's finest coordinate map (row-major, bottom-up).
std::vector<glm::ivec2> synthesize(const ExemplarAnalysis& ex, const Params& p, const Rect& window,
                                   const HostGuidanceFn& guidance);

}  // namespace spt::synthesis::reference
