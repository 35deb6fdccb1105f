#pragma once
// --to B (--t T | --transition SPEC): a transition from the command's structure A to B
// (docs/transitions.md), accepted by spt render, spt structure render and spt synth; and the
// host side of a rendered transition window (binary and display bytes with per-pixel thresholds).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/transition.h"
#include "engine/vk/context.h"

namespace spt::cli {

struct TransitionOptions {
  std::string to;          // a parameter file, or a preset name
  std::string t;           // a constant t
  std::string transition;  // a SPEC

  void addOptions(CLI::App& cmd);
  bool active() const { return !to.empty(); }
  // Checks the combination (--t / --transition need --to and exclude each other; --to needs one).
  void check() const;
  pptbf::Params loadTo() const;
  pptbf::TransitionMap map() const;
  // Files that outputs must never overwrite (B's parameter file, a map image).
  std::vector<std::filesystem::path> inputFiles() const;
  std::string describeTo() const;
  // check(), then B and the map when active (B's threshold = `from`'s when --threshold was given:
  // it sets both ends).
  struct Loaded {
    pptbf::Params to;
    pptbf::TransitionMap map;
  };
  Loaded load(const pptbf::Params& from, bool thresholdOverride) const;
};

// A transition window rendered on the device, with the statistics of both sides.
struct TransitionWindow {
  pptbf::FieldImage image;
  std::vector<float> t;
  pptbf::ThresholdStats statsA, statsB;
  float thresholdA = 0, thresholdB = 0;  // raw: binary = field > transitionBlend(A, B, t, sideA, sideB)
  pptbf::BlendSide sideA, sideB;         // pptbf::blendSide of each side's statistics field
  double deviceMs = 0;
};
// The statistics, thresholds and scales of both sides (fields: their statistics windows' PPTBF).
void setTransitionSides(TransitionWindow& w, const std::vector<float>& statsA, const pptbf::Params& a,
                        const std::vector<float>& statsB, const pptbf::Params& b, pptbf::PercentileMode mode);
TransitionWindow renderTransitionWindow(vk::Context& ctx, const pptbf::Params& a, const pptbf::Params& b,
                                        const pptbf::TransitionMap& map, const pptbf::Window& window,
                                        const pptbf::Window& stats, pptbf::PercentileMode mode, bool labels,
                                        const pptbf::Progress& progress = {});
// Pixel k of the window: foreground?; REF's display byte with the interpolated max.
bool transitionBinaryAt(const TransitionWindow& w, size_t k);
uint8_t transitionFieldByte(const TransitionWindow& w, size_t k);

}  // namespace spt::cli
