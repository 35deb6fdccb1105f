// spt morph: frames of the interpolated PPTBF from A to B at t = 0, 1/(N−1), …, 1 (paper §5.2,
// docs/transitions.md), their binary structures and a contact sheet.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "app/spt/params_source.h"
#include "app/spt/transition_options.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/staged_dir.h"
#include "engine/pptbf/transition_pass.h"
#include "engine/structure/guidance_reference.h"
#include "engine/structure/threshold_reference.h"

namespace spt::cli {
namespace fs = std::filesystem;

namespace {

struct MorphArgs {
  ParamsSource source;
  std::string to;
  int frames = 9;
  std::string size = "256x256", origin = "0,0", scale = "1";
  int columns = 0;
  std::string out;
};

std::string frameName(const char* kind, int k) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%03d.png", kind, k);
  return buf;
}

void runMorph(const MorphArgs& a, const Globals& g) {
  const pptbf::Params from = a.source.load();
  TransitionOptions topt;
  topt.to = a.to;
  topt.t = "0";
  const pptbf::Params to = topt.loadTo();
  if (a.frames < 2 || a.frames > 1000)
    throw InputError("--frames " + std::to_string(a.frames) + ": must be in 2..1000");
  const Size2 size = parseSize(a.size, "--size");
  if (size.width > 4096 || size.height > 4096) throw InputError("--size " + a.size + ": at most 4096x4096 per frame");
  const Vec2d origin = parsePair(a.origin, "--origin");
  const double scale = parseNumber(a.scale, "--scale", 1e-6, 1e6);
  const int columns = a.columns > 0 ? a.columns : int(std::ceil(std::sqrt(double(a.frames))));
  if (a.columns < 0 || columns > a.frames) throw InputError("--columns " + std::to_string(a.columns) + ": must be in 1..--frames");
  const int rows = (a.frames + columns - 1) / columns;
  const uint64_t framePixels = uint64_t(size.width) * size.height;
  const uint64_t sheetPixels = uint64_t(columns) * (size.width + 4) * rows * (size.height + 4);
  checkMemoryBudget(framePixels * 24 + sheetPixels, "a " + a.size + " morph");
  std::vector<std::string> names = {"sheet.png", "morph.json"};
  for (int k = 0; k < a.frames; ++k) {
    names.push_back(frameName("binary", k));
    names.push_back(frameName("field", k));
  }
  std::vector<fs::path> inputs = a.source.inputFiles();
  for (const fs::path& f : topt.inputFiles()) inputs.push_back(f);
  io::StagedDirectory out(a.out, names, inputs);
  const pptbf::Window window{origin.x, origin.y, scale, size.width, size.height};
  pptbf::makePlaneBlocks(from, window);
  pptbf::makePlaneBlocks(to, window);

  vk::Context ctx(contextOptions(g));
  TransitionWindow w;
  {
    pptbf::FieldRenderer r(ctx);
    const pptbf::Window stats{0.0, 0.0, 1.0, 400, 400};
    setTransitionSides(w, r.render(from, stats, false).value, from, r.render(to, stats, false).value, to,
                       pptbf::PercentileMode::Reference);
  }
  pptbf::TransitionPass pass(ctx, size.width, size.height);
  pass.setParams(from, to);
  pass.setBlendSides(w.sideA, w.sideB);
  pptbf::TransitionRenderer renderer(ctx);  // its readback buffers serve every frame
  const int SW = columns * (size.width + 4) + 4, SH = rows * (size.height + 4) + 4;
  std::vector<uint8_t> sheet(size_t(SW) * SH, 128);  // grey frame lines between the tiles
  nlohmann::json frames = nlohmann::json::array();
  Progress bar("morph", uint64_t(a.frames), g.quiet);
  for (int k = 0; k < a.frames; ++k) {
    const double t = double(k) / double(a.frames - 1);
    w.t.assign(framePixels, float(t));
    w.image = renderer.render(pass, window, w.t, false);
    std::vector<uint8_t> bin(framePixels), field(framePixels);
    size_t fg = 0;
    for (size_t p = 0; p < framePixels; ++p) {
      const bool on = transitionBinaryAt(w, p);
      bin[p] = on ? 255 : 0;
      fg += on;
      field[p] = transitionFieldByte(w, p);
    }
    io::writeGray8BottomUp(out.file(frameName("binary", k)), size.width, size.height, bin);
    io::writeGray8BottomUp(out.file(frameName("field", k)), size.width, size.height, field);
    // Sheet: rows of frames left to right, top to bottom (the sheet is written bottom-up).
    const int cx = k % columns, cy = rows - 1 - k / columns;
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x)
        sheet[size_t(4 + cy * (size.height + 4) + y) * SW + 4 + cx * (size.width + 4) + x] = bin[size_t(y) * size.width + x];
    frames.push_back({{"t", t},
                      {"binary", frameName("binary", k)},
                      {"field", frameName("field", k)},
                      {"foreground", double(fg) / double(framePixels)}});
    bar.set(uint64_t(k + 1));
  }
  bar.finish();
  io::writeGray8BottomUp(out.file("sheet.png"), SW, SH, sheet);
  nlohmann::json j = {{"from", a.source.describe()},
                      {"to", topt.describeTo()},
                      {"from_params", from.toText()},
                      {"to_params", to.toText()},
                      {"window", {{"origin", {origin.x, origin.y}}, {"scale", scale}, {"size", {size.width, size.height}}}},
                      {"columns", columns},
                      {"frames", frames}};
  io::writeTextFile(out.file("morph.json"), j.dump(2) + "\n");
  out.commit();
  if (!g.quiet)
    std::fprintf(stderr, "spt: morph %s → %s: %d frames of %dx%d, foreground %.1f %% → %.1f %% -> %s\n",
                 a.source.describe().c_str(), topt.describeTo().c_str(), a.frames, size.width, size.height,
                 100.0 * frames.front()["foreground"].get<double>(), 100.0 * frames.back()["foreground"].get<double>(),
                 out.target().c_str());
}

}  // namespace

void addMorphCommand(CLI::App& app, Globals& g) {
  auto a = std::make_shared<MorphArgs>();
  auto* cmd = app.add_subcommand("morph",
                                 "Frames of the interpolated PPTBF from A (--params/--preset) to B (--to) at evenly spaced t, "
                                 "with a contact sheet (docs/transitions.md)");
  a->source.addOptions(*cmd);
  cmd->add_option("--to", a->to, "Structure B: a parameter file or a preset name")->required();
  cmd->add_option("--frames", a->frames, "Number of frames N (2..1000): t = k/(N-1)")->capture_default_str();
  cmd->add_option("--size", a->size, "Frame size WxH in pixels")->capture_default_str();
  cmd->add_option("--origin", a->origin, "World position X,Y of the bottom-left pixel")->capture_default_str();
  cmd->add_option("--scale", a->scale, "World units per pixel")->capture_default_str();
  cmd->add_option("--columns", a->columns, "Frames per row of the contact sheet (default: about sqrt(N))");
  cmd->add_option("--out", a->out,
                  "Output directory: binary_NNN.png, field_NNN.png, sheet.png (the binary frames), morph.json")
      ->required();
  cmd->callback([a, &g] { runMorph(*a, g); });
}

}  // namespace spt::cli
