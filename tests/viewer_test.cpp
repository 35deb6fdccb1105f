// spt view under a private Xvfb (tests/support/xvfb.h), driven by --script, validation layer on
// (CTest sets SPT_VALIDATION=1; the viewer exits with 3 on any validation message).
#include <gtest/gtest.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/viewer/tile_geometry.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/pptbf/params.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"
#include "support/window_manager.h"
#include "support/xvfb.h"

namespace spt::test {
namespace {
namespace fs = std::filesystem;

struct Rgb {
  int width = 0, height = 0;
  std::vector<uint8_t> px;  // RGB, top row first
  uint8_t at(int x, int y, int c) const { return px[(size_t(y) * width + x) * 3 + c]; }
};

Rgb readRgb(const fs::path& p) {
  const io::Image im = io::readImage(p);
  Rgb r;
  r.width = im.width;
  r.height = im.height;
  r.px.resize(size_t(im.width) * im.height * 3);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c)
        r.px[(size_t(y) * im.width + x) * 3 + c] =
            uint8_t(std::lround(im.at(x, y, std::min(c, im.channels - 1)) * 255.0f));
  return r;
}

class ViewerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string why = ensureXvfb();
    ASSERT_EQ(why, "") << why;
  }
  fs::path dir() const {
    const fs::path d = freshTempDir("spt-viewer-test") /
                       ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(d);
    return d;
  }
  // Runs spt view with `script` (written to a file) and `args`; expects a clean exit.
  // Panels are hidden (the screenshots are the view alone either way) except where a test asks:
  // the preset browser's thumbnail worker would add a second Vulkan context to every run.
  CliResult view(const std::string& script, std::vector<std::string> args, bool expectClean = true,
                 bool panels = false) {
    const fs::path s = dir() / "script.txt";
    std::ofstream(s) << script;
    std::vector<std::string> all = {"view", "--script", s.string()};
    if (!panels) all.push_back("--hide-panels");
    all.insert(all.end(), args.begin(), args.end());
    CliResult r = runSpt(all);
    if (expectClean) {
      EXPECT_EQ(r.exitCode, 0) << r.err;
      EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    }
    return r;
  }
};

// Fraction of white pixels of a binary screenshot (every channel 0 or 255, equal).
double whiteFraction(const Rgb& im) {
  size_t white = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      EXPECT_TRUE(im.at(x, y, 0) == 0 || im.at(x, y, 0) == 255);
      EXPECT_EQ(im.at(x, y, 0), im.at(x, y, 1));
      white += im.at(x, y, 0) == 255;
    }
  return double(white) / (double(im.width) * im.height);
}

// Pixels where the screenshot differs from spt render's grey PNG (R = G = B = the PNG's byte).
size_t diffToRender(const Rgb& shot, const Rgb& render) {
  EXPECT_EQ(shot.width, render.width);
  EXPECT_EQ(shot.height, render.height);
  if (shot.width != render.width || shot.height != render.height) return SIZE_MAX;
  size_t n = 0;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x)
      for (int c = 0; c < 3; ++c) n += shot.at(x, y, c) != render.at(x, y, 0);
  return n;
}

// A drag by (dx, dy) moves the content with the mouse: b(x + dx, y + dy) == a(x, y) on the overlap.
void expectShifted(const Rgb& a, const Rgb& b, int dx, int dy) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  size_t compared = 0, different = 0, changed = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const int bx = x + dx, by = y + dy;
      if (bx < 0 || by < 0 || bx >= b.width || by >= b.height) continue;
      for (int c = 0; c < 3; ++c) {
        ++compared;
        different += a.at(x, y, c) != b.at(bx, by, c);
        changed += a.at(x, y, c) != b.at(x, y, c);
      }
    }
  EXPECT_GT(compared, size_t(a.width) * a.height);  // a real overlap
  EXPECT_EQ(different, 0u) << "of " << compared;
  EXPECT_GT(changed, compared / 50) << "the view did not move";
}

TEST_F(ViewerTest, PanShiftsTheViewExactlyInBinaryMode) {
  const fs::path d = dir();
  // The window's image right after the drag (panels hidden: the view alone) shows the fine tiles
  // the compositor copies into it directly (compositor.h): it equals the view screenshot after.
  view("wait-idle 90000\nscreenshot " + (d / "a.png").string() + "\ndrag 37 -21 3\nwait-idle 90000\nscreenshot-window " +
           (d / "w.png").string() + "\nscreenshot " + (d / "b.png").string() + "\nquit\n",
       {"--size", "320x240", "--preset", "cells/stones_seg_scrop", "--origin", "100,-60"});
  const Rgb a = readRgb(d / "a.png"), b = readRgb(d / "b.png"), win = readRgb(d / "w.png");
  const double w = whiteFraction(a);
  EXPECT_GT(w, 0.2);
  EXPECT_LT(w, 0.9);
  expectShifted(a, b, 37, -21);
  EXPECT_EQ(win.px, b.px);
}

TEST_F(ViewerTest, ScreenshotEqualsSptRenderInBinaryAndFieldModes) {
  const fs::path d = dir();
  // A window away from the origin at a coarse and a fine power-of-two scale, in both modes (its
  // origin on the scale's pixel lattice: the viewer's views always are).
  view("wait-idle 90000\nscreenshot " + (d / "binary.png").string() + "\nset mode field\nwait-idle 90000\nscreenshot " +
           (d / "field.png").string() + "\nzoom 4 0 239\nset mode binary\nwait-idle 90000\nscreenshot " +
           (d / "binary_fine.png").string() + "\nquit\n",
       {"--size", "300x240", "--preset", "cells/TexturesCom_FloorsRounded0112_S_seg_scrop", "--origin", "-1234,566",
        "--scale", "2"});
  const CliResult r = runSpt({"render", "--preset", "cells/TexturesCom_FloorsRounded0112_S_seg_scrop", "--size",
                              "300x240", "--origin", "-1234,566", "--scale", "2", "--binary", (d / "rb.png").string(),
                              "--field", (d / "rf.png").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // zoom 4 about the bottom-left pixel keeps the origin: scale 2 → 0.5.
  const CliResult r2 = runSpt({"render", "--preset", "cells/TexturesCom_FloorsRounded0112_S_seg_scrop", "--size",
                               "300x240", "--origin", "-1234,566", "--scale", "0.5", "--binary",
                               (d / "rb_fine.png").string()});
  ASSERT_EQ(r2.exitCode, 0) << r2.err;
  const Rgb binary = readRgb(d / "binary.png");
  EXPECT_EQ(diffToRender(binary, readRgb(d / "rb.png")), 0u);
  EXPECT_EQ(diffToRender(readRgb(d / "field.png"), readRgb(d / "rf.png")), 0u);
  EXPECT_EQ(diffToRender(readRgb(d / "binary_fine.png"), readRgb(d / "rb_fine.png")), 0u);
  const double w = whiteFraction(binary);
  EXPECT_GT(w, 0.1);
  EXPECT_LT(w, 0.95);
}

// The copied command of a view, run, makes the screenshot of that view.
// Between powers of two the fine tiles are resampled (compositor.h: one batched dispatch): view
// pixel (x, y) shows the level's pixel (floor(X / t + ½), floor(Y / t + ½)) of world (X, Y) =
// (ox + x·s, oy + (H − 1 − y)·s), t = 2^level, s the view's scale. Checked against spt render of
// the level's pixels, sampled here on the host.
TEST_F(ViewerTest, AViewBetweenPowersOfTwoIsTheLevelsPixelsNearest) {
  const fs::path d = dir();
  const int W = 300, H = 200;
  for (const double s : {1.25, 3.0}) {
    const double ox = -600, oy = 300;  // multiples of both scales: the camera keeps them
    const double t = std::exp2(std::floor(std::log2(s) + 1e-9));
    const std::string shot = (d / ("v" + std::to_string(int(s * 100)) + ".png")).string();
    std::ostringstream origin;
    origin << ox << "," << oy;
    view("wait-idle 90000\nscreenshot " + shot + "\nquit\n",
         {"--size", std::to_string(W) + "x" + std::to_string(H), "--preset", "cells/stones_seg_scrop", "--origin",
          origin.str(), "--scale", std::to_string(s)});
    auto level = [&](double w) { return int64_t(std::floor(w / t + 0.5)); };
    const int64_t i0 = level(ox), i1 = level(ox + (W - 1) * s), j0 = level(oy), j1 = level(oy + (H - 1) * s);
    const fs::path rb = d / "level.png";
    std::ostringstream o, size;
    o << double(i0) * t << "," << double(j0) * t;
    size << (i1 - i0 + 1) << "x" << (j1 - j0 + 1);
    const CliResult r = runSpt({"render", "--preset", "cells/stones_seg_scrop", "--size", size.str(), "--origin", o.str(),
                                "--scale", std::to_string(t), "--binary", rb.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Rgb v = readRgb(shot), lv = readRgb(rb);
    ASSERT_EQ(v.width, W);
    size_t diff = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int64_t i = level(ox + x * s) - i0, j = level(oy + (H - 1 - y) * s) - j0;
        const int row = int(lv.height - 1 - j);  // the PNG's top row is the highest level row
        for (int c = 0; c < 3; ++c) diff += v.at(x, y, c) != lv.at(int(i), row, 0);
      }
    EXPECT_EQ(diff, 0u) << "scale " << s;
    const double w = whiteFraction(v);
    EXPECT_GT(w, 0.1);
    EXPECT_LT(w, 0.95);
  }
}

TEST_F(ViewerTest, CopiedCommandMakesTheView) {
  const fs::path d = dir();
  const CliResult r = view("drag -50 31 2\nzoom 2 10 20\nwait-idle 90000\nscreenshot " + (d / "v.png").string() +
                               "\nprint-command\nquit\n",
                           {"--size", "240x180", "--preset", "cells/stones_seg_scrop", "--scale", "2"});
  std::istringstream words(r.out);
  std::vector<std::string> args;
  for (std::string w; words >> w;) args.push_back(w == "view.png" ? (d / "c.png").string() : w);
  ASSERT_GE(args.size(), 3u) << r.out;
  ASSERT_EQ(args[0], "spt");
  ASSERT_EQ(args[1], "render");
  const CliResult c = runSpt(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(c.exitCode, 0) << r.out << c.err;
  EXPECT_EQ(diffToRender(readRgb(d / "v.png"), readRgb(d / "c.png")), 0u) << r.out;
}

// The guidance, labels and χ modes show the pixels of spt structure render's guidance.png (the
// paper's Fig. 2 encoding), labels.png and chi.png, and the copied command is that render (the
// window straddles the 256² structure tiles' borders).
TEST_F(ViewerTest, StructureModesEqualSptStructureRender) {
  const fs::path d = dir();
  const CliResult r = view("wait-idle 90000\nscreenshot " + (d / "guidance.png").string() +
                               "\nset mode labels\nwait-idle 90000\nscreenshot " + (d / "labels.png").string() +
                               "\nset mode chi\nwait-idle 90000\nscreenshot " + (d / "chi.png").string() +
                               "\nprint-command\nquit\n",
                           {"--size", "320x240", "--preset", "cells/stones_seg_scrop", "--mode", "guidance", "--labels",
                            "8", "--chi", "0.6", "--epsilon", "0.05", "--origin", "50,-30"});
  std::istringstream words(r.out);
  std::vector<std::string> args;
  for (std::string w; words >> w;) args.push_back(w == "view_structure" ? (d / "s").string() : w);
  ASSERT_GE(args.size(), 3u) << r.out;
  ASSERT_EQ(args[0], "spt");
  ASSERT_EQ(args[1], "structure");
  const CliResult c = runSpt(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(c.exitCode, 0) << r.out << c.err;
  for (const char* name : {"guidance.png", "labels.png", "chi.png"}) {
    const Rgb v = readRgb(d / name), f = readRgb(d / "s" / name);
    ASSERT_EQ(v.width, f.width);
    ASSERT_EQ(v.height, f.height);
    size_t diff = 0, lit = 0;
    for (size_t k = 0; k < v.px.size(); ++k) {
      diff += v.px[k] != f.px[k];
      lit += f.px[k] != 0;
    }
    EXPECT_EQ(diff, 0u) << name;
    EXPECT_GT(lit, v.px.size() / 4) << name;  // not an empty image
  }
}

// Export of a larger region at another scale, in the background: spt render's pixels.
TEST_F(ViewerTest, ExportEqualsSptRender) {
  const fs::path d = dir();
  view("wait-idle 90000\nexport " + (d / "e.png").string() + " 300 200 2\nwait-export\nquit\n",
       {"--size", "160x120", "--preset", "cells/stones_seg_scrop", "--origin", "64,32"});
  // The export keeps the view's top-left world point (64, 32 + 120) at 2 world units per pixel.
  const CliResult r = runSpt({"render", "--preset", "cells/stones_seg_scrop", "--size", "300x200", "--origin", "64,-248",
                              "--scale", "2", "--binary", (d / "r.png").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(diffToRender(readRgb(d / "e.png"), readRgb(d / "r.png")), 0u);
}

// Texture mode: tiles synthesized alone agree (a pan across a tile border shifts the view
// exactly) and equal spt synth of the same window, and so does the view's export.
TEST_F(ViewerTest, TexturePanIsExactAndEqualsSptSynth) {
  const fs::path d = dir();
  const std::string e = std::string(SPT_TEST_DATA_DIR) + "/exemplars/asphalt";
  // Asphalt is 512 px wide: 400 / 512 = 0.78125 world units per output pixel; x = 156.25 is
  // output pixel 200, so the view straddles the texture tiles [0, 256) and [256, 512).
  // The export of the view (a spt synth directory, in the background) runs while the view pans.
  view("wait-idle 120000\nscreenshot " + (d / "a.png").string() + "\nexport " + (d / "export").string() +
           " 200 150\ndrag 23 -17 2\nwait-idle 120000\nscreenshot " + (d / "b.png").string() + "\nwait-export\nquit\n",
       {"--size", "200x150", "--mode", "texture", "--exemplar", e + "/exemplar.png", "--structure", e + "/structure.png",
        "--params", e + "/pptbf_params.txt", "--origin", "156.25,0"});
  const Rgb a = readRgb(d / "a.png"), b = readRgb(d / "b.png");
  expectShifted(a, b, 23, -17);
  const CliResult r = runSpt({"synth", "--exemplar", e + "/exemplar.png", "--structure", e + "/structure.png", "--params",
                              e + "/pptbf_params.txt", "--size", "200x150", "--origin", "200,0", "--out",
                              (d / "synth").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Rgb s = readRgb(d / "synth" / "albedo.png"), x = readRgb(d / "export" / "albedo.png");
  ASSERT_EQ(s.width, a.width);
  ASSERT_EQ(x.width, a.width);
  size_t diff = 0, exportDiff = 0;
  for (size_t k = 0; k < a.px.size(); ++k) {
    diff += a.px[k] != s.px[k];
    exportDiff += x.px[k] != s.px[k];
  }
  EXPECT_EQ(diff, 0u);
  EXPECT_EQ(exportDiff, 0u);
}

// "Estimate from exemplar" (script verb estimate): spt estimate of the exemplar's structure runs
// in the background while the view keeps drawing; then the document's parameters and scale are the
// estimate's, and the texture shown is spt synth of exactly those (the copied command).
TEST_F(ViewerTest, EstimateFromExemplarRunsInTheBackgroundAndTheViewShowsTheEstimate) {
  const fs::path d = dir();
  const std::string e = std::string(SPT_TEST_DATA_DIR) + "/exemplars/cells";
  const CliResult r = view("wait-idle 120000\nestimate 1\nwait-frames 3\nwait-estimate\nwait-idle 180000\nscreenshot " +
                               (d / "a.png").string() + "\nprint-command\nquit\n",
                           {"--size", "160x120", "--mode", "texture", "--exemplar", e + "/exemplar.png", "--structure",
                            e + "/structure.png", "--preset", "cells/stones_seg_scrop"});
  std::istringstream words(r.out);
  std::vector<std::string> args;
  for (std::string w; words >> w;) args.push_back(w == "view_synth" ? (d / "synth").string() : w);
  ASSERT_GE(args.size(), 3u) << r.out;
  ASSERT_EQ(args[1], "synth");
  const auto params = std::find(args.begin(), args.end(), "--params");
  ASSERT_NE(params, args.end()) << r.out;
  EXPECT_NE((params + 1)->find("estimate-"), std::string::npos) << r.out;  // the estimate's file, not the preset
  const auto scale = std::find(args.begin(), args.end(), "--scale");
  ASSERT_NE(scale, args.end());
  EXPECT_NE(*(scale + 1), "0.888889") << "still the default scale 400 / 450";
  const fs::path json = fs::path(*(params + 1)).parent_path() / "estimate.json";
  ASSERT_TRUE(fs::exists(json));
  const CliResult c = runSpt(std::vector<std::string>(args.begin() + 1, args.end()));
  ASSERT_EQ(c.exitCode, 0) << r.out << c.err;
  const Rgb a = readRgb(d / "a.png"), s = readRgb(d / "synth" / "albedo.png");
  ASSERT_EQ(a.px.size(), s.px.size());
  size_t diff = 0;
  for (size_t k = 0; k < a.px.size(); ++k) diff += a.px[k] != s.px[k];
  EXPECT_EQ(diff, 0u) << r.out;
}

TEST_F(ViewerTest, ThresholdMovesTheCoverageAsSptRenderDoes) {
  const fs::path d = dir();
  view("wait-idle 90000\nset threshold 0.3\nwait-idle 90000\nscreenshot " + (d / "t3.png").string() +
           "\nset threshold 0.7\nwait-idle 90000\nscreenshot " + (d / "t7.png").string() + "\nquit\n",
       {"--size", "256x200", "--preset", "cells/stones_seg_scrop"});
  const double w3 = whiteFraction(readRgb(d / "t3.png")), w7 = whiteFraction(readRgb(d / "t7.png"));
  // The threshold is the foreground fraction of the statistics window (origin 0, 400²), which
  // this view overlaps: the coverage follows it.
  EXPECT_NEAR(w3, 0.3, 0.1);
  EXPECT_NEAR(w7, 0.7, 0.1);
  for (const char* t : {"0.3", "0.7"}) {
    const std::string out = (d / (std::string("r") + t + ".png")).string();
    const CliResult r = runSpt({"render", "--preset", "cells/stones_seg_scrop", "--size", "256x200", "--threshold", t,
                                "--binary", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(diffToRender(readRgb(d / (std::string("t") + (t[2] == '3' ? "3" : "7") + ".png")), readRgb(out)), 0u)
        << t;
  }
}

// A view over the whole statistics window (origin 0, 400²) takes the exact threshold from its own
// level-0 tiles' fields (StructureTiles::statsCover) instead of rendering the window: the binary
// is still spt render's, before and after a threshold change.
TEST_F(ViewerTest, AViewOverTheStatisticsWindowThresholdsAsSptRender) {
  const fs::path d = dir();
  view("wait-idle 90000\nscreenshot " + (d / "v.png").string() + "\nset threshold 0.4\nwait-idle 90000\nscreenshot " +
           (d / "v4.png").string() + "\nquit\n",
       {"--size", "416x416", "--preset", "cells/stones_seg_scrop"});
  for (const char* t : {"", "0.4"}) {
    const std::string out = (d / (std::string("r") + t + ".png")).string();
    std::vector<std::string> args{"render", "--preset", "cells/stones_seg_scrop", "--size", "416x416", "--binary", out};
    if (*t) args.insert(args.end(), {"--threshold", t});
    const CliResult r = runSpt(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Rgb shot = readRgb(d / (*t ? "v4.png" : "v.png"));
    EXPECT_EQ(diffToRender(shot, readRgb(out)), 0u) << t;
    const double w = whiteFraction(shot);
    EXPECT_GT(w, 0.1);
    EXPECT_LT(w, 0.95);
  }
}

// An edit's first frame shows its previews (view_planner.h): the new parameters at 1/8 of the
// resolution over the whole view, drawn in that frame (the fine tiles come after its draw). Each
// screen pixel shows the nearest pixel of the 8× coarser lattice; the preview's threshold is the
// preview statistics window's (structure_tiles.h), so a few pixels near edges may differ from
// spt render, which thresholds with the exact window.
TEST_F(ViewerTest, AnEditsFirstFrameShowsItsPreviewOverTheWholeView) {
  const fs::path d = dir();
  const int W = 320, H = 240, ox = 104, oy = -64;  // the origin on the preview lattice (8 world units)
  // (wait-frames: past the first frames, where a swapchain re-creation can skip a draw and so
  // move the screenshot to the next frame.)
  view("wait-idle 90000\nwait-frames 3\nset jittering 0.15\nscreenshot " + (d / "preview.png").string() +
           "\nwait-idle 90000\nscreenshot " + (d / "fine.png").string() + "\nquit\n",
       {"--size", std::to_string(W) + "x" + std::to_string(H), "--preset", "cells/stones_seg_scrop", "--origin",
        std::to_string(ox) + "," + std::to_string(oy)});
  pptbf::Params p = pptbf::parseParams(
      io::readTextFile(fs::path(SPT_SOURCE_DIR) / "presets/cells/stones_seg_scrop_pptbf_params.txt"), "stones");
  p.p[1] = 0.15f;  // jittering
  const fs::path params = d / "edited.txt";
  std::ofstream(params) << p.toText();
  // The coarse lattice around the view: lattice point k at world 8k.
  const int kx0 = ox / 8 - 1, ky0 = oy / 8 - 1, Wr = W / 8 + 3, Hr = H / 8 + 3;
  const CliResult r = runSpt({"render", "--params", params.string(), "--size", std::to_string(Wr) + "x" + std::to_string(Hr),
                              "--origin", std::to_string(8 * kx0) + "," + std::to_string(8 * ky0), "--scale", "8",
                              "--binary", (d / "coarse.png").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const Rgb preview = readRgb(d / "preview.png"), fine = readRgb(d / "fine.png"), coarse = readRgb(d / "coarse.png");
  ASSERT_EQ(preview.width, W);
  ASSERT_EQ(preview.height, H);
  size_t differ = 0, differFine = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double wx = ox + x, wy = oy + (H - 1 - y);  // screen row 0 is the top
      const int i = int(std::floor(wx / 8 + 0.5)) - kx0, j = int(std::floor(wy / 8 + 0.5)) - ky0;
      differ += preview.at(x, y, 0) != coarse.at(i, Hr - 1 - j, 0);
      differFine += preview.at(x, y, 0) != fine.at(x, y, 0);
    }
  const double n = double(W) * H;
  EXPECT_LT(differ / n, 0.02) << "the preview is not the edited parameters' coarse render";
  // It is the preview, not the fine view (which the other tests check against spt render).
  EXPECT_GT(differFine / n, 0.01);
  const double w = whiteFraction(preview);
  EXPECT_GT(w, 0.1);
  EXPECT_LT(w, 0.95);
}

// Resize, then minimize and restore under a window manager (support/window_manager.h: without
// one, X11 has no minimized state and glfwIconifyWindow does nothing).
TEST_F(ViewerTest, ResizeMinimizeRestoreKeepTheView) {
  const fs::path d = dir();
  TestWindowManager wm;
  ASSERT_EQ(wm.start(), "");
  view("wait-idle 90000\nresize 200 150\nwait-frames 3\nwait-idle 90000\nscreenshot " + (d / "small.png").string() +
           "\nminimize\nwait-frames 5\nmark minimized\nset threshold 0.4\nwait-frames 5\nrestore\nwait-frames 3\n"
           "wait-idle 90000\nscreenshot " + (d / "restored.png").string() + "\nquit\n",
       {"--size", "320x240", "--preset", "cells/stones_seg_scrop", "--stats", (d / "stats.jsonl").string()});
  EXPECT_GE(wm.mapped(), 1);
  EXPECT_EQ(wm.iconified(), 1);
  wm.stop();
  // The viewer saw the window minimized: frames that drew nothing, after which it went on.
  int minimized = 0, afterwards = 0;
  std::ifstream in(d / "stats.jsonl");
  for (std::string line; std::getline(in, line);) {
    if (line.find("\"minimized\":true") != std::string::npos) ++minimized;
    else if (minimized > 0 && line.find("\"frame_ms\"") != std::string::npos) ++afterwards;
  }
  EXPECT_GE(minimized, 5);
  EXPECT_GE(afterwards, 3);
  const Rgb small = readRgb(d / "small.png"), restored = readRgb(d / "restored.png");
  ASSERT_EQ(small.width, 200);
  ASSERT_EQ(small.height, 150);
  ASSERT_EQ(restored.width, 200);
  ASSERT_EQ(restored.height, 150);
  // The top-left world point stays: the 200×150 view's origin is (0, (240 − 150)·1); a threshold
  // changed while minimized shows after the restore.
  for (const auto& [shot, threshold] : {std::pair{small, std::string()}, std::pair{restored, std::string("0.4")}}) {
    const fs::path out = d / ("r" + threshold + ".png");
    std::vector<std::string> args = {"render", "--preset", "cells/stones_seg_scrop", "--size", "200x150", "--origin", "0,90",
                                     "--binary", out.string()};
    if (!threshold.empty()) args.insert(args.end(), {"--threshold", threshold});
    const CliResult r = runSpt(args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(diffToRender(shot, readRgb(out)), 0u) << threshold;
  }
}

TEST_F(ViewerTest, BadFilesGiveOneLineEachAndLoseNothing) {
  const fs::path d = dir();
  std::ofstream(d / "bad_params.txt") << "0.5\n1 2 3\n";
  std::ofstream(d / "not_an_image.png") << "hello";
  const CliResult r =
      view("wait-idle 90000\nset exemplar " + (d / "missing.png").string() + "\ndrop " + (d / "bad_params.txt").string() +
               "\nset structure " + (d / "not_an_image.png").string() + "\nset jittering nan\nset window_shape 9\n"
               "wait-idle 90000\nscreenshot " + (d / "after.png").string() + "\nquit\n",
           {"--size", "200x160", "--preset", "cells/stones_seg_scrop", "--stats", (d / "stats.jsonl").string()}, false,
           true);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  // One line per bad input, naming it; nothing else on stderr.
  EXPECT_EQ(lineCount(r.err), 4) << r.err;
  // The same messages in the window (its message list, which --stats mirrors as "error" lines).
  std::string shown;
  std::ifstream in(d / "stats.jsonl");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("{\"error\":", 0) == 0) shown += line + "\n";
  EXPECT_EQ(lineCount(shown), 4) << shown;
  for (const char* name : {"missing.png", "bad_params.txt", "not_an_image.png", "jittering"})
    EXPECT_NE(shown.find(name), std::string::npos) << name << "\n" << shown;
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad_params.txt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not_an_image.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("jittering"), std::string::npos) << r.err;
  // window shape 9 is clamped to 3 (no message), so the view is that of the edited file.
  pptbf::Params p = pptbf::parseParams(io::readTextFile(fs::path(SPT_SOURCE_DIR) / "presets/cells/stones_seg_scrop_pptbf_params.txt"), "stones");
  p.p[8] = 3;
  io::writeTextFile(d / "edited.txt", p.toText());
  const CliResult rr = runSpt({"render", "--params", (d / "edited.txt").string(), "--size", "200x160", "--binary",
                               (d / "r.png").string()});
  ASSERT_EQ(rr.exitCode, 0) << rr.err;
  EXPECT_EQ(diffToRender(readRgb(d / "after.png"), readRgb(d / "r.png")), 0u);
}

// The whole window (the view with its panels), as the README shows it: the panels draw over the
// view and leave the rest of it as the view screenshot has it. Also kept in the build directory
// (viewer_window.png) for docs/viewer.png.
TEST_F(ViewerTest, WindowScreenshotShowsThePanelsOverTheView) {
  const fs::path d = dir();
  view("wait-idle 90000\nwait-frames 20\nwait-idle 90000\nscreenshot " + (d / "view.png").string() +
           "\nscreenshot-window " + (d / "window.png").string() + "\nquit\n",
       {"--size", "1024x576", "--preset", "cells/stones_seg_scrop", "--mode", "distance"}, true, true);
  const Rgb v = readRgb(d / "view.png"), w = readRgb(d / "window.png");
  ASSERT_EQ(v.width, w.width);
  ASSERT_EQ(v.height, w.height);
  auto differs = [&](int x0, int y0, int x1, int y1) {
    size_t n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x)
        for (int c = 0; c < 3; ++c) n += v.at(x, y, c) != w.at(x, y, c);
    return n;
  };
  EXPECT_GT(differs(10, 10, 300, 300), 10000u);   // the structure panel (top left)
  EXPECT_EQ(differs(700, 200, 900, 400), 0u);     // open view (right of the panels, above the status bar)
  EXPECT_GT(differs(0, w.height - 10, w.width, w.height), 1000u);  // the status bar
  std::error_code ec;
  fs::copy_file(d / "window.png", fs::path(SPT_BUILD_DIR) / "viewer_window.png", fs::copy_options::overwrite_existing, ec);
}

// Quitting while everything is busy — tiles in flight, the texture session being built, a large
// export running — ends at once and cleanly: exit 0, nothing on stderr (no validation message, no
// warning about unfinished submissions), and the cancelled export leaves no file.
TEST_F(ViewerTest, QuitWithWorkInFlightIsClean) {
  const fs::path d = dir();
  const std::string e = std::string(SPT_TEST_DATA_DIR) + "/exemplars/asphalt";
  const auto t0 = std::chrono::steady_clock::now();
  const CliResult r =
      view("wait-frames 2\nexport " + (d / "big.png").string() + " 4096 4096 1\nset mode texture\nwait-frames 2\nquit\n",
           {"--size", "320x240", "--exemplar", e + "/exemplar.png", "--structure", e + "/structure.png", "--params",
            e + "/pptbf_params.txt", "--stats", (d / "stats.jsonl").string()},
           false);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_FALSE(fs::exists(d / "big.png"));
  // The work really was in flight when it quit.
  std::string last;
  std::ifstream in(d / "stats.jsonl");
  for (std::string line; std::getline(in, line);)
    if (line.find("\"complete\"") != std::string::npos) last = line;
  EXPECT_NE(last.find("\"complete\":false"), std::string::npos) << last;
  // A 16 Mpx export alone takes tens of seconds here; the exit waits for no more than the
  // running band and the texture session's build.
  EXPECT_LT(seconds, 60.0);
}

TEST_F(ViewerTest, BadScriptIsRefusedBeforeTheWindowOpens) {
  const CliResult r = view("wait-idle\nfly 3\n", {"--size", "64x64"}, false);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_EQ(lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(":2: unknown action 'fly'"), std::string::npos) << r.err;
}

// The planner asks for exactly the tiles the display shows (no window needed). The display's
// rule, as view_resample.comp evaluates it per tile in f32: screen pixel x shows column
// i = floor(ax + x·b + ½) of the tile whose ax = (ox − wx) / tileScale, b = camScale / tileScale,
// when 0 ≤ i < size. Every pixel must be drawn by a planned tile, and (away from exact
// half-pixel ties, where the slack may add one) every planned tile must show a pixel.
TEST(ViewPlannerGeometry, TileRangeIsExactlyTheTilesThePixelsShow) {
  using viewer::TileGeometry;
  uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return int64_t(state >> 33);
  };
  int exactCases = 0, cases = 0;
  for (const double tileScale : {1.0, 0.5, 2.0, 267.0 / 512.0, 64.0, 0.125})
    for (const double ratio : {1.0, 0.5, 2.0, 0.37, 1.5})
      for (const int width : {1280, 333, 720})
        for (int trial = 0; trial < 6; ++trial) {
          const TileGeometry g{tileScale, 256};
          ++cases;
          const double camScale = tileScale * ratio;
          // The camera keeps its origin on a multiple of its scale (view_camera.h); trial 0 is the
          // default view's origin 0, on a tile corner.
          const double ox = trial == 0 ? 0.0 : double(next() % 200001 - 100000) * camScale;
          int64_t lo = 0, hi = 0;
          viewer::tileRange(ox, ox + (width - 1) * camScale, g, lo, hi);
          int64_t shownLo = INT64_MAX, shownHi = INT64_MIN;
          bool tie = false;
          for (int x = 0; x < width; ++x) {
            const double u = (ox + x * camScale) / tileScale + 0.5;  // exact enough in double
            const int64_t tile = int64_t(std::floor(std::floor(u) / g.size));
            shownLo = std::min(shownLo, tile);
            shownHi = std::max(shownHi, tile);
            if (std::abs(u - std::round(u)) < 2e-3 && int64_t(std::round(u)) % g.size == 0) tie = true;
            bool drawn = false;
            for (int64_t t = lo; t <= hi && !drawn; ++t) {
              const float ax = float((ox - g.wx(t)) / tileScale), b = float(camScale / tileScale);
              const int i = int(std::floor(ax + float(x) * b + 0.5f));
              drawn = i >= 0 && i < g.size;
            }
            ASSERT_TRUE(drawn) << "pixel " << x << " of a view at " << ox << " (scale " << camScale << ", tiles of "
                               << tileScale << "): no planned tile in [" << lo << ", " << hi << "] draws it";
          }
          EXPECT_LE(lo, shownLo);
          EXPECT_GE(hi, shownHi);
          if (!tie) {
            EXPECT_EQ(lo, shownLo) << "view at " << ox << ", scale " << camScale << ", tiles of " << tileScale;
            EXPECT_EQ(hi, shownHi) << "view at " << ox << ", scale " << camScale << ", tiles of " << tileScale;
            ++exactCases;
          }
        }
  EXPECT_GT(exactCases, cases / 2);  // most views have no tie at a tile border
  // The default view (origin 0, 1:1, 1280 wide) needs exactly the tiles its pixels fall in: 0 … 4.
  int64_t lo = 0, hi = 0;
  viewer::tileRange(0.0, 1279.0, TileGeometry{1.0, 256}, lo, hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 1279 / 256);
}

}  // namespace
}  // namespace spt::test
