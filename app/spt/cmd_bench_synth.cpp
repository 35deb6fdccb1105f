// spt bench synth: speed and quality of `spt synth` (the PPTBF guidance on the device + the
// pyramid synthesis), table on stdout, JSON with --json.
//   speed:   a 1024² RGB texture from a 512² exemplar (asphalt, alpha dropped) end to end
//            (analysis + guidance set-up + synthesis + readback; cold = with pipeline creation),
//            a 5-map material (albedo + height, normal, roughness, AO derived from it) vs RGB,
//            and χ / ε / threshold changes that re-run only the synthesis (the PPTBF evaluation
//            count and the exemplar analysis are reported to show they are not redone);
//   quality: (--quality) asphalt and cells (tests/data/exemplars/NAME/{exemplar,structure}.png,
//            pptbf_params.txt) at 1024² and 900²: structure adherence, patch-energy ratio, largest
//            verbatim region, colour-histogram EMD (engine/synthesis/quality.h), χ = 1;
//   peer:    --score-coords FILE --score-case NAME scores another tool's coordinate map (EXR/PNG,
//            R = column, G = row from the top, in pixels; or normalized to [0, 1] with
//            --score-normalized) on the same target with the same metrics.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/synth_output.h"
#include "spt_version.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/synthesis/procedural_guidance.h"
#include "engine/synthesis/quality.h"
#include "engine/synthesis/session.h"
#include "engine/synthesis/synthesizer.h"

#ifndef SPT_SOURCE_DIR_FOR_BENCH
#define SPT_SOURCE_DIR_FOR_BENCH "."
#endif

namespace spt::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct BenchSynthArgs {
  bool quality = false;
  std::string sizes = "1024", qualitySizes = "1024,900", json, data, scoreCoords, scoreCase = "asphalt", scoreRecipe;
  bool scoreNormalized = false;
  int repeats = 3;
};

fs::path dataDir(const BenchSynthArgs& a) {
  if (!a.data.empty()) return a.data;
  for (fs::path p : {fs::path("tests/data/exemplars"), fs::path(SPT_SOURCE_DIR_FOR_BENCH) / "tests/data/exemplars"})
    if (fs::is_directory(p / "asphalt")) return p;
  throw InputError("bench synth: tests/data/exemplars not found; run from the repository root or give --data DIR");
}

synthesis::Recipe caseJob(const fs::path& dir, const std::string& name, int size) {
  synthesis::Session::Builder b;
  b.exemplar(dir / name / "exemplar.png").structure(dir / name / "structure.png").params(dir / name / "pptbf_params.txt");
  b.size(size, size);
  return b.recipe();
}

io::Image dropAlpha(const io::Image& im) {
  if (im.channels != 4) return im;
  io::Image o{im.width, im.height, 3, std::vector<float>(size_t(im.width) * im.height * 3), im.bitsPerChannel};
  for (size_t i = 0; i < size_t(im.width) * im.height; ++i)
    for (int c = 0; c < 3; ++c) o.pixels[i * 3 + c] = im.pixels[i * 4 + c];
  return o;
}

// Four stand-in material maps derived from the albedo (height, normal, roughness, AO).
std::vector<io::Image> derivedMaps(const io::Image& a) {
  const int w = a.width, h = a.height;
  auto lum = [&](int x, int y) {
    x = std::clamp(x, 0, w - 1);
    y = std::clamp(y, 0, h - 1);
    const float* p = &a.pixels[(size_t(y) * w + x) * a.channels];
    return a.channels >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
  };
  io::Image height{w, h, 1, std::vector<float>(size_t(w) * h), 8}, normal{w, h, 3, std::vector<float>(size_t(w) * h * 3), 8},
      rough = height, ao = height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * w + x;
      const float l = lum(x, y);
      height.pixels[i] = l;
      rough.pixels[i] = 1.0f - l;
      float s = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) s += lum(x + dx, y + dy);
      ao.pixels[i] = std::min(1.0f, s / 25.0f + 0.2f);
      const float gx = lum(x + 1, y) - lum(x - 1, y), gy = lum(x, y + 1) - lum(x, y - 1);
      const float n = std::sqrt(gx * gx + gy * gy + 1.0f);
      normal.pixels[i * 3 + 0] = 0.5f - 0.5f * gx / n;
      normal.pixels[i * 3 + 1] = 0.5f + 0.5f * gy / n;
      normal.pixels[i * 3 + 2] = 0.5f + 0.5f / n;
    }
  return {height, normal, rough, ao};
}

// A coordinate image (R = column, G = row from the top), or texture-synthesis's transform file
// (u32: magic 0x12340001, width, height, maps, per map width height, then x, y, map per pixel,
// rows from the top), as a 2-channel image of pixel coordinates.
io::Image readCoordinateMap(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  uint32_t head[4] = {0, 0, 0, 0};
  if (f && f.read(reinterpret_cast<char*>(head), sizeof head) && head[0] == 0x12340001u) {
    const uint32_t w = head[1], h = head[2], n = head[3];
    if (w == 0 || h == 0 || w > 65536 || h > 65536 || n == 0 || n > 64) throw InputError(p.string() + ": bad transform header");
    std::vector<uint32_t> dims(size_t(n) * 2), buf(size_t(w) * h * 3);
    if (!f.read(reinterpret_cast<char*>(dims.data()), dims.size() * 4) || !f.read(reinterpret_cast<char*>(buf.data()), buf.size() * 4))
      throw InputError(p.string() + ": truncated transform file");
    io::Image im{int(w), int(h), 2, std::vector<float>(size_t(w) * h * 2), 32};
    for (size_t i = 0; i < size_t(w) * h; ++i) {
      im.pixels[i * 2] = float(buf[i * 3]);
      im.pixels[i * 2 + 1] = float(buf[i * 3 + 1]);
    }
    return im;
  }
  return io::readImage(p);
}

struct Run {
  std::unique_ptr<synthesis::Session> session;
  const synthesis::ExemplarAnalysis* ex = nullptr;
  synthesis::ProceduralGuidance* guide = nullptr;
  synthesis::Synthesizer* syn = nullptr;
  double analysisS = 0, guideS = 0, guideOwnS = 0, firstS = 0, warmS = 0;
  synthesis::SynthesisResult result;
  std::vector<std::pair<const char*, double>> passMs;  // device time per kind of pass, last warm run
  std::vector<std::pair<const char*, double>> firstPassMs;  // the same, first run (PPTBF evaluated)
  std::vector<double> levelMs;                          // device time per level, last warm run
};

Run runCase(vk::Context& ctx, const synthesis::Recipe& job, const synthesis::SessionInputs& in, int repeats) {
  Run r;
  // As spt synth: the analysis and the guidance set-up overlap (the Session's constructor).
  const double t0 = nowSeconds();
  r.session = std::make_unique<synthesis::Session>(ctx, job, in);
  r.ex = &r.session->exemplar();
  r.guide = &r.session->guidance();
  r.syn = &r.session->synthesizer();
  r.analysisS = r.session->analysisSeconds();
  r.guideOwnS = r.session->guidanceSeconds();
  r.guideS = (nowSeconds() - t0) - r.analysisS;  // beyond the analysis (and the synthesizer's set-up)
  const synthesis::Rect w{job.originX, job.originY, job.width, job.height};
  double t = 0;
  t = nowSeconds();
  r.result = r.syn->synthesize(w, *r.guide, true);
  r.firstS = nowSeconds() - t;
  r.firstPassMs = r.syn->lastPassTimings();
  std::vector<double> warm;
  for (int i = 0; i < repeats; ++i) {
    t = nowSeconds();
    r.syn->synthesize(w, *r.guide, true);
    warm.push_back(nowSeconds() - t);
  }
  r.warmS = median(warm);
  r.passMs = r.syn->lastPassTimings();
  r.levelMs = r.syn->lastTimings();
  return r;
}

std::vector<glm::vec4> targetGuidance(Run& r, const synthesis::Rect& w) {
  return r.guide->readWindow(synthesis::planLevels(w, r.syn->params(), r.syn->levels())[0].rect, w);
}

json qualityJson(const synthesis::QualityReport& q) {
  return json{{"structure_adherence", q.structureAdherence}, {"patch_energy_ratio", q.patchEnergyRatio},
              {"patch_energy", q.patchEnergy}, {"exemplar_patch_energy", q.exemplarPatchEnergy},
              {"largest_verbatim", q.largestVerbatim}, {"colour_emd", q.colourEmd}, {"border_share", q.borderShare},
              {"duplicate_share", q.duplicateShare}};
}

double kPeerEnergy(const std::string& name) { return name == "cells" ? 0.50 : 0.62; }

void runBenchSynth(const BenchSynthArgs& a, const Globals& g) {
  const std::vector<int> sizes = parseIntList(a.sizes, "--sizes", 64, 8192);
  const fs::path dir = dataDir(a);
  if (!a.json.empty()) io::checkWritable(a.json);
  vk::Context ctx(contextOptions(g));
  json report{{"device", ctx.deviceName()}, {"driver", ctx.driverDescription()}, {"spt_version", SPT_VERSION}};

  if (!a.scoreCoords.empty()) {
    // Score another tool's coordinate map on our target, with our metrics.
    const bool fromRecipe = !a.scoreRecipe.empty();
    if (!fromRecipe && a.scoreCase != "asphalt" && a.scoreCase != "cells")
      throw InputError("--score-case must be asphalt or cells (or give --score-recipe)");
    io::Image c = readCoordinateMap(a.scoreCoords);
    // The target: a bundled case at the default scale, or the inputs and options of an spt synth run.
    synthesis::Recipe job = fromRecipe ? synthesis::Recipe::load(a.scoreRecipe) : caseJob(dir, a.scoreCase, c.width);
    job.width = c.width;
    job.height = c.height;
    synthesis::SessionInputs in = synthesis::loadInputs(job, fromRecipe);
    if (!fromRecipe) job.scale = synthesis::defaultScale(in.exemplar.width);
    Run r;
    r.session = std::make_unique<synthesis::Session>(ctx, job, in);
    r.ex = &r.session->exemplar();
    r.guide = &r.session->guidance();
    r.syn = &r.session->synthesizer();
    const synthesis::Rect w{0, 0, c.width, c.height};
    const auto tg = targetGuidance(r, w);
    std::vector<glm::ivec2> coords(size_t(w.area()));
    std::vector<glm::vec4> albedo(size_t(w.area()));
    const int ew = r.ex->width, eh = r.ex->height;
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        const int fy = c.height - 1 - y;  // file row of bottom-up row y
        float cx = c.at(x, fy, 0), cy = c.channels > 1 ? c.at(x, fy, 1) : 0.0f;
        if (a.scoreNormalized) {
          cx *= float(ew);
          cy *= float(eh);
        }
        const int ix = std::clamp(int(std::floor(cx)), 0, ew - 1), iy = std::clamp(int(std::floor(cy)), 0, eh - 1);
        const glm::ivec2 u(ix, eh - 1 - iy);  // bottom-up exemplar row
        coords[size_t(y) * c.width + x] = u;
        albedo[size_t(y) * c.width + x] = glm::vec4(r.ex->maps[0].rgba[(size_t(u.y) * ew + u.x) * 4 + 0],
                                                    r.ex->maps[0].rgba[(size_t(u.y) * ew + u.x) * 4 + 1],
                                                    r.ex->maps[0].rgba[(size_t(u.y) * ew + u.x) * 4 + 2], 1.0f);
      }
    const auto q = synthesis::measureQuality(coords, albedo, c.width, c.height, tg, *r.ex);
    std::printf("score %s (%s, %dx%d): adherence %.4f  energy ratio %.3f  largest verbatim %.3f %%  colour EMD %.4f  "
                "border %.3f %%  duplicates %.3f %%\n",
                a.scoreCoords.c_str(), (fromRecipe ? a.scoreRecipe : a.scoreCase).c_str(), c.width, c.height, q.structureAdherence, q.patchEnergyRatio,
                100 * q.largestVerbatim, q.colourEmd, 100 * q.borderShare, 100 * q.duplicateShare);
    report["score"] = qualityJson(q);
    report["score"]["case"] = fromRecipe ? a.scoreRecipe : a.scoreCase;
    report["score"]["coords"] = a.scoreCoords;
    if (!a.json.empty()) writeJsonReport(a.json, report);
    return;
  }

  // ---- speed ----
  json speed = json::array();
  for (int size : sizes) {
    synthesis::Recipe job = caseJob(dir, "asphalt", size);
    synthesis::SessionInputs in = synthesis::loadInputs(job, false);
    in.exemplar = dropAlpha(in.exemplar);
    job.scale = synthesis::defaultScale(in.exemplar.width);
    Run rgb = runCase(ctx, job, in, a.repeats);
    const double rgbEnd = rgb.analysisS + rgb.guideS + rgb.firstS;
    // 5-map material.
    synthesis::Recipe mjob = job;
    synthesis::SessionInputs min = in;
    min.maps = derivedMaps(in.exemplar);
    for (const char* n : {"height", "normal", "roughness", "ao"}) mjob.maps.push_back({n, job.exemplar, ""});
    Run mat = runCase(ctx, mjob, min, a.repeats);
    const double matEnd = mat.analysisS + mat.guideS + mat.firstS;
    // Re-runs after a change of χ, ε, threshold: only the passes after the field + synthesis.
    const synthesis::Rect w{0, 0, size, size};
    json reruns = json::object();
    const long long evals0 = rgb.guide->pptbfEvaluations();
    auto rerun = [&](const char* what, const std::function<void()>& change) {
      change();
      const double t = nowSeconds();
      rgb.syn->synthesize(w, *rgb.guide, true);
      const double s = nowSeconds() - t;
      reruns[what] = {{"seconds", s}, {"pptbf_evaluations_added", rgb.guide->pptbfEvaluations() - evals0}};
      return s;
    };
    const double tChi = rerun("chi", [&] { rgb.guide->setChi(0.5f); });
    const double tEps = rerun("epsilon", [&] { rgb.guide->setEpsilon(0.05); });
    const double tThr = rerun("threshold", [&] { rgb.guide->setForegroundFraction(std::min(1.0, job.threshold + 0.05)); });
    std::printf("speed %dx%d from %dx%d RGB on %s (%d levels)\n", size, size, rgb.ex->width, rgb.ex->height,
                ctx.deviceName().c_str(), rgb.ex->levels);
    std::printf("  RGB      end to end %.2f s (analysis %.2f, guidance set-up %.2f beyond it (%.2f of its own, overlapped), first synthesis %.2f); warm synthesis %.2f s\n",
                rgbEnd, rgb.analysisS, rgb.guideS, rgb.guideOwnS, rgb.firstS, rgb.warmS);
    std::printf("  5 maps   end to end %.2f s (analysis %.2f, first synthesis %.2f); warm synthesis %.2f s; ratio %.2f (warm %.2f)\n",
                matEnd, mat.analysisS, mat.firstS, mat.warmS, matEnd / rgbEnd, mat.warmS / rgb.warmS);
    if (!rgb.passMs.empty()) {
      double total = 0;
      std::printf("  RGB device ms per pass (last warm run):");
      for (const auto& [name, ms] : rgb.passMs) {
        std::printf(" %s %.1f", name, ms);
        total += ms;
      }
      std::printf("; total %.1f\n  RGB device ms per pass (first run):", total);
      total = 0;
      for (const auto& [name, ms] : rgb.firstPassMs) {
        std::printf(" %s %.1f", name, ms);
        total += ms;
      }
      std::printf("; total %.1f\n  RGB device ms per level (guidance, coarsest .. finest, lookup):", total);
      for (double ms : rgb.levelMs) std::printf(" %.1f", ms);
      std::printf("\n");
    }
    std::printf("  re-run after a change (no analysis, PPTBF evaluations added: %lld): chi %.2f s, epsilon %.2f s, threshold %.2f s\n",
                rgb.guide->pptbfEvaluations() - evals0, tChi, tEps, tThr);
    speed.push_back({{"size", size},
                     {"exemplar", "asphalt (RGB)"},
                     {"levels", rgb.ex->levels},
                     {"rgb", {{"end_to_end_s", rgbEnd}, {"analysis_s", rgb.analysisS}, {"guidance_setup_s", rgb.guideS},
                              {"guidance_setup_own_s", rgb.guideOwnS},
                              {"first_synthesis_s", rgb.firstS}, {"warm_synthesis_s", rgb.warmS}}},
                     {"five_maps", {{"end_to_end_s", matEnd}, {"analysis_s", mat.analysisS}, {"first_synthesis_s", mat.firstS},
                                    {"warm_synthesis_s", mat.warmS}, {"ratio_end_to_end", matEnd / rgbEnd},
                                    {"ratio_warm", mat.warmS / rgb.warmS}}},
                     {"reruns", reruns},
                     {"rgb_device_ms_per_pass", [&] {
                        json j = json::object();
                        for (const auto& [name, ms] : rgb.passMs) j[name] = ms;
                        return j;
                      }()},
                     {"rgb_device_ms_per_pass_first_run", [&] {
                        json j = json::object();
                        for (const auto& [name, ms] : rgb.firstPassMs) j[name] = ms;
                        return j;
                      }()},
                     {"rgb_device_ms_per_level", rgb.levelMs},
                     {"analysis_runs", 1},
                     {"targets", {{"end_to_end_s", 5.0}, {"five_map_ratio", 2.0}}}});
  }
  report["speed"] = speed;

  // ---- quality ----
  if (a.quality) {
    const std::vector<int> qsizes = parseIntList(a.qualitySizes, "--quality-sizes", 64, 8192);
    json rows = json::array();
    std::printf("\n%-8s %6s %10s %13s %10s %10s %9s %9s %8s\n", "case", "size", "adherence", "energy ratio", "verbatim%",
                "colourEMD", "border%", "dup%", "synth s");
    for (const std::string name : {"asphalt", "cells"})
      for (int size : qsizes) {
        synthesis::Recipe job = caseJob(dir, name, size);
        synthesis::SessionInputs in = synthesis::loadInputs(job, false);
        job.scale = synthesis::defaultScale(in.exemplar.width);
        Run r = runCase(ctx, job, in, 0);
        const synthesis::Rect w{0, 0, size, size};
        const auto tg = targetGuidance(r, w);
        const auto q = synthesis::measureQuality(r.result.coords, r.result.maps[0], size, size, tg, *r.ex);
        std::printf("%-8s %6d %10.4f %13.3f %10.3f %10.4f %9.3f %9.3f %8.2f\n", name.c_str(), size, q.structureAdherence,
                    q.patchEnergyRatio, 100 * q.largestVerbatim, q.colourEmd, 100 * q.borderShare, 100 * q.duplicateShare,
                    r.firstS);
        json row = qualityJson(q);
        row["case"] = name;
        row["size"] = size;
        row["synthesis_s"] = r.firstS;
        row["pass"] = {{"adherence", q.structureAdherence >= 0.95}, {"energy", q.patchEnergyRatio <= kPeerEnergy(name)},
                       {"verbatim", q.largestVerbatim <= 0.01}, {"emd", q.colourEmd <= 0.03},
                       {"border", q.borderShare <= 0.002}, {"duplicates", q.duplicateShare <= 0.001}};
        rows.push_back(row);
      }
    std::printf("targets: adherence >= 0.95, energy ratio <= peer (asphalt 0.62, cells 0.50), verbatim <= 1 %%, EMD <= 0.03, "
                "border <= 0.2 %%, duplicates <= 0.1 %%\n");
    report["quality"] = rows;
  }
  if (!a.json.empty()) writeJsonReport(a.json, report);
}

}  // namespace

void addBenchSynth(CLI::App& bench, Globals& g) {
  auto a = std::make_shared<BenchSynthArgs>();
  auto* cmd = bench.add_subcommand("synth", "spt synth: speed (RGB, 5 maps, re-runs) and, with --quality, the quality metrics");
  cmd->add_flag("--quality", a->quality, "Also measure quality on asphalt and cells at 1024^2 and 900^2");
  cmd->add_option("--sizes", a->sizes, "Speed sizes (square), comma-separated")->capture_default_str();
  cmd->add_option("--quality-sizes", a->qualitySizes, "Quality sizes (square), comma-separated")->capture_default_str();
  cmd->add_option("--json", a->json, "Write the report as JSON");
  cmd->add_option("--data", a->data, "tests/data/exemplars directory (default: found from the current directory)");
  cmd->add_option("--repeats", a->repeats, "Warm repetitions per speed case")->capture_default_str();
  cmd->add_option("--score-coords", a->scoreCoords, "Score a coordinate map (another tool's output) instead of benchmarking");
  cmd->add_option("--score-case", a->scoreCase, "Case of --score-coords: asphalt or cells")->capture_default_str();
  cmd->add_option("--score-recipe", a->scoreRecipe,
                  "Score --score-coords on the target of this spt synth run (DIR/recipe.json: its exemplar, structure, "
                  "parameters and scale) instead of a bundled case");
  cmd->add_flag("--score-normalized", a->scoreNormalized, "--score-coords holds coordinates normalized to [0,1]");
  cmd->callback([a, &g] { runBenchSynth(*a, g); });
}

}  // namespace spt::cli
