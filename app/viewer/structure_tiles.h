#pragma once
// StructureTiles: the device work of the structure modes, in short submissions.
//   - the statistics window (REF's 400² reference window, as `spt render`) → StructureThreshold:
//     the raw threshold value T every tile is thresholded with, and the χ band;
//   - per tile: the PPTBF (one PptbfPass shared by every tile; parameters travel in the command
//     buffers) in bands of rows, each band copied into the tile's slot; after the last band, in the
//     same submission, ThresholdPass (Core tiles) or StructurePipeline (Padded tiles);
//   - threshold, χ, ε, label count changes: only the passes after the field, on the tiles' own
//     fields (StructurePipeline re-records only what changed).
// Every submission is sized by a measured cost per pixel (timestamps) to fit the frame's compute
// budget: lavapipe has one queue, and the frame's own draw waits behind whatever is queued.
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "app/viewer/tile_cache.h"
#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/structure/structure_pipeline.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamp_backlog.h"
#include "engine/vk/timestamps.h"

namespace spt::viewer {

// The PPTBF window of a structure tile (Padded: grown by the slot's padding).
pptbf::Window tileWindow(const TileKey& key, int pad);

class StructureTiles {
 public:
  StructureTiles(vk::Context& ctx, TileCache& cache);
  ~StructureTiles();

  // A new parameter set: a new generation (new tile keys), a new statistics window.
  void setParams(const pptbf::Params& params);
  const pptbf::Params& params() const { return params_; }
  uint64_t generation() const { return generation_; }
  // The settings after the field (host only; tiles re-run their cheap passes).
  void setForegroundFraction(double t);  // the threshold t (a foreground fraction, spec §7.2)
  // Back to the parameter file's own threshold (from the next setParams on).
  void resetThreshold() { fractionOverride_ = false; }
  void setEpsilon(double epsilon);
  void setChi(double chi);
  void setLabels(int nLabels);
  double foregroundFraction() const { return fraction_; }
  double epsilon() const { return epsilon_; }
  double chi() const { return chi_; }
  int labels() const { return nLabels_; }

  // A threshold exists: first a preview one, from the statistics window subsampled 8× (50², at the
  // previews' 8 world units per pixel: 64× fewer PPTBF pixels), then the exact one (REF's 400²
  // window, as spt render).
  bool statsReady() const { return threshold_ != nullptr; }
  bool statsExact() const { return exact_; }
  const structure::StructureThreshold* threshold() const { return threshold_.get(); }
  structure::StructureSettings settings() const { return settings_; }

  // Applies the finished submissions (in queue order).
  void poll();
  // Records and submits up to `budgetMs` of the statistics windows (the preview one first, in one
  // small submission; then the exact one unless `previewOnly`); returns the estimated ms.
  // `coverComing`: the tiles of statsCover() are wanted by the view and will come; the exact
  // window is then copied from their fields once they are submitted instead of rendered.
  double advanceStats(double budgetMs, bool previewOnly = false, bool coverComing = false);
  // The level-0 Core tiles whose fields hold the reference statistics window (400² at scale 1
  // from the origin), of the current generation.
  std::vector<TileKey> statsCover() const;
  // Waits until the preview threshold submitted by advanceStats exists (its 50² window and what
  // was queued before it), so that tiles recorded next get their binary in the same submission.
  void waitPreviewThreshold();
  // Records and submits up to `budgetMs` of `tile`'s work (its PPTBF bands, then its structure;
  // or only its structure when the settings changed). The tile must be of the current generation.
  double advanceTile(Tile& tile, double budgetMs, uint64_t frame);
  // advanceTile for a run of horizontally adjacent Core tiles of one level whose fields have the
  // same rows submitted: one PPTBF window over the run's band of rows (at most kMaxRun tiles).
  double advanceRun(const std::vector<Tile*>& run, double budgetMs, uint64_t frame);
  // Whether `tile` can be in such a run (a Core tile of this generation whose field is not all
  // submitted), and `next` right of it in the same one.
  bool runnable(const Tile& tile) const;
  bool continuesRun(const Tile& last, const Tile& next) const;
  static constexpr int kMaxRun = 6;  // a 1280-pixel view spans at most 6 tiles of 256
  // Records the whole of every tile that needs its field (field and binary) in ONE submission, as
  // previews want: on lavapipe a small tile's own submission, barriers and copies cost about as
  // much as its pixels. Their times update no per-pixel estimate (coarse tiles cost more per
  // pixel than the fine ones the estimates are for). Returns the estimated ms.
  double recordWhole(const std::vector<Tile*>& tiles, uint64_t frame, double budgetMs = 1e300);
  // Re-runs the passes after the field (new threshold, χ, ε, labels) of tiles whose field is done,
  // as many as fit `budgetMs`, in ONE submission; returns the estimated ms.
  double restructure(const std::vector<Tile*>& tiles, double budgetMs);
  // Whether `tile` shows the current settings (field complete and structured with them).
  bool complete(const Tile& tile) const;
  // Structured with the settings in use now (possibly the preview threshold's).
  bool upToDate(const Tile& tile) const;
  // Whether a draw submitted now has something of it to show: structured once (possibly with
  // older settings), or its structure recorded in a submission already made (the same queue runs
  // it before the draw, and the draw's barrier makes it visible).
  static bool drawable(const Tile& tile) {
    return tile.structured || (tile.structurePending && tile.rows > 0 && tile.rowsSubmitted == tile.rows);
  }
  bool needsWork(const Tile& tile) const;

  int inFlight() const { return int(inFlight_.size()); }
  double pptbfMsPerPixel() const { return pptbfMsPerPixel_; }
  pptbf::PptbfPass& pass() { return *pass_; }
  // Waits for everything submitted (tests, shutdown).
  void drain();


 private:
  static constexpr unsigned kNoStages = 0x100, kMixedStages = 0x200;
  struct InFlight {
    vk::Sequence seq;
    std::unique_ptr<vk::Timestamps> timestamps;
    int64_t pptbfPixels = 0, structurePixels = 0;
    int previewTiles = 0;  // recordWhole: the Preview tiles of the submission (timed as a whole)
    // The structure stages (StructurePipeline::Stage bits) every tile of the submission records,
    // kMixedStages when they differ (its time then updates no estimate).
    unsigned structureStages = kNoStages;
    std::function<void()> done;
  };
  InFlight begin();
  void submit(InFlight&& f);
  // What a finished submission's timestamps are read for (TimestampBacklog: later, when free).
  struct Measured {
    int64_t pptbfPixels = 0, structurePixels = 0;
    int previewTiles = 0;
    unsigned structureStages = kNoStages;
  };
  void learn(const vk::Timestamps& ts, const Measured& m);
  // What a finished submission did to one of its tiles: its field rows [0, rows) are done, and
  // (structured) its structure passes ran with the settings of the submission.
  struct TileDone {
    TileKey key;
    uint64_t serial;
    int rows;
    bool structured;
  };
  // The completion of a submission over `done` recorded with settings `s` (f.done).
  std::function<void()> completion(std::vector<TileDone> done, const structure::StructureSettings& s);
  // Records rows [r0, r1) of the tile's PPTBF window `w` into its slot (timed: timestamp 1 after
  // the PPTBF, before the copies).
  void recordField(InFlight& f, Tile& tile, const pptbf::Window& w, int r0, int r1, bool timed);
  // Records the whole fields of a run of horizontally adjacent unpadded Core-like tiles of one
  // level (one PPTBF window, width ≤ the pass's) into their slots: rows [r0, r1) (timed: timestamp
  // 1 after the PPTBF).
  void recordFieldRun(InFlight& f, const std::vector<Tile*>& run, int r0, int r1, bool timed);
  // The statsCover() tiles when all their fields are submitted (else none), and the copies of the
  // statistics window out of their fields into the readback.
  std::vector<const Tile*> submittedCover() const;
  void copyStatsFromCover(InFlight& f, const std::vector<const Tile*>& cover);
  // Records the tile's structure passes; notes their stages in `f`.
  void recordStructure(InFlight& f, Tile& tile);
  // The stages recordStructure would record for the tile now.
  unsigned structureStages(const Tile& tile) const;
  void updateSettings();
  double structureCost(const Tile& tile) const;

  vk::Context& ctx_;
  TileCache& cache_;
  std::unique_ptr<pptbf::PptbfPass> pass_;
  pptbf::Params params_{};
  uint64_t generation_ = 0;
  double fraction_ = 0.5, epsilon_ = 0.02, chi_ = 1.0;
  int nLabels_ = 1;
  bool fractionOverride_ = false;
  // Statistics window of the current generation.
  vk::Buffer statsReadback_, previewReadback_;
  int statsRowsSubmitted_ = 0, statsRowsDone_ = 0;
  bool previewSubmitted_ = false, exact_ = false;
  std::unique_ptr<structure::StructureThreshold> threshold_;
  structure::StructureSettings settings_{};
  std::deque<InFlight> inFlight_;
  double pptbfMsPerPixel_;      // measured (exponential average)
  // A whole Preview tile (field and binary) in a recordWhole submission: coarse pixels cost ≈ 4×
  // fine ones (few per point-set key: evaluated in place) and a small tile's fixed commands as much
  // again, so the per-pixel estimate would let prefetched previews overrun their budget 4-6×.
  double previewMsPerTile_;
  bool previewMeasured_ = false;
  // Of a Padded tile's structure passes per padded pixel, by the stages recorded (index: the
  // Stage bits): a χ or ε change re-runs the guidance alone, ≈ 5× cheaper than all three, and
  // one estimate for both made such a change take 5–6 frames.
  double structureMsPerPixel_[8];
  bool structureMeasured_[8] = {};  // the first measurement replaces the guess
  vk::TimestampBacklog<Measured> timestamps_;
  std::vector<VkBufferCopy> copyRegions_;
};

}  // namespace spt::viewer
