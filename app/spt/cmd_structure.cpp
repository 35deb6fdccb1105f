// spt structure: the structure stage from the command line.
//   render  — procedural side: PPTBF of a window → binary, signed distance, labels, guidance, χ
//   analyze — exemplar side: a binary structure image → the same maps
//   make    — a binary structure from a photo (threshold + morphological clean-up)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/params_source.h"
#include "app/spt/transition_options.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/staged_dir.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/structure/exemplar_analysis.h"
#include "engine/structure/structure_io.h"
#include "engine/structure/structure_make.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/synthesis/common.h"
#include "engine/vk/buffer.h"
#include "engine/vk/timestamps.h"

namespace spt::cli {
namespace fs = std::filesystem;
using structure::Binary;
using structure::GuidancePixel;
using structure::Grid;

namespace {

// ---- outputs -----------------------------------------------------------------------------------

const std::vector<std::string> kOutputNames = {"binary.png", "distance.exr", "distance.png",
                                               "labels.png", "guidance.png", "chi.png"};

// Writes an RGB8 image from bottom-up rows of bytes (3 per pixel).
void writeRgb8BottomUp(const fs::path& path, int W, int H, const std::vector<uint8_t>& rgb) {
  io::Image img;
  img.width = W;
  img.height = H;
  img.channels = 3;
  img.pixels.resize(rgb.size());
  for (int j = 0; j < H; ++j) {
    const std::size_t src = std::size_t(j) * W * 3, dst = std::size_t(H - 1 - j) * W * 3;
    for (std::size_t k = 0; k < std::size_t(W) * 3; ++k) img.pixels[dst + k] = float(rgb[src + k]) / 255.0f;
  }
  io::writeImage(path, img, io::PixelType::U8);
}

uint8_t toByte(double v) { return uint8_t(std::clamp(std::lround(v), 0l, 255l)); }

// The six maps of a structure (procedural or exemplar), in the formats of the help text.
void writeStructureMaps(io::StagedDirectory& out, const Binary& binary, const Grid<float>& distance,
                        const Grid<GuidancePixel>& guidance, int nLabels, float clamp) {
  const int W = binary.width, H = binary.height;
  const std::size_t n = binary.size();
  std::vector<uint8_t> grey(n);
  for (std::size_t k = 0; k < n; ++k) grey[k] = binary.data[k] ? 255 : 0;
  io::writeGray8BottomUp(out.file("binary.png"), W, H, grey);
  io::writeFloatBottomUp(out.file("distance.exr"), W, H, 1, distance.data);
  for (std::size_t k = 0; k < n; ++k) grey[k] = toByte(127.5 + 127.5 * double(distance.data[k]) / double(clamp));
  io::writeGray8BottomUp(out.file("distance.png"), W, H, grey);
  std::vector<uint8_t> rgb(n * 3);
  for (std::size_t k = 0; k < n; ++k) {
    const uint32_t label = guidance.data[k].label;
    const uint32_t h = label ? synthesis::synthMix(label * 0x9e3779b9u + 0x632be5abu) : 0;
    for (int c = 0; c < 3; ++c) rgb[k * 3 + c] = label ? uint8_t(64 + ((h >> (8 * c)) & 0xFF) * 191 / 255) : 0;
  }
  writeRgb8BottomUp(out.file("labels.png"), W, H, rgb);
  for (std::size_t k = 0; k < n; ++k) {
    const GuidancePixel& g = guidance.data[k];
    const float s = std::min(std::fabs(2.0f * g.code - 1.0f), 1.0f);
    const uint8_t strength = uint8_t(100 + int(150.0f * s));
    rgb[k * 3 + 0] = g.code > 0.5f ? strength : 100;
    rgb[k * 3 + 1] = g.code < 0.5f ? strength : 100;
    rgb[k * 3 + 2] = g.label ? uint8_t(55 + (200 * std::min<uint32_t>(g.label, uint32_t(nLabels))) / uint32_t(std::max(nLabels, 1))) : 0;
  }
  writeRgb8BottomUp(out.file("guidance.png"), W, H, rgb);
  for (std::size_t k = 0; k < n; ++k) grey[k] = toByte(255.0 * double(guidance.data[k].chi));
  io::writeGray8BottomUp(out.file("chi.png"), W, H, grey);
  out.commit();
}

const char* kMapsHelp =
    "Writes into DIR: binary.png (white = foreground), distance.exr (signed distance to the "
    "structure border in output pixels, one float channel, + inside, saturating at +-clamp), "
    "distance.png (127.5 + 127.5*d/clamp), labels.png (false colours; black = label 0: background, or exemplar foreground in no kept component), "
    "guidance.png (R = 100 + 150*inside strength, G = the same outside, B = 55 + 200*label/N, 0 on "
    "the background; the paper's Fig. 2 encoding), chi.png (chi per pixel, 255 = 1).";

// ---- the PPTBF on the device -------------------------------------------------------------------

bool sameWindow(const pptbf::Window& a, const pptbf::Window& b) {
  return a.ox == b.ox && a.oy == b.oy && a.scale == b.scale && a.width == b.width && a.height == b.height;
}

int parseLabelCount(int n, int lo) {
  if (n < lo || n > 65535)
    throw InputError("--labels-count " + std::to_string(n) + ": must be in " + std::to_string(lo) + "..65535");
  return n;
}

int parseClamp(int clamp) {
  if (clamp < 1 || clamp > 1024) throw InputError("--clamp " + std::to_string(clamp) + ": must be in 1..1024 pixels");
  return clamp;
}

// ---- structure render --------------------------------------------------------------------------

struct RenderArgs {
  ParamsSource source;
  TransitionOptions transition;
  std::string size = "512x512", origin = "0,0", scale = "1";
  std::string statsOrigin = "0,0", statsSize = "400x400", statsScale = "1";
  std::string threshold, percentile = "reference";
  std::string chi = "1", epsilon = "0.05";
  int labelsCount = 8;
  int clamp = 32;
  std::string out;
};

void printStructureSummary(const structure::StructureMaps& maps, float chi, const std::string& what) {
  std::size_t fg = 0, band = 0;
  for (uint8_t v : maps.binary.data) fg += v;
  for (const GuidancePixel& p : maps.guidance.data) band += p.chi == 0.0f && chi != 0.0f;
  std::fprintf(stderr, "spt: structure %s: foreground %.1f %%, chi band %.1f %% of the pixels\n", what.c_str(),
               100.0 * double(fg) / double(maps.binary.size()), 100.0 * double(band) / double(maps.binary.size()));
}

// --to: the structure of the interpolated PPTBF (docs/transitions.md): each side's threshold and
// χ band from its own statistics window, interpolated per pixel by the structure passes.
void runTransitionRender(const RenderArgs& a, const Globals& g, io::StagedDirectory& out, const pptbf::Params& from,
                         const pptbf::Params& to, const pptbf::TransitionMap& map, const pptbf::Window& window,
                         const pptbf::Window& padded, const pptbf::Window& stats, pptbf::PercentileMode mode,
                         double epsilon, float chi, int nLabels, const structure::JfaConfig& config) {
  vk::Context ctx(contextOptions(g));
  pptbf::FieldRenderer statsRenderer(ctx);  // both sides' statistics windows
  auto statsField = [&](const pptbf::Params& p) { return statsRenderer.render(p, stats, false).value; };
  const structure::StructureThreshold thA(statsField(from), from.threshold, mode);
  const structure::StructureThreshold thB(statsField(to), to.threshold, mode);
  const std::vector<float> t = pptbf::transitionField(map, padded);
  pptbf::TransitionPass pass(ctx, padded.width, padded.height);
  pass.setParams(from, to);
  pass.setBlendSides(pptbf::blendSide(thA.field(), thA.value()), pptbf::blendSide(thB.field(), thB.value()));
  const uint64_t pixels = uint64_t(padded.width) * uint64_t(padded.height);
  Progress bar("pptbf", pixels, g.quiet || pixels < (1u << 19));
  pptbf::evaluateTransitionInBands(ctx, pass, padded, t, [&](uint64_t done, uint64_t) { bar.set(done); });
  bar.finish();
  structure::StructurePipeline pipeline(ctx, pass.field(), pass.label(), window.width, window.height, config,
                                        &pass.transition());
  const structure::StructureSettings settings = structure::makeTransitionSettings(thA, thB, epsilon, chi, nLabels);
  ctx.submit([&](vk::Sequence& seq) { pipeline.record(seq, settings); });
  const structure::StructureMaps maps = pipeline.readCore(ctx);
  writeStructureMaps(out, maps.binary, maps.distance, maps.guidance, nLabels, float(config.clamp));
  if (!g.quiet)
    printStructureSummary(maps, chi, std::to_string(window.width) + "x" + std::to_string(window.height) + ", " +
                                         a.source.describe() + " → " + a.transition.describeTo() + " (" + map.spec +
                                         ") -> " + out.target().string());
}

void runRender(const RenderArgs& a, const Globals& g) {
  pptbf::Params params = a.source.load();
  if (!a.threshold.empty()) params.threshold = float(parseNumber(a.threshold, "--threshold", 0.0, 1.0));
  const Size2 size = parseSize(a.size, "--size");
  const Vec2d origin = parsePair(a.origin, "--origin");
  const double scale = parseNumber(a.scale, "--scale", 1e-6, 1e6);
  const Size2 statsSize = parseSize(a.statsSize, "--stats-size");
  const Vec2d statsOrigin = parsePair(a.statsOrigin, "--stats-origin");
  const double statsScale = parseNumber(a.statsScale, "--stats-scale", 1e-6, 1e6);
  const pptbf::PercentileMode mode = parsePercentileMode(a.percentile);
  const float chi = float(parseNumber(a.chi, "--chi", 0.0, 1.0));
  const double epsilon = parseNumber(a.epsilon, "--epsilon", 0.0, 0.5);
  const int nLabels = parseLabelCount(a.labelsCount, 1);
  structure::JfaConfig config;
  config.clamp = parseClamp(a.clamp);
  const int pad = structure::jfaPadding(config);
  if (size.width + 2 * pad > structure::kJfaMaxSize || size.height + 2 * pad > structure::kJfaMaxSize)
    throw InputError("--size " + a.size + ": at most " + std::to_string(structure::kJfaMaxSize - 2 * pad) +
                     " pixels per side with --clamp " + std::to_string(config.clamp));
  const auto [to, map] = a.transition.load(params, !a.threshold.empty());
  std::vector<fs::path> inputs = a.source.inputFiles();
  for (const fs::path& f : a.transition.inputFiles()) inputs.push_back(f);
  io::StagedDirectory out(a.out, kOutputNames, inputs);

  const pptbf::Window window{origin.x, origin.y, scale, size.width, size.height};
  const pptbf::Window padded = structure::paddedWindow(window, pad);
  const pptbf::Window stats{statsOrigin.x, statsOrigin.y, statsScale, statsSize.width, statsSize.height};
  const uint64_t paddedPixels = uint64_t(padded.width) * uint64_t(padded.height);
  // The statistics field, the readbacks (binary, distance, guidance) and the maps.
  checkMemoryBudget(paddedPixels * (8 + 4 + 4 + 16) + uint64_t(size.width) * size.height * (1 + 4 + 16 + 3 * 4 + 3) +
                        uint64_t(statsSize.width) * statsSize.height * 8,
                    "a " + a.size + " structure render");
  pptbf::makePlaneBlocks(params, padded);  // validates the windows (std::invalid_argument)
  pptbf::makePlaneBlocks(params, stats);
  if (a.transition.active()) {
    pptbf::makePlaneBlocks(to, padded);
    pptbf::makePlaneBlocks(to, stats);
    return runTransitionRender(a, g, out, params, to, map, window, padded, stats, mode, epsilon, chi, nLabels, config);
  }

  vk::Context ctx(contextOptions(g));
  const bool statsIsPadded = sameWindow(stats, padded);
  pptbf::PptbfPass pass(ctx, std::max(padded.width, stats.width), std::max(padded.height, stats.height));
  pass.setParams(params);
  const uint64_t statsPixels = uint64_t(stats.width) * uint64_t(stats.height);
  Progress bar("pptbf", paddedPixels + (statsIsPadded ? 0 : statsPixels), g.quiet || paddedPixels < (1u << 21));
  // The statistics window first (it shares the pass's buffers), then the padded output window.
  std::vector<float> statsField;
  double pptbfMs = 0.0;
  if (!statsIsPadded) {
    pptbfMs += pptbf::evaluateInBands(ctx, pass, stats, [&](uint64_t done, uint64_t) { bar.set(done); });
    statsField.resize(statsPixels);
    vk::download(ctx, pass.field(), statsField.data(), statsPixels * sizeof(float));
  }
  const uint64_t before = statsIsPadded ? 0 : statsPixels;
  pptbfMs += pptbf::evaluateInBands(ctx, pass, padded, [&](uint64_t done, uint64_t) { bar.set(before + done); });
  bar.finish();
  if (statsIsPadded) {
    statsField.resize(paddedPixels);
    vk::download(ctx, pass.field(), statsField.data(), paddedPixels * sizeof(float));
  }
  const structure::StructureThreshold threshold(std::move(statsField), params.threshold, mode);
  structure::StructurePipeline pipeline(ctx, pass.field(), pass.label(), size.width, size.height, config);
  const structure::StructureSettings settings = structure::makeSettings(threshold, epsilon, chi, nLabels);
  vk::Timestamps ts(ctx, 2);
  ctx.submit([&](vk::Sequence& seq) {
    ts.reset(seq);
    ts.write(seq, 0);
    pipeline.record(seq, settings);
    ts.write(seq, 1);
  });
  const structure::StructureMaps maps = pipeline.readCore(ctx);
  writeStructureMaps(out, maps.binary, maps.distance, maps.guidance, nLabels, float(config.clamp));

  if (!g.quiet) {
    std::size_t fg = 0, band = 0;
    for (uint8_t v : maps.binary.data) fg += v;
    for (const GuidancePixel& p : maps.guidance.data) band += p.chi == 0.0f && chi != 0.0f;
    std::fprintf(stderr,
                 "spt: structure %dx%d (padding %d) on %s: threshold %.6g (foreground %.1f %%), chi band %.1f %% "
                 "of the pixels; device time: PPTBF %.1f ms, structure stage %.2f ms -> %s\n",
                 size.width, size.height, pad, ctx.deviceName().c_str(), double(threshold.value()),
                 100.0 * double(fg) / double(maps.binary.size()), 100.0 * double(band) / double(maps.binary.size()), pptbfMs,
                 ts.supported() ? ts.elapsedMs(0, 1) : 0.0, out.target().c_str());
  }
}

// ---- structure analyze -------------------------------------------------------------------------

struct AnalyzeArgs {
  std::string structure, out, cache;
  int labelsCount = 0;
  uint32_t seed = 0;
  int clamp = 32;
  bool noMajority = false;
};

void runAnalyze(const AnalyzeArgs& a, const Globals& g) {
  structure::ExemplarGuidanceOptions options;
  options.codeRange = float(parseClamp(a.clamp));
  options.majority = !a.noMajority;
  options.labels.nLabels = parseLabelCount(a.labelsCount, 0);
  options.labels.seed = a.seed;
  io::StagedDirectory out(a.out, kOutputNames, {a.structure});
  structure::ExemplarStructureCache cache(a.cache.empty() ? fs::path() : fs::path(a.cache));
  std::shared_ptr<const structure::ExemplarStructure> analysis = cache.analyze(a.structure, options);
  const structure::ExemplarGuidance& r = analysis->result;
  writeStructureMaps(out, r.structure, r.distance, r.guidance, std::max(r.labels.nLabels, 1), options.codeRange);
  if (!g.quiet) {
    const auto c = cache.counters();
    std::fprintf(stderr,
                 "spt: exemplar structure %dx%d: %.1f %% foreground, %zu components, %d kept, %d labels%s -> %s\n",
                 r.structure.width, r.structure.height, 100.0 * analysis->foregroundFraction,
                 r.labels.components.list.size(), r.labels.keptCount, r.labels.nLabels,
                 c.diskHits ? " (from the cache)" : "", out.target().c_str());
  }
}

// ---- structure make ----------------------------------------------------------------------------
}  // namespace

structure::MadeStructure makeCheckedStructure(const std::string& photoFile, const structure::MakeOptions& o) {
  int alpha = -1;
  const io::Image photo = structure::readInputImage(photoFile, &alpha);
  structure::checkImageShape(photo, photoFile, alpha);
  checkMemoryBudget(uint64_t(photo.width) * photo.height * 40, "a " + std::to_string(photo.width) + "x" +
                                                                  std::to_string(photo.height) + " photo");
  const Grid<float> lum = structure::luminance(photo.pixels.data(), photo.width, photo.height, photo.channels, true);
  const auto [lo, hi] = std::minmax_element(lum.data.begin(), lum.data.end());
  if (*lo == *hi) throw InputError(photoFile + ": the photo is uniform (one grey level); there is no structure to find");
  structure::MadeStructure made = structure::makeStructure(lum, o);
  std::size_t fg = 0;
  for (uint8_t v : made.structure.data) fg += v;
  if (fg == 0 || fg == made.structure.size())
    throw InputError(photoFile + ": the structure came out " + (fg ? "all white" : "all black") +
                     " (try a smaller --clean or another --method)");
  return made;
}

namespace {

struct MakeArgs {
  std::string exemplar, out, method = "otsu", foreground = "minority";
  int clean = 0;
  bool invert = false;
};

void runMake(const MakeArgs& a, const Globals& g) {
  structure::MakeOptions o;
  if (a.method == "otsu") o.method = structure::ThresholdMethod::Otsu;
  else if (a.method == "kmeans") o.method = structure::ThresholdMethod::KMeans;
  else throw InputError("--method '" + a.method + "': must be otsu or kmeans");
  if (a.foreground == "minority") o.foreground = structure::ForegroundClass::Minority;
  else if (a.foreground == "bright") o.foreground = structure::ForegroundClass::Bright;
  else if (a.foreground == "dark") o.foreground = structure::ForegroundClass::Dark;
  else throw InputError("--foreground '" + a.foreground + "': must be minority, bright or dark");
  if (a.clean < 0 || a.clean > 64) throw InputError("--clean " + std::to_string(a.clean) + ": must be in 0..64 pixels");
  o.cleanRadius = a.clean;
  o.invert = a.invert;
  io::checkWritable(a.out, {a.exemplar});
  const structure::MadeStructure made = makeCheckedStructure(a.exemplar, o);
  structure::writeStructure(a.out, made.structure);
  if (!g.quiet)
    std::fprintf(stderr, "spt: structure %dx%d from %s: luminance threshold %.4f, foreground = %s pixels, %.1f %% -> %s\n",
                 made.structure.width, made.structure.height, a.exemplar.c_str(), double(made.threshold),
                 made.brightIsForeground != a.invert ? "bright" : "dark", 100.0 * made.foregroundFraction,
                 a.out.c_str());
}

}  // namespace

void addStructureCommand(CLI::App& app, Globals& g) {
  auto* st = app.add_subcommand("structure", "Structure stage: binary structure, signed distance, labels, guidance");
  st->require_subcommand(1);

  {
    auto a = std::make_shared<RenderArgs>();
    auto* cmd = st->add_subcommand(
        "render", std::string("Procedural side: the structure maps of a window of the PPTBF plane. ") + kMapsHelp);
    a->source.addOptions(*cmd);
    a->transition.addOptions(*cmd);
    cmd->add_option("--size", a->size, "Output size WxH in pixels")->capture_default_str();
    cmd->add_option("--origin", a->origin, "World position X,Y of the bottom-left pixel (y up)")->capture_default_str();
    cmd->add_option("--scale", a->scale, "World units per output pixel")->capture_default_str();
    cmd->add_option("--labels-count", a->labelsCount, "Number of labels N (1..65535)")->capture_default_str();
    cmd->add_option("--chi", a->chi, "The user's chi in [0,1] (0 within the epsilon band around the threshold)")
        ->capture_default_str();
    cmd->add_option("--epsilon", a->epsilon,
                    "Half-width of the chi band in percentile terms (fraction of the statistics window), [0,0.5]")
        ->capture_default_str();
    cmd->add_option("--clamp", a->clamp, "Distance clamp in pixels (the JFA reach; padding follows)")
        ->capture_default_str();
    cmd->add_option("--threshold", a->threshold, "Override the file's threshold (foreground fraction in [0,1])");
    cmd->add_option("--percentile", a->percentile, "Percentile rule: reference or exact")->capture_default_str();
    cmd->add_option("--stats-origin", a->statsOrigin, "Statistics window origin (the threshold value comes from there)")
        ->capture_default_str();
    cmd->add_option("--stats-size", a->statsSize, "Statistics window size")->capture_default_str();
    cmd->add_option("--stats-scale", a->statsScale, "Statistics window scale")->capture_default_str();
    cmd->add_option("--out", a->out, "Output directory (created if its parent exists)")->required();
    cmd->callback([a, &g] { runRender(*a, g); });
  }
  {
    auto a = std::make_shared<AnalyzeArgs>();
    auto* cmd = st->add_subcommand(
        "analyze",
        std::string("Exemplar side: the same maps from a binary structure image (8-bit grey/RGB/RGBA, white = "
                    "foreground; labels = connected components kept by the size filter: box > 20x20 px and >= 4 px "
                    "from the borders, or > 100 px on an axis). ") +
            kMapsHelp);
    cmd->add_option("--structure", a->structure, "Binary structure image")->required();
    cmd->add_option("--out", a->out, "Output directory (created if its parent exists)")->required();
    cmd->add_option("--labels-count", a->labelsCount,
                    "Number of labels N (0 = one label per kept component)")->capture_default_str();
    cmd->add_option("--seed", a->seed, "Seed of the per-component label values")->capture_default_str();
    cmd->add_option("--clamp", a->clamp, "Distance clamp in pixels (same as the procedural side's)")
        ->capture_default_str();
    cmd->add_flag("--no-majority", a->noMajority, "Skip the 3x3 majority filter");
    cmd->add_option("--cache", a->cache, "Cache directory for the analysis (keyed by file content + options)");
    cmd->callback([a, &g] { runAnalyze(*a, g); });
  }
  {
    auto a = std::make_shared<MakeArgs>();
    auto* cmd = st->add_subcommand("make", "A binary structure (white = foreground) from a photo");
    cmd->add_option("--exemplar", a->exemplar, "Photo (grey, RGB or RGBA; 8 or 16 bit)")->required();
    cmd->add_option("--out", a->out, "Output PNG")->required();
    cmd->add_option("--method", a->method, "Threshold: otsu or kmeans")->capture_default_str();
    cmd->add_option("--clean", a->clean, "Opening + closing radius in pixels (0 = none)")->capture_default_str();
    cmd->add_option("--foreground", a->foreground, "Foreground class: minority, bright or dark")
        ->capture_default_str();
    cmd->add_flag("--invert", a->invert, "Swap foreground and background at the end");
    cmd->callback([a, &g] { runMake(*a, g); });
  }
}

}  // namespace spt::cli
