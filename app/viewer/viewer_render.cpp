// ViewerApp's frame work: the device work within the frame's budget, and the frame itself.
#include "app/viewer/viewer_app.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "app/viewer/compositor.h"
#include "app/viewer/exporter.h"
#include "app/viewer/glfw_window.h"
#include "app/viewer/imgui_layer.h"
#include "app/viewer/panels.h"
#include "app/viewer/script.h"
#include "app/viewer/stats_log.h"
#include "app/viewer/structure_tiles.h"
#include "app/viewer/swapchain.h"
#include "app/viewer/texture_tiles.h"
#include "app/viewer/tile_cache.h"
#include "app/viewer/variant_warmer.h"
#include "app/viewer/view_planner.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "engine/io/presets.h"
#include "engine/pptbf/normalize.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/synthesis/recipe.h"
#include "engine/vk/check.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamps.h"

namespace spt::viewer {
namespace {

// byte(v) = #{k ≥ 1 : v ≥ t[k]}: t[k] = the smallest float whose fieldByte is ≥ k (fieldByte is
// non-decreasing in v, so a binary search over the positive floats' bit patterns finds it).
std::array<float, 256> fieldThresholds(const pptbf::ThresholdStats& st) {
  std::array<float, 256> t{};
  t[0] = 0.0f;
  for (int k = 1; k < 256; ++k) {
    uint32_t lo = 0, hi = 0x7F800000u;  // +0 .. +inf
    while (lo < hi) {
      const uint32_t mid = lo + (hi - lo) / 2;
      float f;
      std::memcpy(&f, &mid, 4);
      if (pptbf::fieldByte(f, st) >= k) hi = mid;
      else lo = mid + 1;
    }
    std::memcpy(&t[k], &lo, 4);
  }
  return t;
}

}  // namespace
void ViewerApp::schedule(ViewPlan& plan) {
  const double budget = budgetMs();
  double left = budget;
  struct Done {
    double& left;
    double budget;
    double& out;
    ~Done() { out = budget - left; }
  } done{left, budget, scheduledMs_};
  // Order: the preview threshold, the previews, the exact threshold, the fine tiles.
  if (!structure_->statsReady()) left -= structure_->advanceStats(left, true);
  auto work = [&](const TileKey& key, const std::vector<TileKey>& pool) {
    if (key.kind == TileKind::Texture) {
      Tile& t = cache_->get(key);
      t.lastUsedFrame = frame_;
      // A synthesis is recorded in parts and submitted over frames, at least one part per frame.
      // While the user drags or edits, at most 10 ms of it a frame: with the whole 18 ms the drag's
      // frames into unseen texture plane were 42–49 ms at p95 against 31–34 ms (2–3 tiles filled
      // in during the 3 s drag against 3–4; the previews cover the rest).
      const double floor = interacting_ ? budget - std::min(budget, 10.0) : 0.0;
      while (left > floor && (texture_->busy() || texture_->startJob(textureJob(t, pool), frame_, interacting_))) {
        left -= std::max(texture_->continueJob(left - floor), 0.5);
        if (!texture_->busy()) break;
      }
      return;
    }
    Tile& t = cache_->get(key);
    t.lastUsedFrame = frame_;
    if (key.kind == TileKind::Preview && t.rowsSubmitted == 0) {
      if (left > 0) left -= structure_->recordWhole({&t}, frame_, left);
      return;
    }
    // Core tiles whose fields are still to come go in runs of horizontally adjacent wanted tiles:
    // one PPTBF window a band (a window pays ≈ 5 ms of its own on lavapipe).
    if (key.kind == TileKind::Core && (t.slot || cache_->assignSlot(t, frame_)) && structure_->runnable(t)) {
      auto wanted = [&](int64_t dx) -> Tile* {
        TileKey k = key;
        k.tx += dx;
        if (std::find(pool.begin(), pool.end(), k) == pool.end()) return nullptr;
        Tile& n = cache_->get(k);
        n.lastUsedFrame = frame_;
        return n.slot || cache_->assignSlot(n, frame_) ? &n : nullptr;
      };
      std::vector<Tile*> run{&t};
      for (int64_t dx = -1; int(run.size()) < StructureTiles::kMaxRun; --dx) {
        Tile* n = wanted(dx);
        if (!n || !structure_->runnable(*n) || !structure_->continuesRun(*n, *run.front())) break;
        run.insert(run.begin(), n);
      }
      for (int64_t dx = 1; int(run.size()) < StructureTiles::kMaxRun; ++dx) {
        Tile* n = wanted(dx);
        if (!n || !structure_->continuesRun(*run.back(), *n)) break;
        run.push_back(n);
      }
      while (left > 0.5 && structure_->runnable(*run.front())) {
        const double c = structure_->advanceRun(run, left, frame_);
        if (c <= 0) break;
        left -= c;
      }
    }
    while (left > 0.5 && structure_->needsWork(t)) {
      const double c = structure_->advanceTile(t, left, frame_);
      if (c <= 0) break;
      left -= c;
    }
  };
  // A texture job whose tile is no longer wanted (left the view, or an older generation) stops.
  {
    bool wanted = false;
    for (const TileKey& job : texture_->jobTiles())
      wanted = wanted || std::find(plan.fineWanted.begin(), plan.fineWanted.end(), job) != plan.fineWanted.end() ||
               std::find(plan.prefetch.begin(), plan.prefetch.end(), job) != plan.prefetch.end();
    if (!wanted) texture_->dropJob();
  }
  // Cheap first (fields already there, new settings), then the previews, then the fine tiles,
  // then the ring around the view.
  // The visible fine tiles of a threshold / χ / ε / label change all in one frame, unless the
  // camera is being dragged: spread over frames of the editing budget, a χ change took 4–6
  // frames (≈ 3 ms of guidance per padded tile on lavapipe, 18 tiles at 1280×720), each paying
  // the frame's own ≈ 20 ms (panels, present), and the view showed old and new tiles side by side.
  {
    std::vector<Tile*> fine, previews;
    for (const TileKey& k : plan.fineWanted)
      if (Tile* t = cache_->find(k); t && t->fieldDone()) fine.push_back(t);
    for (const TileKey& k : plan.previewWanted)
      if (Tile* t = cache_->find(k); t && t->fieldDone()) previews.push_back(t);
    const double restructureBudget = dragging_ ? left : std::max(left, ctx_->isSoftware() ? 90.0 : 16.0);
    left -= structure_->restructure(fine, restructureBudget);
    if (left > 0) left -= structure_->restructure(previews, left);
  }
  {
    std::vector<Tile*> previews;
    for (const TileKey& k : plan.previewWanted) {
      Tile& t = cache_->get(k);
      t.lastUsedFrame = frame_;
      previews.push_back(&t);
    }
    if (left > 0) left -= structure_->recordWhole(previews, frame_, left);
    for (Tile* t : previews) work(t->key, {});  // the binary of those whose field came earlier
  }
  if (!structure_->statsExact() && left > 0) {
    const std::vector<TileKey> cover = structure_->statsCover();
    bool coverComing = !cover.empty();
    for (const TileKey& k : cover)
      coverComing = coverComing && std::find(plan.fineWanted.begin(), plan.fineWanted.end(), k) != plan.fineWanted.end();
    left -= structure_->advanceStats(left, false, coverComing);
  }
  for (const TileKey& k : plan.fineWanted) work(k, plan.fineWanted);
  bool allSubmitted = true;
  for (const TileKey& k : plan.fineWanted)
    if (Tile* t = cache_->find(k); !t || t->rowsSubmitted < t->rows || t->rows == 0) allSubmitted = false;
  if (generalUntilWarm_ && !interacting_ && warmer_->ready(doc_.params)) {
    generalUntilWarm_ = false;
    structure_->pass().setVariants(pptbf::PptbfPass::Variants::Specialized);
  }
  // Once the first view is complete and nobody waits: the general shader's code, built once.
  if (viewComplete_ && !interacting_) warmer_->warmGeneral(doc_.params);
  // Speculative work last and small: a change the user makes next must not queue behind it.
  // None while the user drags or edits: on one queue the frame waits behind all of it. A ring
  // of 4 ms a frame made a drag over cached tiles 16–19 ms a frame (p50) against 11–12 ms without,
  // and a drag into unseen plane no faster (p95 31 against 29 ms; the previews cover it).
  if (allSubmitted && !interacting_) {
    left = std::min(left, 25.0);
    std::vector<Tile*> previews;  // after the fine ring, in one submission
    for (const TileKey& k : plan.prefetch) {
      if (k.kind != TileKind::Preview) {
        work(k, plan.prefetch);
        continue;
      }
      Tile& t = cache_->get(k);
      t.lastUsedFrame = frame_;
      previews.push_back(&t);
    }
    if (left > 0) left -= structure_->recordWhole(previews, frame_, left);
  }
}

std::vector<Tile*> ViewerApp::textureJob(Tile& first, const std::vector<TileKey>& pool) {
  // While the user drags or zooms: one tile (short parts; the view moves on). Otherwise the
  // largest rectangle of up to 3×2 tiles around `first` whose tiles are all in `pool` (the view's
  // wanted tiles, or the ring's) and need work: one window pays the levels' margins once.
  if (interacting_) return {&first};
  auto usable = [&](int64_t tx, int64_t ty) -> Tile* {
    const TileKey k{first.key.kind, first.key.level, tx, ty, first.key.generation};
    if (std::find(pool.begin(), pool.end(), k) == pool.end()) return nullptr;
    Tile& t = cache_->get(k);
    return texture_->needsWork(t) ? &t : nullptr;
  };
  std::vector<Tile*> best{&first};
  // Largest first: 3×2 (768×512 texture pixels) made the first view of the default 1280×720 (5×3
  // tiles) ≈ 0.93× the time of 2×2 groups in alternated runs, and 2×2 ≈ 0.65× of single tiles.
  static constexpr glm::ivec2 kSizes[] = {{3, 2}, {2, 3}, {2, 2}, {3, 1}, {1, 3}, {2, 1}, {1, 2}};
  for (const glm::ivec2 size : kSizes)
    for (int oy = 0; oy < size.y; ++oy)
      for (int ox = 0; ox < size.x; ++ox) {
        std::vector<Tile*> job;
        for (int y = 0; y < size.y; ++y)
          for (int x = 0; x < size.x; ++x) {
            const int64_t tx = first.key.tx - ox + x, ty = first.key.ty - oy + y;
            Tile* t = tx == first.key.tx && ty == first.key.ty ? &first : usable(tx, ty);
            if (t) job.push_back(t);
          }
        if (job.size() == size_t(size.x * size.y) && job.size() > best.size()) best = job;
      }
  return best;
}

void ViewerApp::schedulePreviews(const ViewPlan& plan) {
  if (!structure_->statsReady()) structure_->advanceStats(budgetMs(), true);
  structure_->waitPreviewThreshold();
  std::vector<Tile*> tiles;
  for (const TileKey& k : plan.previewWanted) {
    Tile& t = cache_->get(k);
    t.lastUsedFrame = frame_;
    tiles.push_back(&t);
  }
  structure_->recordWhole(tiles, frame_);
}

void ViewerApp::render(ViewPlan& plan, const std::function<void()>& afterSubmit) {
  uint32_t image = 0;
  const bool haveImage = swapchain_->acquire(image);
  if (!haveImage) {
    swapchainStale_ = true;
    // A view screenshot does not need the window's image: it is still taken this frame, so that
    // what it shows does not depend on the window system (the work after this draw would be in it).
    if (screenshotPaths_.empty()) {
      ImGui::Render();
      if (afterSubmit) afterSubmit();
      return;
    }
  }
  ViewParams vp;
  if (const auto* th = structure_->threshold()) vp.fieldThreshold = fieldThresholds(th->stats());
  vp.previewForeground = texture_->previewForeground();
  vp.previewBackground = texture_->previewBackground();
  vk::Sequence seq(*ctx_);
  if (!frameTimestamps_) frameTimestamps_ = std::make_unique<vk::Timestamps>(*ctx_, 5);
  frameTimestamps_->reset(seq);
  frameTimestamps_->write(seq, 0);
  // Incremental frame: the same camera and display as the last frame → only the positions whose
  // draws changed (a tile completed, a preview replaced) are drawn again, with the fine tiles
  // around them (a preview's rectangle may reach a pixel into its neighbours).
  // Scrolled frame: the camera moved by whole screen pixels at the same scale and every fine tile
  // is drawn 1:1 → the view buffer (previews, background) is shifted, and only the positions whose
  // draws changed or that reach into the uncovered strips are drawn again. (A pan into unseen
  // plane resampled the whole view's previews every frame: ≈ 7 ms of device time at 1280×720.)
  // Not between powers of two: there the fine tiles are resampled too, and f32 rounding at a tie
  // could keep a pixel a fresh frame would draw from the neighbour.
  const bool bgra = swapchain_->isBgra();
  const bool keep = haveLastDraws_ && mode_ == lastDrawnMode_ && compositor_->canKeep(camera_.width, camera_.height, bgra, vp);
  bool incremental = keep && camera_ == lastDrawnCamera_;
  int kx = 0, ky = 0;  // new pixel (x, y) = old pixel (x + kx, y − ky)
  if (keep && !incremental && camera_.scale == lastDrawnCamera_.scale && camera_.width == lastDrawnCamera_.width &&
      camera_.height == lastDrawnCamera_.height) {
    const double fx = (camera_.ox - lastDrawnCamera_.ox) / camera_.scale, fy = (camera_.oy - lastDrawnCamera_.oy) / camera_.scale;
    bool oneToOne = fx == std::round(fx) && fy == std::round(fy) && std::abs(fx) < camera_.width && std::abs(fy) < camera_.height;
    for (const TileDraw& d : plan.fine) {
      const double ax = (camera_.ox - d.wx) / d.scale, ay = (camera_.oy - d.wy) / d.scale;
      oneToOne = oneToOne && d.scale == camera_.scale && ax == std::floor(ax) && ay == std::floor(ay);
    }
    if (oneToOne) {
      kx = int(fx);
      ky = int(fy);
      incremental = true;
    }
  }
  const bool scrolled = kx != 0 || ky != 0;
  auto exposed = [&](const glm::ivec4& r) {  // reaches into the strips the shift leaves uncovered
    const int W = camera_.width, H = camera_.height;
    const int ex0 = kx > 0 ? W - kx : 0, ex1 = kx < 0 ? -kx : 0;  // columns [ex0, W) or [0, ex1)
    const int ey0 = ky > 0 ? ky : 0, ey1 = ky < 0 ? H + ky : H;    // rows [0, ey0) or [ey1, H)
    return (kx > 0 && r.z > ex0) || (kx < 0 && r.x < ex1) || (ky > 0 && r.y < ey0) || (ky < 0 && r.w > ey1);
  };
  auto sameShifted = [&](const TileDraw& now, TileDraw last) {
    last.clip += glm::ivec4(-kx, ky, -kx, ky);
    return now.sameAs(last);
  };
  std::vector<std::vector<const TileDraw*>> perPosition(plan.visiblePositions.size());
  for (const TileDraw& d : plan.previews) perPosition[size_t(d.position)].push_back(&d);
  for (const TileDraw& d : plan.fine) perPosition[size_t(d.position)].push_back(&d);
  std::vector<bool> redraw(plan.visiblePositions.size(), !incremental);
  std::map<std::tuple<int, int, int64_t, int64_t>, std::vector<TileDraw>> draws;
  std::map<std::pair<int64_t, int64_t>, size_t> index;
  for (size_t i = 0; i < plan.visiblePositions.size(); ++i) {
    const TileKey& k = plan.visiblePositions[i];
    const auto key = std::make_tuple(int(k.kind), k.level, k.tx, k.ty);
    std::vector<TileDraw>& now = draws[key];
    for (const TileDraw* d : perPosition[i]) now.push_back(*d);
    index[{k.tx, k.ty}] = i;
    if (!incremental) continue;
    auto it = lastDraws_.find(key);
    bool same = it != lastDraws_.end() && it->second.size() == now.size();
    for (size_t j = 0; same && j < now.size(); ++j) {
      same = sameShifted(now[j], it->second[j]);
      if (scrolled && same && exposed(now[j].clip)) same = false;
    }
    redraw[i] = !same;
    if (!same && now.empty()) incremental = false;  // a place lost its content: clear and redraw all
  }
  if (!incremental) redraw.assign(redraw.size(), true);
  std::vector<bool> fineToo = redraw;
  for (size_t i = 0; i < redraw.size(); ++i) {
    if (!redraw[i]) continue;
    const TileKey& k = plan.visiblePositions[i];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (auto it = index.find({k.tx + dx, k.ty + dy}); it != index.end()) fineToo[it->second] = true;
  }
  // A view screenshot takes precedence this frame; a window screenshot waits for the next.
  const bool shot = !screenshotPaths_.empty();
  const bool windowShot = !shot && !windowShotPaths_.empty();
  compositor_->begin(seq, camera_.width, camera_.height, bgra, vp, !incremental, shot);
  if (incremental && scrolled) compositor_->scroll(seq, kx, ky);
  for (const TileDraw& d : plan.previews) compositor_->prepare(seq, d);
  for (const TileDraw& d : plan.fine) compositor_->prepare(seq, d);
  compositor_->displaysReady(seq);
  frameTimestamps_->write(seq, 1);
  for (const TileDraw& d : plan.previews)
    if (redraw[size_t(d.position)]) compositor_->draw(seq, camera_, d);
  compositor_->layerBarrier(seq);  // the fine tiles win where a preview's rectangle reaches into them
  for (const TileDraw& d : plan.fine) compositor_->draw(seq, camera_, d, fineToo[size_t(d.position)]);
  lastDraws_ = std::move(draws);
  lastDrawnCamera_ = camera_;
  lastDrawnMode_ = mode_;
  haveLastDraws_ = true;
  frameTimestamps_->write(seq, 2);
  if (shot) compositor_->copyToReadback(seq);
  if (haveImage) {
    compositor_->copyToImage(seq, swapchain_->image(image));
    frameTimestamps_->write(seq, 3);
    VkRenderPassBeginInfo rp{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    rp.renderPass = swapchain_->renderPass();
    rp.framebuffer = swapchain_->framebuffer(image);
    rp.renderArea.extent = swapchain_->extent();
    vkCmdBeginRenderPass(seq, &rp, VK_SUBPASS_CONTENTS_INLINE);
    imgui_->render(seq);
    vkCmdEndRenderPass(seq);
    if (windowShot) compositor_->copyImageToReadback(seq, swapchain_->image(image));
  } else {
    ImGui::Render();
    frameTimestamps_->write(seq, 3);
  }
  frameTimestamps_->write(seq, 4);
  const double tSubmit = nowMs();
  seq.submit();
  if (afterSubmit) afterSubmit();
  seq.wait();
  waitMs_ = nowMs() - tSubmit;
  // The phases only when reading them does not wait for the work submitted after the draw.
  const bool phases = frameTimestamps_->supported() && ctx_->queryReadIsFree();
  for (int i = 0; i < 4; ++i) framePhaseMs_[i] = phases ? frameTimestamps_->elapsedMs(i, i + 1) : NAN;
  if (shot || windowShot) {
    const std::vector<uint8_t> rgb = compositor_->readbackRgb();
    for (const std::string& path : shot ? screenshotPaths_ : windowShotPaths_) {
      try {
        io::Image img;
        img.width = compositor_->width();
        img.height = compositor_->height();
        img.channels = 3;
        img.pixels.resize(rgb.size());
        for (size_t k = 0; k < rgb.size(); ++k) img.pixels[k] = float(rgb[k]) / 255.0f;
        io::writeImage(path, img, io::PixelType::U8);
      } catch (const std::exception& ex) {
        reportError("screenshot " + path + ": " + ex.what());
      }
    }
    (shot ? screenshotPaths_ : windowShotPaths_).clear();
  }
  const double tPresent = nowMs();
  if (haveImage && !swapchain_->present(image)) swapchainStale_ = true;
  presentMs_ = nowMs() - tPresent;
  presentedAtMs_ = nowMs();
}


}  // namespace spt::viewer
