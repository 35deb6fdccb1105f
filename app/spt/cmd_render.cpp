// spt render: the PPTBF field, its binary structure and labels for any window of the plane.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/params_source.h"
#include "app/spt/transition_options.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/reference.h"

namespace spt::cli {
namespace fs = std::filesystem;

namespace {

struct RenderArgs {
  ParamsSource source;
  TransitionOptions transition;
  std::string size = "400x400", origin = "0,0", scale = "1";
  std::string statsOrigin = "0,0", statsSize = "400x400", statsScale = "1";
  std::string threshold, percentile = "reference", negativeKeys = "periodic";
  std::string binary, field, labels;
  int labelsCount = 0;
};

bool sameWindow(const pptbf::Window& a, const pptbf::Window& b) {
  return a.ox == b.ox && a.oy == b.oy && a.scale == b.scale && a.width == b.width &&
         a.height == b.height;
}

bool isExr(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".exr";
}

void writeOutputs(const RenderArgs& a, int W, int H, const std::vector<float>& value, const std::vector<float>& label,
                  const std::function<bool(size_t)>& binaryAt, const std::function<uint8_t(size_t)>& fieldByte) {
  const uint64_t pixels = uint64_t(W) * uint64_t(H);
  if (!a.binary.empty()) {
    std::vector<uint8_t> bytes(pixels);
    for (uint64_t k = 0; k < pixels; ++k) bytes[k] = binaryAt(k) ? 255 : 0;
    io::writeGray8BottomUp(a.binary, W, H, bytes);
  }
  if (!a.field.empty()) {
    if (isExr(a.field)) {
      io::writeFloatBottomUp(a.field, W, H, 1, value);
    } else {
      std::vector<uint8_t> bytes(pixels);
      for (uint64_t k = 0; k < pixels; ++k) bytes[k] = fieldByte(k);
      io::writeGray8BottomUp(a.field, W, H, bytes);
    }
  }
  if (!a.labels.empty()) {
    // 8-bit, label k of N stored as round(k·255/(N−1)) (lossless for N ≤ 256, visible).
    std::vector<uint8_t> bytes(pixels);
    const int n = a.labelsCount;
    for (uint64_t k = 0; k < pixels; ++k) {
      const int idx = pptbf::labelIndex(label[k], n);
      bytes[k] = n > 1 ? uint8_t(std::lround(idx * 255.0 / (n - 1))) : 0;
    }
    io::writeGray8BottomUp(a.labels, W, H, bytes);
  }
}

// --to: the interpolated PPTBF of (A, B) over the transition map (docs/transitions.md).
void runTransitionRender(const RenderArgs& a, const Globals& g, const pptbf::Params& from, const pptbf::Params& to,
                         const pptbf::TransitionMap& map, const pptbf::Window& window, const pptbf::Window& stats,
                         pptbf::PercentileMode mode) {
  vk::Context ctx(contextOptions(g));
  const uint64_t pixels = uint64_t(window.width) * uint64_t(window.height);
  Progress bar("render", pixels, g.quiet || pixels < 512 * 512);
  const TransitionWindow w = renderTransitionWindow(ctx, from, to, map, window, stats, mode, !a.labels.empty(),
                                                    [&](uint64_t done, uint64_t) { bar.set(done); });
  bar.finish();
  writeOutputs(a, window.width, window.height, w.image.value, w.image.label,
               [&](size_t k) { return transitionBinaryAt(w, k); }, [&](size_t k) { return transitionFieldByte(w, k); });
  if (!g.quiet)
    std::fprintf(stderr, "spt: rendered %dx%d, %s → %s (%s), on %s (%.1f ms)\n", window.width, window.height,
                 a.source.describe().c_str(), a.transition.describeTo().c_str(), map.spec.c_str(),
                 ctx.deviceName().c_str(), w.deviceMs);
}

void runRender(const RenderArgs& a, const Globals& g) {
  // Everything the user typed is checked before any GPU work.
  pptbf::Params params = a.source.load();
  if (!a.threshold.empty())
    params.threshold = float(parseNumber(a.threshold, "--threshold", 0.0, 1.0));
  const auto [to, map] = a.transition.load(params, !a.threshold.empty());
  const Size2 size = parseSize(a.size, "--size");
  const Vec2d origin = parsePair(a.origin, "--origin");
  const double scale = parseNumber(a.scale, "--scale", 1e-6, 1e6);
  if (scale <= 0) throw InputError("--scale = " + a.scale + ": must be > 0");
  const Size2 statsSize = parseSize(a.statsSize, "--stats-size");
  const Vec2d statsOrigin = parsePair(a.statsOrigin, "--stats-origin");
  const double statsScale = parseNumber(a.statsScale, "--stats-scale", 1e-6, 1e6);
  const pptbf::PercentileMode mode = parsePercentileMode(a.percentile);
  pptbf::NegativeKeys keys;
  if (a.negativeKeys == "periodic") keys = pptbf::NegativeKeys::Periodic;
  else if (a.negativeKeys == "reference") keys = pptbf::NegativeKeys::Reference;
  else throw InputError("--negative-keys '" + a.negativeKeys + "': must be periodic or reference");
  if (a.binary.empty() && a.field.empty() && a.labels.empty())
    throw InputError("nothing to write: give at least one of --binary, --field, --labels");
  if (!a.labels.empty() && (a.labelsCount < 1 || a.labelsCount > 256))
    throw InputError("--labels-count " + std::to_string(a.labelsCount) +
                     ": --labels needs --labels-count N with N in 1..256");
  std::vector<fs::path> inputs = a.source.inputFiles();
  for (const fs::path& f : a.transition.inputFiles()) inputs.push_back(f);
  for (const std::string& out : {a.binary, a.field, a.labels})
    if (!out.empty()) io::checkWritable(out, inputs);

  const pptbf::Window window{origin.x, origin.y, scale, size.width, size.height};
  const pptbf::Window stats{statsOrigin.x, statsOrigin.y, statsScale, statsSize.width, statsSize.height};
  const uint64_t pixels = uint64_t(size.width) * uint64_t(size.height);
  // Field + label floats, a byte image per output, and the GPU readback staging.
  checkMemoryBudget(pixels * (4 + 4 + 3 + 8) + uint64_t(statsSize.width) * statsSize.height * 4,
                    "a " + a.size + " render");
  pptbf::makePlaneBlocks(params, window);  // validates the window (throws invalid_argument)
  if (a.transition.active()) {
    if (keys != pptbf::NegativeKeys::Periodic) throw InputError("--to: transitions use --negative-keys periodic");
    pptbf::makePlaneBlocks(to, window);
    return runTransitionRender(a, g, params, to, map, window, stats, mode);
  }

  vk::Context ctx(contextOptions(g));
  pptbf::FieldRenderer renderer(ctx);
  Progress bar("render", pixels, g.quiet || pixels < 1024 * 1024);
  pptbf::FieldImage img = renderer.render(params, window, !a.labels.empty(),
                                          [&](uint64_t done, uint64_t) { bar.set(done); }, keys);
  bar.finish();
  const double deviceMs = renderer.lastDeviceMs();  // the window's, before the statistics render

  // The threshold value comes from the statistics window, so every window thresholds alike.
  pptbf::ThresholdStats st;
  if (sameWindow(window, stats)) {
    st = pptbf::computeThresholdStats(img.value, params.threshold, mode);
  } else {
    pptbf::FieldImage s = renderer.render(params, stats, false, {}, keys);
    st = pptbf::computeThresholdStats(s.value, params.threshold, mode);
  }

  const int W = size.width, H = size.height;
  writeOutputs(a, W, H, img.value, img.label, [&](size_t k) { return pptbf::binaryAt(img.value[k], st); },
               [&](size_t k) { return pptbf::fieldByte(img.value[k], st); });
  if (!g.quiet)
    std::fprintf(stderr, "spt: rendered %dx%d on %s (%.1f ms on the device)\n", W, H,
                 ctx.deviceName().c_str(), deviceMs);
}

}  // namespace

void addRenderCommand(CLI::App& app, Globals& g) {
  auto a = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand("render", "Render the PPTBF field, binary structure and labels of a window of the plane");
  a->source.addOptions(*cmd);
  a->transition.addOptions(*cmd);
  cmd->add_option("--size", a->size, "Output size WxH in pixels")->capture_default_str();
  cmd->add_option("--origin", a->origin,
                  "World position X,Y of the bottom-left pixel (world unit = a pixel of the reference 400x400 frame; y up)")
      ->capture_default_str();
  cmd->add_option("--scale", a->scale, "World units per output pixel")->capture_default_str();
  cmd->add_option("--binary", a->binary, "Write the binary structure (PNG, white = foreground)");
  cmd->add_option("--field", a->field,
                  "Write the field: .exr = raw floats, .png = the reference's max-normalized 8-bit form");
  cmd->add_option("--labels", a->labels, "Write per-pixel labels (8-bit, label k stored as k*255/(N-1))");
  cmd->add_option("--labels-count", a->labelsCount, "Number of labels N for --labels (1..256)");
  cmd->add_option("--threshold", a->threshold, "Override the file's threshold (foreground fraction in [0,1])");
  cmd->add_option("--percentile", a->percentile,
                  "Percentile rule: reference (the published files' semantics) or exact")
      ->capture_default_str();
  cmd->add_option("--negative-keys", a->negativeKeys,
                  "Seed keys of negative model coordinates: periodic (defined, seamless) or reference "
                  "(reproduces the reference's undefined conversion, for compatibility)")
      ->capture_default_str();
  cmd->add_option("--stats-origin", a->statsOrigin, "Statistics window origin (threshold value is computed there)")
      ->capture_default_str();
  cmd->add_option("--stats-size", a->statsSize, "Statistics window size")->capture_default_str();
  cmd->add_option("--stats-scale", a->statsScale, "Statistics window scale")->capture_default_str();
  cmd->callback([a, &g] { runRender(*a, g); });
}

}  // namespace spt::cli
