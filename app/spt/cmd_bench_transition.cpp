// spt bench transition: the interpolated PPTBF (TransitionPass) against one PPTBF evaluation
// (PptbfPass) of the same window, per pair of presets and size; the bound is
// transition ≤ 2.2× one evaluation (docs/transitions.md, docs/performance.md).
#include <cstdio>
#include <memory>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/transition.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamps.h"

namespace spt::cli {
namespace {

struct BenchTransitionArgs {
  std::string pairs = "cells/stones_seg_scrop:grains/whiteash_seg_scrop,lines/phasor_seg_scrop:dots/TexturesCom_MetalRivets0059_1_S_seg_scrop";
  std::string sizes = "256,512";
  int repeat = 3;
  std::string sideVariants = "auto";
  std::string json;
};

// One recorded pass, timed: device milliseconds (timestamps) and the process's CPU milliseconds
// from recording to the end of the wait (on lavapipe: the device's work, steadier than device
// time on a shared machine); medians of `repeat`, after one warm-up run.
struct Timing {
  double device = 0, cpu = 0;
};
template <class Record>
Timing timePass(vk::Context& ctx, int repeat, const Record& record) {
  vk::Timestamps ts(ctx, 2);
  std::vector<double> dev, cpu;
  for (int r = 0; r <= repeat; ++r) {
    const double c0 = processCpuMs();
    vk::Sequence seq(ctx);
    ts.reset(seq);
    ts.write(seq, 0);
    record(seq);
    ts.write(seq, 1);
    seq.submit();
    seq.wait();
    if (r == 0) continue;
    cpu.push_back(processCpuMs() - c0);
    dev.push_back(ts.elapsedMs(0, 1));
  }
  return {median(dev), median(cpu)};
}

void runBenchTransition(const BenchTransitionArgs& a, const Globals& g) {
  const std::vector<int> sizes = parseIntList(a.sizes, "--sizes", 16, 4096);
  if (a.repeat < 1 || a.repeat > 100) throw InputError("--repeat " + std::to_string(a.repeat) + ": must be in 1..100");
  std::vector<std::pair<pptbf::Params, pptbf::Params>> pairs;
  std::vector<std::string> names;
  for (const std::string& p : parseNameList(a.pairs, "--pairs")) {
    const size_t c = p.find(':');
    if (c == std::string::npos) throw InputError("--pairs '" + p + "': each pair is A:B (two preset names)");
    const auto ab = loadPresets({p.substr(0, c), p.substr(c + 1)});
    pairs.emplace_back(ab[0], ab[1]);
    names.push_back(p);
  }
  vk::Context ctx(contextOptions(g));
  nlohmann::json records = nlohmann::json::array();
  std::printf("%-70s %6s %5s %9s %9s %9s %10s %10s %10s %7s %7s %7s %7s\n", "pair", "size", "time", "A ms", "B ms",
              "A+B ms", "t=0.5 ms", "linear ms", "narrow ms", "ratio", "lin/one", "nar/one", "/(A+B)");
  for (size_t i = 0; i < pairs.size(); ++i)
    for (int s : sizes) {
      const pptbf::Window w{0.0, 0.0, 400.0 / s, s, s};
      pptbf::PptbfPass plain(ctx, s, s);
      plain.setParams(pairs[i].first);
      const Timing tA = timePass(ctx, a.repeat, [&](vk::Sequence& seq) { plain.record(seq, w); });
      plain.setParams(pairs[i].second);
      const Timing tB = timePass(ctx, a.repeat, [&](vk::Sequence& seq) { plain.record(seq, w); });
      pptbf::TransitionPass tp(ctx, s, s);
      tp.setParams(pairs[i].first, pairs[i].second);
      if (a.sideVariants != "auto")
        tp.setSideOptions(true, false,
                          a.sideVariants == "general" ? pptbf::PptbfPass::Variants::General
                                                      : pptbf::PptbfPass::Variants::SpecializedAlways);
      const std::vector<float> half(size_t(s) * s, 0.5f);
      const Timing tHalf = timePass(ctx, a.repeat, [&](vk::Sequence& seq) { tp.record(seq, w, half); });
      // A linear map across the middle half of the window: a quarter A, a half band, a quarter B.
      const std::vector<float> lin = pptbf::transitionField(pptbf::parseTransition("linear:100,0,300,0"), w);
      const Timing tLin = timePass(ctx, a.repeat, [&](vk::Sequence& seq) { tp.record(seq, w, lin); });
      // A narrow band (a tenth of the window): the rest is each side's plain PptbfPass.
      const std::vector<float> narrow = pptbf::transitionField(pptbf::parseTransition("linear:180,0,220,0"), w);
      const Timing tNarrow = timePass(ctx, a.repeat, [&](vk::Sequence& seq) { tp.record(seq, w, narrow); });
      nlohmann::json record = {{"pair", names[i]}, {"size", s}};
      for (const bool cpu : {false, true}) {
        const auto pick = [cpu](const Timing& t) { return cpu ? t.cpu : t.device; };
        const double msA = pick(tA), msB = pick(tB), msHalf = pick(tHalf), msLin = pick(tLin), msNarrow = pick(tNarrow);
        const double one = std::max(msA, msB);  // one evaluation: the dearer side
        // Both sides' plain evaluations: what the transition would cost if each side cost one
        // evaluation of its own (its caches and variants; the cellular windows also march in place).
        const double sum = msA + msB;
        std::printf("%-70s %6d %5s %9.1f %9.1f %9.1f %10.1f %10.1f %10.1f %7.2f %7.2f %7.2f %7.2f\n", names[i].c_str(), s,
                    cpu ? "cpu" : "dev", msA, msB, sum, msHalf, msLin, msNarrow, msHalf / one, msLin / one,
                    msNarrow / one, msHalf / sum);
        const std::string x = cpu ? "_cpu" : "";
        record.update({{"plain_a" + x + "_ms", msA}, {"plain_b" + x + "_ms", msB},
                       {"transition_half" + x + "_ms", msHalf}, {"transition_linear" + x + "_ms", msLin},
                       {"transition_narrow" + x + "_ms", msNarrow}, {"ratio_half_to_one" + x, msHalf / one},
                       {"ratio_linear_to_one" + x, msLin / one}, {"ratio_narrow_to_one" + x, msNarrow / one},
                       {"ratio_half_to_sum" + x, msHalf / sum}});
      }
      records.push_back(record);
    }
  if (!a.json.empty())
    writeJsonReport(a.json, {{"benchmark", "transition"}, {"device", ctx.deviceName()}, {"side_variants", a.sideVariants},
                             {"records", records}});
}

}  // namespace

void addBenchTransition(CLI::App& bench, Globals& g) {
  auto a = std::make_shared<BenchTransitionArgs>();
  auto* cmd = bench.add_subcommand(
      "transition", "Interpolated PPTBF (TransitionPass) against one PPTBF evaluation of the same window: device time and CPU time");
  cmd->add_option("--pairs", a->pairs, "Comma-separated A:B preset pairs")->capture_default_str();
  cmd->add_option("--sizes", a->sizes, "Comma-separated square sizes")->capture_default_str();
  cmd->add_option("--repeat", a->repeat, "Timed runs per case (median; one extra warm-up run)")->capture_default_str();
  cmd->add_option("--side-variants", a->sideVariants,
                  "The side stages' shaders: auto (specialized per side, or the general ones where those are warm "
                  "and the specialized never ran here), general, specialized (compiled if need be)")
      ->check(CLI::IsMember({"auto", "general", "specialized"}))
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Write the records as JSON to this file");
  cmd->callback([a, &g] { runBenchTransition(*a, g); });
}

}  // namespace spt::cli
