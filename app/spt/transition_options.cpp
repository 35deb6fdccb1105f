#include "app/spt/transition_options.h"

#include <chrono>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/presets.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/threshold_reference.h"

namespace spt::cli {
namespace fs = std::filesystem;

void TransitionOptions::addOptions(CLI::App& cmd) {
  cmd.add_option("--to", to,
                 "Transition to structure B: a parameter file or a preset name (docs/transitions.md); needs --t or "
                 "--transition");
  auto* tt = cmd.add_option("--t", t, "With --to: one t in [0, 1] for the whole window (0 = this structure, 1 = B)");
  auto* tr = cmd.add_option("--transition", transition,
                            "With --to: t over the plane, in world units: linear:X0,Y0,X1,Y1 | radial:CX,CY,R0,R1 | "
                            "image:FILE:X0,Y0,W,H (grey image over that rectangle, t = 0 outside)");
  tt->excludes(tr);
}

void TransitionOptions::check() const {
  if (to.empty() && (!t.empty() || !transition.empty()))
    throw InputError(std::string(!t.empty() ? "--t" : "--transition") + " needs --to B (the structure to go to)");
  if (!to.empty() && t.empty() && transition.empty())
    throw InputError("--to " + to + ": give --t T (one t for the window) or --transition SPEC (t over the plane)");
}

pptbf::Params TransitionOptions::loadTo() const {
  if (fs::exists(to)) return pptbf::loadParams(to);
  if (const io::PresetEntry* e = io::findPreset(to)) return pptbf::parseParams(e->text, "preset " + std::string(e->name));
  throw InputError("--to " + to + ": neither a readable parameter file nor a preset (" + unknownPresetMessage(to) + ")");
}

pptbf::TransitionMap TransitionOptions::map() const {
  if (!t.empty()) return pptbf::constantTransition(parseNumber(t, "--t", 0.0, 1.0), "--t");
  return pptbf::parseTransition(transition, "--transition");
}

std::vector<fs::path> TransitionOptions::inputFiles() const {
  std::vector<fs::path> f;
  if (!to.empty() && fs::exists(to)) f.push_back(to);
  if (transition.rfind("image:", 0) == 0) {
    const std::string rest = transition.substr(6);
    const size_t c = rest.rfind(':');
    if (c != std::string::npos) f.push_back(rest.substr(0, c));
  }
  return f;
}

TransitionOptions::Loaded TransitionOptions::load(const pptbf::Params& from, bool thresholdOverride) const {
  check();
  Loaded l;
  if (!active()) return l;
  l.to = loadTo();
  l.map = map();
  if (thresholdOverride) l.to.threshold = from.threshold;
  return l;
}

std::string TransitionOptions::describeTo() const { return fs::exists(to) ? to : "preset " + to; }

void setTransitionSides(TransitionWindow& w, const std::vector<float>& statsA, const pptbf::Params& a,
                        const std::vector<float>& statsB, const pptbf::Params& b, pptbf::PercentileMode mode) {
  w.statsA = pptbf::computeThresholdStats(statsA, a.threshold, mode);
  w.statsB = pptbf::computeThresholdStats(statsB, b.threshold, mode);
  w.thresholdA = structure::rawThreshold(w.statsA);
  w.thresholdB = structure::rawThreshold(w.statsB);
  w.sideA = pptbf::blendSide(statsA, w.thresholdA);
  w.sideB = pptbf::blendSide(statsB, w.thresholdB);
}

TransitionWindow renderTransitionWindow(vk::Context& ctx, const pptbf::Params& a, const pptbf::Params& b,
                                        const pptbf::TransitionMap& map, const pptbf::Window& window,
                                        const pptbf::Window& stats, pptbf::PercentileMode mode, bool labels,
                                        const pptbf::Progress& progress) {
  TransitionWindow w;
  // Each side's threshold and scale come from its own statistics window (the plain PPTBF there).
  pptbf::FieldRenderer renderer(ctx);
  setTransitionSides(w, renderer.render(a, stats, false).value, a, renderer.render(b, stats, false).value, b, mode);
  w.t = pptbf::transitionField(map, window);
  pptbf::TransitionPass pass(ctx, window.width, window.height);
  pass.setParams(a, b);
  pass.setBlendSides(w.sideA, w.sideB);
  const auto t0 = std::chrono::steady_clock::now();
  w.image = pptbf::TransitionRenderer(ctx).render(pass, window, w.t, labels, progress);
  w.deviceMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return w;
}

bool transitionBinaryAt(const TransitionWindow& w, size_t k) {
  return w.image.value[k] > pptbf::transitionBlend(w.thresholdA, w.thresholdB, w.t[k], w.sideA, w.sideB);
}

uint8_t transitionFieldByte(const TransitionWindow& w, size_t k) {
  pptbf::ThresholdStats s = w.statsA;
  s.fmax = pptbf::transitionBlend(w.statsA.fmax, w.statsB.fmax, w.t[k], w.sideA, w.sideB);
  return pptbf::fieldByte(w.image.value[k], s);
}

}  // namespace spt::cli
