#include "app/viewer/structure_tiles.h"

#include <algorithm>
#include <tuple>
#include <cmath>
#include <cstring>

#include "engine/vk/barriers.h"
#include "engine/vk/context.h"

namespace spt::viewer {
namespace {
constexpr int kStatsSize = 400;  // structure::referenceStatisticsWindow()
constexpr int kPreviewStatsSize = 50;  // the same window at 8 world units per pixel
constexpr int kMinRows = 8;
}  // namespace

pptbf::Window tileWindow(const TileKey& key, int pad) {
  const int t = tileSize(key.kind);
  const double s = std::ldexp(1.0, key.level);
  pptbf::Window w{double(key.tx) * t * s, double(key.ty) * t * s, s, t, t};
  return key.kind == TileKind::Padded ? structure::paddedWindow(w, pad) : w;
}

StructureTiles::StructureTiles(vk::Context& ctx, TileCache& cache)
    : ctx_(ctx), cache_(cache),
      // The statistics window is the tallest window (400²; a padded tile is 256 + 2·38 = 332), a
      // run of Core tiles the widest.
      pass_(std::make_unique<pptbf::PptbfPass>(
          ctx, std::max({kStatsSize, tileSize(TileKind::Padded) + 2 * cache.padding(), kMaxRun * tileSize(TileKind::Core)}),
          std::max(kStatsSize, tileSize(TileKind::Padded) + 2 * cache.padding()))),
      statsReadback_(ctx, size_t(kStatsSize) * kStatsSize * sizeof(float), vk::MemoryUse::Readback),
      previewReadback_(ctx, size_t(kPreviewStatsSize) * kPreviewStatsSize * sizeof(float), vk::MemoryUse::Readback),
      // First guesses until the timestamps say better: lavapipe ≈ 0.6 µs per PPTBF pixel on 2 cores.
      pptbfMsPerPixel_(ctx.isSoftware() ? 6e-4 : 2e-6),
      previewMsPerTile_(ctx.isSoftware() ? 3.0 : 0.05),
      structureMsPerPixel_{},
      timestamps_(ctx, 3) {
  for (double& c : structureMsPerPixel_) c = ctx.isSoftware() ? 6e-5 : 2e-7;
}

StructureTiles::~StructureTiles() { drain(); }

void StructureTiles::drain() {
  while (!inFlight_.empty()) {
    inFlight_.front().seq.wait();
    poll();
  }
}

void StructureTiles::setParams(const pptbf::Params& params) {
  params_ = params;
  ++generation_;
  pass_->setParams(params);
  if (!fractionOverride_) fraction_ = params.threshold;
  threshold_.reset();
  statsRowsSubmitted_ = statsRowsDone_ = 0;
  previewSubmitted_ = exact_ = false;
}

void StructureTiles::setForegroundFraction(double t) {
  fraction_ = std::clamp(std::isfinite(t) ? t : 0.5, 0.0, 1.0);
  fractionOverride_ = true;
  if (threshold_) threshold_->setForegroundFraction(fraction_);
  updateSettings();
}
void StructureTiles::setEpsilon(double e) {
  epsilon_ = std::clamp(std::isfinite(e) ? e : 0.0, 0.0, 0.5);
  updateSettings();
}
void StructureTiles::setChi(double c) {
  chi_ = std::clamp(std::isfinite(c) ? c : 1.0, 0.0, 1.0);
  updateSettings();
}
void StructureTiles::setLabels(int n) {
  nLabels_ = std::clamp(n, 1, 65535);
  updateSettings();
}

void StructureTiles::updateSettings() {
  if (threshold_) settings_ = structure::makeSettings(*threshold_, epsilon_, float(chi_), nLabels_);
}

StructureTiles::InFlight StructureTiles::begin() {
  InFlight f{vk::Sequence(ctx_), nullptr};
  if ((f.timestamps = timestamps_.take())) {
    f.timestamps->reset(f.seq);
    f.timestamps->write(f.seq, 0);
  }
  // Earlier work on the slots and the pass (previous frames' draws read the slots).
  vk::beforeTransferWrite(f.seq);
  return f;
}

void StructureTiles::submit(InFlight&& f) {
  if (f.timestamps) f.timestamps->write(f.seq, 2);
  f.seq.submit();
  inFlight_.push_back(std::move(f));
}

void StructureTiles::poll() {
  while (!inFlight_.empty() && inFlight_.front().seq.poll()) {
    InFlight f = std::move(inFlight_.front());
    inFlight_.pop_front();
    timestamps_.add(std::move(f.timestamps), Measured{f.pptbfPixels, f.structurePixels, f.previewTiles, f.structureStages});
    if (f.done) f.done();
  }
  timestamps_.drain([this](const vk::Timestamps& ts, const Measured& m) { learn(ts, m); });
}

void StructureTiles::learn(const vk::Timestamps& ts, const Measured& m) {
  // [0, 1]: the PPTBF bands; [1, 2]: the copies and the structure passes.
  const double a = ts.elapsedMs(0, 1), b = ts.elapsedMs(1, 2);
  if (m.pptbfPixels > 0 && a > 0) pptbfMsPerPixel_ = 0.7 * pptbfMsPerPixel_ + 0.3 * (a / double(m.pptbfPixels));
  if (m.structurePixels > 0 && b > 0 && m.structureStages < 8) {
    double& c = structureMsPerPixel_[m.structureStages];
    const double v = b / double(m.structurePixels);
    c = structureMeasured_[m.structureStages] ? 0.7 * c + 0.3 * v : v;
    structureMeasured_[m.structureStages] = true;
  }
  if (m.previewTiles > 0) {
    const double v = ts.elapsedMs(0, 2) / m.previewTiles;
    if (v > 0) previewMsPerTile_ = previewMeasured_ ? 0.7 * previewMsPerTile_ + 0.3 * v : v;
    previewMeasured_ = true;
  }
}

std::vector<TileKey> StructureTiles::statsCover() const {
  const pptbf::Window w = structure::referenceStatisticsWindow();
  const int t = tileSize(TileKind::Core);
  std::vector<TileKey> keys;
  if (w.scale != 1.0 || w.ox != 0.0 || w.oy != 0.0 || w.width != kStatsSize || w.height != kStatsSize) return keys;
  for (int ty = 0; ty * t < w.height; ++ty)
    for (int tx = 0; tx * t < w.width; ++tx) keys.push_back(TileKey{TileKind::Core, 0, tx, ty, generation_});
  return keys;
}

std::vector<const Tile*> StructureTiles::submittedCover() const {
  std::vector<const Tile*> cover;
  for (const TileKey& k : statsCover()) {
    const Tile* t = cache_.find(k);
    if (!t || !t->slot || t->slot->pad != 0 || t->rows == 0 || t->rowsSubmitted < t->rows) return {};
    cover.push_back(t);
  }
  return cover;
}

void StructureTiles::copyStatsFromCover(InFlight& f, const std::vector<const Tile*>& cover) {
  // The reference window's pixels are the cover tiles' field pixels (the PPTBF of a position does
  // not depend on the window it is computed in): the view's first tiles give the exact threshold
  // without the 160 k PPTBF pixels of the window (≈ 9 % of a first 1280×720 view).
  const int t = tileSize(TileKind::Core), nx = (kStatsSize + t - 1) / t;
  for (size_t i = 0; i < cover.size(); ++i) {
    const int tx = int(i) % nx, ty = int(i) / nx;
    const int w = std::min(t, kStatsSize - tx * t), h = std::min(t, kStatsSize - ty * t);
    copyRegions_.clear();
    for (int r = 0; r < h; ++r)
      copyRegions_.push_back({size_t(r) * t * sizeof(float), (size_t(ty * t + r) * kStatsSize + size_t(tx) * t) * sizeof(float),
                              size_t(w) * sizeof(float)});
    vk::recordCopyRegions(f.seq, cover[i]->slot->field, statsReadback_, copyRegions_);
  }
  vk::transferBarrier(f.seq);
}

double StructureTiles::advanceStats(double budgetMs, bool previewOnly, bool coverComing) {
  if (exact_) return 0;
  double cost = 0;
  const uint64_t gen = generation_;
  if (!previewSubmitted_) {
    // The preview threshold: the reference window at 1/4 resolution, in one small submission.
    const pptbf::Window w{0.0, 0.0, double(kStatsSize) / kPreviewStatsSize, kPreviewStatsSize, kPreviewStatsSize};
    InFlight f = begin();
    pass_->record(f.seq, w);
    if (f.timestamps) f.timestamps->write(f.seq, 1);
    vk::recordCopy(f.seq, pass_->field(), previewReadback_, previewReadback_.size());
    vk::transferBarrier(f.seq);
    f.pptbfPixels = int64_t(kPreviewStatsSize) * kPreviewStatsSize;
    f.done = [this, gen] {
      if (gen != generation_ || exact_) return;
      const auto* v = static_cast<const float*>(previewReadback_.mapped());
      threshold_ = std::make_unique<structure::StructureThreshold>(
          std::vector<float>(v, v + kPreviewStatsSize * kPreviewStatsSize), fraction_);
      updateSettings();
    };
    previewSubmitted_ = true;
    cost += f.pptbfPixels * pptbfMsPerPixel_;
    submit(std::move(f));
  }
  if (previewOnly || statsRowsSubmitted_ >= kStatsSize) return cost;
  auto exactFromReadback = [this, gen] {
    const auto* v = static_cast<const float*>(statsReadback_.mapped());
    threshold_ = std::make_unique<structure::StructureThreshold>(std::vector<float>(v, v + kStatsSize * kStatsSize),
                                                                 fraction_);
    exact_ = true;
    updateSettings();
  };
  if (statsRowsSubmitted_ == 0) {
    if (const std::vector<const Tile*> cover = submittedCover(); !cover.empty()) {
      InFlight f = begin();
      copyStatsFromCover(f, cover);
      if (f.timestamps) f.timestamps->write(f.seq, 1);
      f.done = [this, gen, exactFromReadback] {
        if (gen != generation_) return;
        statsRowsDone_ = kStatsSize;
        exactFromReadback();
      };
      statsRowsSubmitted_ = kStatsSize;
      submit(std::move(f));
      return cost;
    }
    if (coverComing) return cost;
  }
  if (cost >= budgetMs) return cost;
  const pptbf::Window w = structure::referenceStatisticsWindow();
  const int rows = std::clamp(int((budgetMs - cost) / (pptbfMsPerPixel_ * w.width)), kMinRows, kStatsSize - statsRowsSubmitted_);
  const int r0 = statsRowsSubmitted_, r1 = r0 + rows;
  InFlight f = begin();
  pass_->record(f.seq, w, r0, r1);
  if (f.timestamps) f.timestamps->write(f.seq, 1);
  const size_t row = size_t(w.width) * sizeof(float);
  vk::recordCopy(f.seq, pass_->field(), statsReadback_, (r1 - r0) * row, r0 * row, r0 * row);
  vk::transferBarrier(f.seq);
  f.pptbfPixels = int64_t(rows) * w.width;
  f.done = [this, gen, r1, exactFromReadback] {
    if (gen != generation_) return;
    statsRowsDone_ = r1;
    if (statsRowsDone_ < kStatsSize) return;
    exactFromReadback();
  };
  statsRowsSubmitted_ = r1;
  submit(std::move(f));
  return cost + rows * w.width * pptbfMsPerPixel_;
}

void StructureTiles::waitPreviewThreshold() {
  while (!threshold_ && previewSubmitted_ && !inFlight_.empty()) {
    inFlight_.front().seq.wait();
    poll();
  }
}

bool StructureTiles::upToDate(const Tile& t) const {
  if (!threshold_ || !t.structured) return false;
  if (isCoreLike(t.key.kind)) return t.settings.threshold == settings_.threshold;
  return t.settings == settings_;
}

bool StructureTiles::complete(const Tile& t) const {
  return exact_ && t.key.generation == generation_ && t.fieldDone() && upToDate(t);
}

bool StructureTiles::needsWork(const Tile& t) const {
  if (t.key.generation != generation_) return false;
  if (t.rows == 0 || t.rowsSubmitted < t.rows) return true;
  if (!t.fieldDone() || t.structurePending || !threshold_) return false;  // waiting
  return !upToDate(t);
}

unsigned StructureTiles::structureStages(const Tile& t) const {
  return t.slot->structure ? t.slot->structure->pending(settings_) : unsigned(structure::StructurePipeline::kThreshold);
}

double StructureTiles::structureCost(const Tile& t) const {
  const double px = double(t.slot->pitch) * t.slot->pitch;
  if (isCoreLike(t.key.kind)) return px * structureMsPerPixel_[structure::StructurePipeline::kAll] * 0.1;
  return px * structureMsPerPixel_[structureStages(t) & 7u];
}

void StructureTiles::recordStructure(InFlight& f, Tile& tile) {
  vk::Sequence& seq = f.seq;
  Slot& slot = *tile.slot;
  const structure::StructureSettings s = settings_;
  // Core tiles (threshold only, a tenth of the cost) are not timed by stage.
  const unsigned stages = isCoreLike(tile.key.kind) ? kMixedStages : structureStages(tile);
  f.structureStages = f.structureStages == kNoStages || f.structureStages == stages ? stages : kMixedStages;
  if (slot.threshold) {
    slot.threshold->record(seq, s.threshold);
  } else {
    slot.structure->record(seq, s);
  }
  tile.structurePending = true;
  // The frame recorded after this submission (same queue) already sees the new outputs: its
  // display is remade now, not a frame later.
  ++tile.contentVersion;
  const TileKey key = tile.key;
  const uint64_t serial = tile.serial;
  seq.onEnd([this, key, serial, s](bool submitted) {
    if (submitted) return;
    if (Tile* t = cache_.find(key); t && t->serial == serial) t->structurePending = false;
  });
}

std::function<void()> StructureTiles::completion(std::vector<TileDone> done, const structure::StructureSettings& s) {
  return [this, done = std::move(done), s] {
    for (const TileDone& d : done) {
      Tile* t = cache_.find(d.key);
      if (!t || t->serial != d.serial) continue;
      --t->pendingSequences;
      t->rowsDone = std::max(t->rowsDone, d.rows);
      if (d.structured) {
        t->structurePending = false;
        t->structured = true;
        t->settings = s;
      }
    }
  };
}

double StructureTiles::restructure(const std::vector<Tile*>& tiles, double budgetMs) {
  if (!threshold_) return 0;
  std::optional<InFlight> f;
  double cost = 0;
  std::vector<TileDone> done;
  for (Tile* t : tiles) {
    if (cost >= budgetMs) break;
    if (!t->slot || t->key.generation != generation_ || !t->fieldDone() || t->structurePending || upToDate(*t)) continue;
    if (!f) {
      f.emplace(begin());
      if (f->timestamps) f->timestamps->write(f->seq, 1);
    }
    cost += structureCost(*t);  // before recording: it asks what is pending
    recordStructure(*f, *t);
    f->structurePixels += int64_t(t->slot->pitch) * t->slot->pitch;
    ++t->pendingSequences;
    done.push_back({t->key, t->serial, 0, true});
  }
  if (!f) return 0;
  f->done = completion(std::move(done), settings_);
  submit(std::move(*f));
  return cost;
}

void StructureTiles::recordField(InFlight& f, Tile& tile, const pptbf::Window& w, int r0, int r1, bool timed) {
  Slot& slot = *tile.slot;
  pass_->record(f.seq, w, r0, r1);
  if (timed && f.timestamps) f.timestamps->write(f.seq, 1);
  const size_t row = size_t(w.width) * sizeof(float), bytes = size_t(r1 - r0) * row;
  vk::recordCopy(f.seq, pass_->field(), slot.field, bytes, r0 * row, r0 * row);
  if (slot.label.valid()) vk::recordCopy(f.seq, pass_->label(), slot.label, bytes, r0 * row, r0 * row);
  vk::transferBarrier(f.seq);
  tile.rowsSubmitted = r1;
  // The field is rewritten: the structure outputs no longer match it.
  tile.structured = false;
  if (slot.structure) slot.structure->invalidate();
}

void StructureTiles::recordFieldRun(InFlight& f, const std::vector<Tile*>& run, int r0, int r1, bool timed) {
  // One PPTBF window over the run (the plane's pixels do not depend on the window), each tile's
  // columns copied into its slot.
  const int t = tileSize(run.front()->key.kind), n = int(run.size());
  pptbf::Window w = tileWindow(run.front()->key, 0);
  w.width = n * t;
  pass_->record(f.seq, w, r0, r1);
  if (timed && f.timestamps) f.timestamps->write(f.seq, 1);
  const size_t row = size_t(t) * sizeof(float);
  for (int i = 0; i < n; ++i) {
    copyRegions_.clear();
    for (int r = r0; r < r1; ++r) copyRegions_.push_back({(size_t(r) * w.width + size_t(i) * t) * sizeof(float), r * row, row});
    vk::recordCopyRegions(f.seq, pass_->field(), run[size_t(i)]->slot->field, copyRegions_);
  }
  vk::transferBarrier(f.seq);
  for (Tile* tile : run) {
    tile->rows = t;
    tile->rowsSubmitted = r1;
    tile->structured = false;
    if (tile->slot->structure) tile->slot->structure->invalidate();
  }
}

namespace {
// A tile whose field can be cut from a wider window (recordFieldRun): Core-like, unpadded, no labels.
bool fieldAlone(const Tile& t) { return t.slot && isCoreLike(t.key.kind) && t.slot->pad == 0 && !t.slot->label.valid(); }
// `next` is right of `last` on the same row of the same level and kind.
bool rightOf(const Tile& last, const Tile& next) {
  return next.key.kind == last.key.kind && next.key.level == last.key.level && next.key.ty == last.key.ty &&
         next.key.tx == last.key.tx + 1;
}
}  // namespace

bool StructureTiles::runnable(const Tile& tile) const {
  return tile.key.kind == TileKind::Core && tile.key.generation == generation_ && fieldAlone(tile) &&
         (tile.rows == 0 || tile.rowsSubmitted < tile.rows);
}

bool StructureTiles::continuesRun(const Tile& last, const Tile& next) const {
  return runnable(next) && rightOf(last, next) && next.rowsSubmitted == last.rowsSubmitted;
}

double StructureTiles::advanceRun(const std::vector<Tile*>& run, double budgetMs, uint64_t frame) {
  if (run.size() == 1) return advanceTile(*run.front(), budgetMs, frame);
  const int t = tileSize(TileKind::Core), width = int(run.size()) * t;
  const int r0 = run.front()->rowsSubmitted;
  int rows = int(budgetMs / (pptbfMsPerPixel_ * width));
  rows = std::clamp(rows / kMinRows * kMinRows, kMinRows, t - r0);
  const int r1 = r0 + rows;
  InFlight f = begin();
  recordFieldRun(f, run, r0, r1, true);
  f.pptbfPixels = int64_t(rows) * width;
  double cost = double(f.pptbfPixels) * pptbfMsPerPixel_;
  std::vector<TileDone> done;
  const bool structured = r1 == t && threshold_;
  for (Tile* tile : run) {
    if (structured) {
      cost += structureCost(*tile);
      recordStructure(f, *tile);
      f.structurePixels += int64_t(tile->slot->pitch) * tile->slot->pitch;
    }
    ++tile->pendingSequences;
    tile->lastUsedFrame = std::max(tile->lastUsedFrame, frame);
    done.push_back({tile->key, tile->serial, r1, bool(structured)});
  }
  f.done = completion(std::move(done), settings_);
  submit(std::move(f));
  return cost;
}

double StructureTiles::recordWhole(const std::vector<Tile*>& tiles, uint64_t frame, double budgetMs) {
  // The tiles the budget takes, in order (the one that crosses it too).
  std::vector<Tile*> todo;
  double cost = 0;
  for (Tile* tp : tiles) {
    if (cost >= budgetMs) break;
    Tile& tile = *tp;
    if (tile.key.generation != generation_ || tile.rowsSubmitted > 0 || !needsWork(tile)) continue;
    if (!tile.slot && !cache_.assignSlot(tile, frame)) continue;
    const bool preview = tile.key.kind == TileKind::Preview;
    const pptbf::Window w = tileWindow(tile.key, tile.slot->pad);
    cost += preview ? previewMsPerTile_ : double(w.width) * w.height * pptbfMsPerPixel_;
    if (threshold_ && !preview) cost += structureCost(tile);
    todo.push_back(tp);
  }
  if (todo.empty()) return 0;
  // Runs of horizontally adjacent Core-like tiles of one level share one PPTBF window: a window
  // pays ≈ 3–5 ms of its own on lavapipe whatever its size (`spt bench pptbf --batch 24 --size 32`:
  // 70 ms for 24 windows of 32²), and the 24 previews of a 1280×720 view came one window each.
  std::vector<std::vector<Tile*>> runs;
  {
    std::vector<Tile*> joinable;
    for (Tile* tp : todo) {
      if (fieldAlone(*tp)) joinable.push_back(tp);
      else runs.push_back({tp});
    }
    std::sort(joinable.begin(), joinable.end(), [](const Tile* a, const Tile* b) {
      return std::tie(a->key.kind, a->key.level, a->key.ty, a->key.tx) < std::tie(b->key.kind, b->key.level, b->key.ty, b->key.tx);
    });
    for (Tile* tp : joinable) {
      const size_t most = size_t(pass_->maxWidth() / tileSize(tp->key.kind));
      if (!runs.empty() && runs.back().size() < most && fieldAlone(*runs.back().back()) && rightOf(*runs.back().back(), *tp))
        runs.back().push_back(tp);
      else
        runs.push_back({tp});
    }
  }
  InFlight f = begin();
  std::vector<TileDone> done;
  bool first = true;
  for (const std::vector<Tile*>& run : runs) {
    if (!first) vk::beforeTransferWrite(f.seq);  // the previous window's reads of the pass's buffers
    first = false;
    if (run.size() > 1) {
      recordFieldRun(f, run, 0, tileSize(run.front()->key.kind), false);
    } else {
      Tile& tile = *run.front();
      const pptbf::Window w = tileWindow(tile.key, tile.slot->pad);
      tile.rows = w.height;
      recordField(f, tile, w, 0, w.height, false);
    }
    for (Tile* tp : run) {
      Tile& tile = *tp;
      f.previewTiles += tile.key.kind == TileKind::Preview ? 1 : 0;
      const bool structured = threshold_ != nullptr;
      if (structured) recordStructure(f, tile);
      ++tile.pendingSequences;
      tile.lastUsedFrame = std::max(tile.lastUsedFrame, frame);
      done.push_back({tile.key, tile.serial, tile.rows, structured});
    }
  }
  if (f.timestamps) f.timestamps->write(f.seq, 1);
  f.structureStages = kMixedStages;
  f.done = completion(std::move(done), settings_);
  submit(std::move(f));
  return cost;
}

double StructureTiles::advanceTile(Tile& tile, double budgetMs, uint64_t frame) {
  if (tile.key.generation != generation_ || !needsWork(tile)) return 0;
  if (!tile.slot && !cache_.assignSlot(tile, frame)) return 0;
  Slot& slot = *tile.slot;
  const pptbf::Window w = tileWindow(tile.key, slot.pad);
  if (tile.rows == 0) tile.rows = w.height;
  const TileKey key = tile.key;
  const uint64_t serial = tile.serial;
  InFlight f = begin();
  double cost = 0;
  int r1 = tile.rowsDone;
  if (tile.rowsSubmitted < tile.rows) {
    const int r0 = tile.rowsSubmitted;
    int rows = int(budgetMs / (pptbfMsPerPixel_ * w.width));
    rows = std::clamp(rows / kMinRows * kMinRows, kMinRows, tile.rows - r0);
    r1 = r0 + rows;
    recordField(f, tile, w, r0, r1, true);
    f.pptbfPixels = int64_t(rows) * w.width;
    cost += f.pptbfPixels * pptbfMsPerPixel_;
  } else if (f.timestamps) {
    f.timestamps->write(f.seq, 1);
  }
  bool structured = false;
  if (tile.rowsSubmitted == tile.rows && threshold_) {
    cost += structureCost(tile);  // before recording: it asks what is pending
    recordStructure(f, tile);
    f.structurePixels = int64_t(slot.pitch) * slot.pitch;
    structured = true;
  }
  f.done = completion({{key, serial, r1, structured}}, settings_);
  ++tile.pendingSequences;
  tile.lastUsedFrame = std::max(tile.lastUsedFrame, frame);
  submit(std::move(f));
  return cost;
}

}  // namespace spt::viewer
