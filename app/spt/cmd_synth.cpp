// spt synth: a semi-procedural texture — the PPTBF structure (thresholded, with distance and
// χ guidance, rendered on the device at every pyramid level) filled with an exemplar's details.
//
//   spt synth --exemplar A.png [--map normal=N.png ...] --structure S.png (--params P | --preset X)
//             --size WxH [--origin X,Y] [--scale S] [--threshold T] [--chi C] [--epsilon E]
//             [--seed N] [--tile N] --out DIR
//   spt synth --recipe DIR/recipe.json --out DIR2          (re-runs a saved run exactly)
//
// Scale: the exemplar's structure and the PPTBF must have the same feature size in OUTPUT pixels.
// The published parameter files were fitted to structures 400 px across, i.e. one world unit =
// one exemplar pixel × (exemplar width / 400); so by default s = world units per output pixel =
// 400 / exemplar width (an output pixel = an exemplar pixel). --scale overrides it. s is rounded
// to a multiple of 1/512 (ProceduralGuidance: windows then agree bit for bit).
// --origin X,Y is in OUTPUT pixels (integers, y up): the output is the window [X, X+W) × [Y, Y+H)
// of the infinite texture; any window equals the same pixels cut from a larger one.
//
// DIR receives albedo.<ext> (the kind of file --exemplar is: 8/16-bit PNG, or float EXR),
// <name>.<ext> per --map, coords.exr (R = column, G = row of the exemplar pixel, 0-based, row 0 =
// the top row of the exemplar file; B = 0), structure.png (the target binary, white =
// foreground), band.png (white where χ is relaxed to 0) and recipe.json. Everything is written
// into a temporary directory beside DIR and moved into place only when all of it succeeded.
// Large outputs are computed tile by tile (synthesis::Session keeps two tiles in flight) and
// streamed to the files in bands of rows, so memory stays bounded (the peak host memory is printed).
// This file is the command line only: the job lives in engine/synthesis/session.h.
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <map>
#include <optional>

#include "app/spt/bench_common.h"
#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/estimate_job.h"
#include "app/spt/params_source.h"
#include "app/spt/synth_output.h"
#include "app/spt/transition_options.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/image_stream.h"
#include "engine/io/presets.h"
#include "engine/io/staged_dir.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/structure_make.h"
#include "engine/synthesis/materials.h"
#include "engine/synthesis/session.h"

namespace spt::cli {
namespace fs = std::filesystem;

OutputKind outputKindOf(const fs::path& input, const io::Image& im) {
  std::string ext = input.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".exr" || im.bitsPerChannel > 16) return {"exr", io::PixelType::F32};
  return {"png", im.bitsPerChannel == 16 ? io::PixelType::U16 : io::PixelType::U8};
}

double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {

struct SynthArgs {
  ParamsSource source;
  std::string exemplar, structure, size, origin = "0,0", scale, threshold, chi = "1", epsilon = "0.02",
                                       seed = "1", tile = "1024", out, recipe, passesCoarse, passes;
  std::vector<std::string> maps;
  TransitionOptions transition;
  std::string toExemplar, toStructure;
  bool estimate = false;
  EstimateArgs est;
};

// --estimate: the files it adds to DIR.
const EstimateFileNames kEstimateFiles{"params.txt", "estimate.json", "estimate_structure.png", "comparison.png"};
constexpr const char* kMadeStructure = "exemplar_structure.png";

// The options, parsed (one line naming the option on bad input), into the session's builder.
synthesis::Session::Builder builderFromArgs(const SynthArgs& a) {
  synthesis::Session::Builder b;
  if (a.exemplar.empty()) throw InputError("--exemplar FILE is required");
  if (a.structure.empty() && !a.estimate)
    throw InputError("--structure FILE is required (make one with `spt structure make`, or let --estimate make it)");
  if (a.size.empty()) throw InputError("--size WxH is required");
  b.exemplar(a.exemplar);
  if (!a.structure.empty()) b.structure(a.structure);
  for (const std::string& m : a.maps) {
    const size_t eq = m.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == m.size())
      throw InputError("--map '" + m + "': must be NAME=FILE, e.g. normal=normal.png");
    b.map(m.substr(0, eq), m.substr(eq + 1));
  }
  if (a.estimate) {
    if (!a.source.paramsFile.empty() || !a.source.preset.empty())
      throw InputError("--estimate finds the PPTBF parameters itself: --params / --preset cannot be combined with it");
    if (!a.scale.empty() || !a.threshold.empty())
      throw InputError("--estimate finds the scale and threshold itself: --scale / --threshold cannot be combined with it");
  } else if (a.source.paramsFile.empty() && a.source.preset.empty()) {
    throw InputError("no structure given: use --params FILE or --preset NAME (or --estimate to find them from the exemplar)");
  } else if (!a.source.preset.empty()) {
    if (!io::findPreset(a.source.preset)) throw InputError(unknownPresetMessage(a.source.preset));
    b.preset(a.source.preset);
  } else {
    b.params(a.source.paramsFile);
  }
  const Size2 size = parseSize(a.size, "--size");
  if (uint64_t(size.width) * size.height > (uint64_t(1) << 30))
    throw InputError("--size " + a.size + ": more than 2^30 pixels (32768x32768) is not supported");
  b.size(size.width, size.height);
  const Vec2d o = parsePair(a.origin, "--origin");
  if (o.x != std::floor(o.x) || o.y != std::floor(o.y) || std::abs(o.x) > (1 << 28) || std::abs(o.y) > (1 << 28))
    throw InputError("--origin " + a.origin + ": must be two integers (output pixels) within ±2^28");
  b.origin(int(o.x), int(o.y));
  if (!a.scale.empty()) b.scale(parseNumber(a.scale, "--scale", 1.0 / 512, 1024.0));
  if (!a.threshold.empty()) b.threshold(parseNumber(a.threshold, "--threshold", 0.0, 1.0));
  b.chi(parseNumber(a.chi, "--chi", 0.0, 1.0));
  b.epsilon(parseNumber(a.epsilon, "--epsilon", 0.0, 0.5));
  const double seed = parseNumber(a.seed, "--seed", 0, 4294967295.0);
  if (seed != std::floor(seed)) throw InputError("--seed " + a.seed + ": must be an integer");
  b.seed(uint32_t(seed));
  b.tile(int(parseNumber(a.tile, "--tile", 64, 4096)));
  // Transitions (docs/transitions.md): structure B and/or a second material over a map.
  if (!a.toExemplar.empty() || !a.toStructure.empty()) {
    if (a.toExemplar.empty() || a.toStructure.empty())
      throw InputError("--to-exemplar B.png needs --to-structure SB.png (B's binary structure), and the other way round");
    if (a.transition.t.empty() && a.transition.transition.empty())
      throw InputError("--to-exemplar: give --t T or --transition SPEC (where the second material takes over)");
    if (!a.maps.empty()) throw InputError("--to-exemplar: --map is not supported with two materials (albedo only)");
    b.toExemplar(a.toExemplar, a.toStructure);
  } else {
    a.transition.check();
  }
  if (!a.transition.to.empty()) {
    if (fs::exists(a.transition.to)) b.toParams(a.transition.to);
    else if (io::findPreset(a.transition.to)) b.toPreset(a.transition.to);
    else throw InputError("--to " + a.transition.to + ": neither a readable parameter file nor a preset (" +
                          unknownPresetMessage(a.transition.to) + ")");
  }
  if (!a.transition.t.empty() || !a.transition.transition.empty()) {
    const pptbf::TransitionMap m = a.transition.map();  // checks it
    b.transition(m.spec);
  }
  if (!a.passesCoarse.empty()) {
    const double n = parseNumber(a.passesCoarse, "--passes-coarse", 0, synthesis::kMaxPasses);
    if (n != std::floor(n)) throw InputError("--passes-coarse " + a.passesCoarse + ": must be an integer in 0..16");
    synthesis::Params p;
    p.setCoarsePasses(int(n));
    b.synthesis(p);
  }
  if (!a.passes.empty()) {
    synthesis::Params p;
    p.passSchedule = parseIntList(a.passes, "--passes", 0, synthesis::kMaxPasses);
    if (p.passSchedule.size() > 16) throw InputError("--passes " + a.passes + ": at most 16 levels");
    b.synthesis(p);
  }
  return b;
}

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

void synthesizeInto(io::StagedDirectory& out, synthesis::Recipe& recipe, synthesis::SessionInputs in, bool fromRecipe,
                    const Globals& g, vk::Context* existing, const std::filesystem::path& finalStructure = {});

// spt synth --estimate: the structure (given, or made from the exemplar as `spt structure make`
// does), its estimate (spt estimate's files, in DIR), then the synthesis with the estimated
// parameters, scale and threshold; the recipe holds the parameter text and estimate.json.
void runEstimatingSynth(const SynthArgs& a, const Globals& g) {
  EstimateArgs ea = a.est;
  ea.seed = a.seed;  // one --seed: the synthesis' and the search's
  const estimator::EstimateOptions eo = estimateOptionsFrom(ea);
  synthesis::Session::Builder b = builderFromArgs(a);  // checks every option first
  std::vector<std::string> names{"coords.exr", "structure.png", "band.png", "recipe.json", "albedo.png", "albedo.exr",
                                 kEstimateFiles.params, kEstimateFiles.json, kEstimateFiles.structure, kEstimateFiles.comparison};
  if (a.structure.empty()) names.push_back(kMadeStructure);
  for (const auto& m : b.recipe().maps) names.insert(names.end(), {m.name + ".png", m.name + ".exr"});
  std::vector<fs::path> inputs{a.exemplar};
  if (!a.structure.empty()) inputs.push_back(a.structure);
  for (const auto& m : b.recipe().maps) inputs.push_back(m.path);
  io::StagedDirectory out(a.out, names, inputs);
  fs::path structurePath = a.structure, finalStructure;
  if (a.structure.empty()) {
    const structure::MadeStructure made = makeCheckedStructure(a.exemplar, {});
    structurePath = out.file(kMadeStructure);
    finalStructure = io::absolutePath(out.target() / kMadeStructure);
    structure::writeStructure(structurePath, made.structure);
    if (!g.quiet)
      std::fprintf(stderr, "spt: structure of %s as `spt structure make` makes it (Otsu %.4f, foreground = the %s pixels, %.1f %%) -> %s\n",
                   a.exemplar.c_str(), double(made.threshold), made.brightIsForeground ? "bright" : "dark",
                   100.0 * made.foregroundFraction, (a.out + "/" + kMadeStructure).c_str());
  }
  const estimator::PackedImage s = loadEstimateStructure(structurePath, g.quiet);
  vk::Context ctx(contextOptions(g));
  const EstimateOutcome e = runEstimateJob(ctx, s, a.structure.empty() ? a.out + "/" + kMadeStructure : a.structure, a.est.db, eo, g.quiet);
  writeEstimateFiles(out.tempPath(), s, e, kEstimateFiles);
  b.structure(structurePath);
  b.estimated(e.final.params.toText(), e.json.dump(), out.target() / kEstimateFiles.json);
  b.scale(e.final.scale);
  synthesis::Recipe recipe = b.recipe();
  synthesis::SessionInputs in = synthesis::loadInputs(recipe, false);
  synthesizeInto(out, recipe, std::move(in), false, g, &ctx, finalStructure);
}

void runSynth(const SynthArgs& a, const Globals& g, CLI::App* cmd) {
  if (a.out.empty()) throw InputError("--out DIR is required");
  synthesis::Recipe recipe;
  synthesis::SessionInputs in;
  const bool fromRecipe = !a.recipe.empty();
  if (!a.estimate && !fromRecipe)
    for (const char* opt : {"--db", "--k", "--iterations", "--time-budget", "--query-coverage", "--reference-params", "--reference-scale"})
      if (cmd->count(opt) > 0) throw InputError(std::string(opt) + " is an option of --estimate (give --estimate, or leave it out)");
  if (fromRecipe) {
    for (const char* opt : {"--exemplar", "--map", "--structure", "--params", "--preset", "--size", "--origin", "--scale",
                            "--threshold", "--chi", "--epsilon", "--seed", "--tile", "--passes-coarse", "--passes", "--db", "--k",
                            "--iterations", "--time-budget", "--query-coverage", "--reference-params", "--to", "--t",
                            "--transition", "--to-exemplar", "--to-structure"})
      if (cmd->count(opt) > 0) throw InputError(std::string("--recipe re-runs a saved run exactly; ") + opt + " cannot be combined with it");
    recipe = synthesis::Recipe::load(a.recipe);
  } else if (!a.estimate) {
    recipe = builderFromArgs(a).recipe();
  }
  if (a.estimate) {
    if (fromRecipe) throw InputError("--estimate cannot be combined with --recipe (the recipe holds its estimate)");
    if (!a.transition.to.empty() || !a.transition.t.empty() || !a.transition.transition.empty() || !a.toExemplar.empty())
      throw InputError("--estimate cannot be combined with a transition (--to, --t, --transition, --to-exemplar)");
    runEstimatingSynth(a, g);
    return;
  }
  // The outputs, checked before any work.
  std::vector<std::string> names{"coords.exr", "structure.png", "band.png", "recipe.json", "albedo.png", "albedo.exr",
                                 "material.png"};
  for (const auto& m : recipe.maps) names.insert(names.end(), {m.name + ".png", m.name + ".exr"});
  std::vector<fs::path> inputs{recipe.exemplar, recipe.structure};
  for (const auto& m : recipe.maps) inputs.push_back(m.path);
  if (recipe.paramsSource == "file") inputs.push_back(recipe.paramsName);
  if (recipe.toSource == "file") inputs.push_back(recipe.toName);
  if (!recipe.exemplarB.empty()) inputs.insert(inputs.end(), {recipe.exemplarB, recipe.structureB});
  if (recipe.hasTransition()) {
    const pptbf::TransitionMap m = pptbf::transitionFromText(recipe.transition);
    if (!m.imageFile.empty()) inputs.push_back(m.imageFile);
  }
  io::StagedDirectory out(a.out, names, inputs);

  in = synthesis::loadInputs(recipe, fromRecipe);
  synthesizeInto(out, recipe, std::move(in), fromRecipe, g, nullptr);
}

void synthesizeInto(io::StagedDirectory& out, synthesis::Recipe& recipe, synthesis::SessionInputs in, bool fromRecipe,
                    const Globals& g, vk::Context* existing, const std::filesystem::path& finalStructure) {
  recipe.exemplarHash = in.exemplarHash;
  recipe.structureHash = in.structureHash;
  for (size_t i = 0; i < recipe.maps.size(); ++i) recipe.maps[i].hash = in.mapHashes[i];
  if (recipe.scaleIsDefault && !fromRecipe) recipe.scale = synthesis::defaultScale(in.exemplar.width);

  // Host memory: one band of tile rows per output file (floats) + two tiles' results + the inputs.
  const int W = recipe.width, H = recipe.height;
  const int band = std::min(recipe.tile, H);
  int totalChannels = in.exemplar.channels;
  for (const auto& m : in.maps) totalChannels += m.channels;
  const uint64_t bandBytes = uint64_t(band) * W * 4 * (totalChannels + 3 + 2);
  const uint64_t tileBytes = 2 * uint64_t(recipe.tile + 64) * (recipe.tile + 64) * (8 + 16 * (1 + in.maps.size()) + 16 * 2);
  checkMemoryBudget(bandBytes + tileBytes + uint64_t(in.exemplar.width) * in.exemplar.height * 400,
                    "a " + std::to_string(W) + "x" + std::to_string(H) + " synthesis");

  const double t0 = nowSeconds();
  recipe.synth.levels = 0;  // automatic (the analysis decides)
  std::optional<vk::Context> own;
  if (!existing) own.emplace(contextOptions(g));
  vk::Context& ctx = existing ? *existing : *own;
  // A second material (--to-exemplar): its own session over the same structure, run first; its
  // tiles are kept and composited into A's by the material mask (materialMask).
  std::unique_ptr<synthesis::Session> sessionB;
  std::map<std::pair<int, int>, synthesis::SessionTile> tilesB;
  std::vector<uint8_t> mask;
  if (!recipe.exemplarB.empty()) {
    synthesis::Recipe rb = recipe.materialB();
    synthesis::SessionInputs inB = synthesis::loadInputs(rb, fromRecipe);
    if (inB.exemplar.channels != in.exemplar.channels)
      throw InputError("--to-exemplar " + rb.exemplar.string() + " has " + std::to_string(inB.exemplar.channels) +
                       " channels but --exemplar has " + std::to_string(in.exemplar.channels) + "; give images of the same kind");
    recipe.exemplarBHash = rb.exemplarHash = inB.exemplarHash;
    recipe.structureBHash = rb.structureHash = inB.structureHash;
    sessionB = std::make_unique<synthesis::Session>(ctx, rb, std::move(inB));
    mask = synthesis::materialMask(ctx, recipe);
  }
  synthesis::Session session(ctx, recipe, std::move(in));
  // The synthesis still runs (the user may mean it), but a gross mismatch is named.
  if (const std::string w = session.mismatchWarning(); !w.empty()) std::fprintf(stderr, "spt: warning: %s\n", w.c_str());
  SynthOutputs files(out, session, W, band);
  const int tilesX = (W + recipe.tile - 1) / recipe.tile, tilesY = (H + recipe.tile - 1) / recipe.tile;
  Progress bar("synth", uint64_t(tilesX) * tilesY * (sessionB ? 2 : 1), g.quiet);
  if (sessionB)
    sessionB->runTiled(sessionB->window(), recipe.tile, [&](const synthesis::SessionTile& t) {
      tilesB.emplace(std::make_pair(t.rect.x0, t.rect.y0), t);
      bar.advance();
    });
  // Bands of tile rows from the TOP of the window down (file order), tiles left to right.
  session.runTiled(session.window(), recipe.tile, [&](const synthesis::SessionTile& t) {
    if (!sessionB) {
      files.add(t);
    } else {
      synthesis::SessionTile c = t;
      synthesis::compositeMaterials(c, tilesB.at({t.rect.x0, t.rect.y0}), mask, recipe);
      tilesB.erase({t.rect.x0, t.rect.y0});
      files.add(c);
    }
    bar.advance();
  });
  bar.finish();
  files.finish();
  if (sessionB) {
    std::vector<uint8_t> bytes(mask.size());
    for (size_t k = 0; k < mask.size(); ++k) bytes[k] = mask[k] ? 255 : 0;
    io::writeGray8BottomUp(out.file("material.png"), W, H, bytes);
  }
  if (!finalStructure.empty()) recipe.structure = finalStructure;  // made into DIR: where it will be
  io::writeTextFile(out.file("recipe.json"), recipe.toJson().dump(2) + "\n");
  out.commit();
  if (!g.quiet)
    std::fprintf(stderr, "spt: synthesized %dx%d (%d levels, scale %.6g) from %dx%d on %s in %.2f s; peak host memory %.0f MiB; wrote %s\n",
                 W, H, session.exemplar().levels, recipe.scale, session.exemplar().width, session.exemplar().height,
                 ctx.deviceName().c_str(), nowSeconds() - t0, peakRssMiB(), out.target().c_str());
}

}  // namespace

void addSynthCommand(CLI::App& app, Globals& g) {
  auto a = std::make_shared<SynthArgs>();
  auto* cmd = app.add_subcommand("synth", "Semi-procedural texture: the PPTBF structure filled with an exemplar's details");
  cmd->add_option("--exemplar", a->exemplar, "Exemplar colour image (PNG 8/16-bit or EXR); albedo.<ext> is the same kind");
  cmd->add_option("--map", a->maps, "Another exemplar map NAME=FILE (normal, roughness, ...), same size; repeatable");
  cmd->add_option("--structure", a->structure, "The exemplar's binary structure (white = foreground), same size");
  a->source.addOptions(*cmd);
  a->transition.addOptions(*cmd);
  cmd->add_option("--to-exemplar", a->toExemplar,
                  "A second material B (same kind of image as --exemplar) that takes over cell by cell where t grows "
                  "(--t/--transition); with --to-structure");
  cmd->add_option("--to-structure", a->toStructure, "The binary structure of --to-exemplar (white = foreground), same size");
  cmd->add_option("--size", a->size, "Output size WxH");
  cmd->add_option("--origin", a->origin, "Output window origin X,Y in output pixels (integers, y up)")->capture_default_str();
  cmd->add_option("--scale", a->scale,
                  "World units per output pixel (default 400 / exemplar width: the published files were fitted at 400 px across)");
  cmd->add_option("--threshold", a->threshold, "Override the params' threshold (foreground fraction in [0,1])");
  cmd->add_option("--chi", a->chi, "Guidance weight chi in [0,1] outside the epsilon band")->capture_default_str();
  cmd->add_option("--epsilon", a->epsilon, "Half-width of the band around the threshold where chi = 0 (fraction of the PPTBF values)")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_option("--tile", a->tile, "Tile size for large outputs (64..4096; tiles never change the pixels)")->capture_default_str();
  cmd->add_option("--passes-coarse", a->passesCoarse,
                  "Correction passes at every coarse level (0..16; default: 2 at level 1, 6 at level 2, 4 above, "
                  "which follow the structure closely (cells adherence 0.972) at no extra time)");
  cmd->add_option("--passes", a->passes,
                  "Correction passes per level from the finest, comma-separated, the last for every coarser level "
                  "(each 0..16; default 1,2,6,4)")
      ->excludes("--passes-coarse");
  cmd->add_flag("--estimate", a->estimate,
                "Find the PPTBF parameters, scale and threshold from the exemplar's structure (spt estimate; makes the structure "
                "with `spt structure make`'s defaults when --structure is not given)");
  addEstimateOptions(*cmd, a->est, false);
  cmd->add_option("--out", a->out, "Output directory");
  cmd->add_option("--recipe", a->recipe, "Re-run a saved DIR/recipe.json exactly (only --out may be given with it)");
  cmd->callback([a, &g, cmd] { runSynth(*a, g, cmd); });
}

}  // namespace spt::cli
