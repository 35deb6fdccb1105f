#include "estimator/estimate.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/pptbf/field_renderer.h"
#include "engine/pptbf/normalize.h"
#include "engine/structure/edt_reference.h"
#include "engine/structure/grid.h"
#include "engine/structure/structure_pipeline.h"
#include "estimator/descriptor_pass.h"
#include "estimator/sampler.h"
#include "estimator/structure_batch.h"
#include "estimator/structure_distance.h"

namespace spt::estimator {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Streams of the estimator's hashes (sampleHash(seed, index, stream)): far above the sampler's.
enum : uint32_t { kWindowStream = 1000, kMoveStream = 1100, kAcceptStream = 1200 };

// ---- moves of the continuous parameters ----------------------------------------------------------

enum class MoveKind { Add, Log2, AddCell };  // value + σ·n | value · 2^(σ·n) | value + σ·n·(cell size in u)
struct MoveRule {
  int index;
  MoveKind kind;
  double step;  // σ at step scale 1
  double lo, hi;
};

// The parameters the structure depends on (as sampler.cpp's canonical form): the window's unless
// the mixture selects by footprint only (3, 4), the feature's unless it is constant (0, 5).
std::vector<MoveRule> movesFor(const pptbf::Params& P) {
  std::vector<MoveRule> m = {{1, MoveKind::Add, 0.12, 0, 1},      {3, MoveKind::Add, 0.04, -2, 2},
                             {4, MoveKind::Log2, 0.2, 0.05, 10},  {5, MoveKind::AddCell, 0.04, 0, 1}};
  if (P.turbulenceAmplitude() > 0) {
    m.push_back({6, MoveKind::Add, 0.1, 0, 1});
    m.push_back({7, MoveKind::Log2, 0.25, 0.1, 16});
  }
  const int mix = P.featureMixture();
  if (mix != 3 && mix != 4) {
    m.push_back({9, MoveKind::Add, 0.5, 2, 10});
    m.push_back({10, MoveKind::Add, 0.1, 0, 1});
    m.push_back({11, MoveKind::Add, 0.2, 1, 3});
    m.push_back({12, MoveKind::Add, 0.15, 0, 2});
    m.push_back({13, MoveKind::Add, 0.1, 0, 1});
    m.push_back({14, MoveKind::Log2, 0.3, 1.0 / 32, 8});
  }
  if (mix != 0 && mix != 5) {
    m.push_back({16, MoveKind::Add, 0.2, 1, 3});
    m.push_back({17, MoveKind::Add, 0.1, 0, 1});
    m.push_back({18, MoveKind::Add, 0.4, 0, 5});
    m.push_back({21, MoveKind::Log2, 0.2, 0.1, 20});
    m.push_back({22, MoveKind::Add, 0.1, 0, 1});
    m.push_back({24, MoveKind::Add, 0.1, 0, 2});
    m.push_back({25, MoveKind::Add, 0.08, 0.02, 1});
    m.push_back({26, MoveKind::Add, 0.08, 0, 1});
    m.push_back({27, MoveKind::Add, 0.05, 0, 1});
  }
  return m;
}

struct Rng {
  uint64_t seed, index;
  double u(uint32_t stream) const { return uniform01(sampleHash(seed, index, stream)); }
  // ≈ N(0, 1): the sum of four uniforms, centred and scaled (no libm, identical everywhere).
  double normal(uint32_t stream) const {
    double s = 0;
    for (uint32_t k = 0; k < 4; ++k) s += uniform01(sampleHash(seed, index, stream, k + 1));
    return (s - 2.0) * std::sqrt(3.0);
  }
};

// A random move of `c`: each relevant parameter with probability 2/n (at least one), the scale with
// probability 0.3 and the threshold with 0.25; σ · `stepScale`.
Candidate propose(const Candidate& c, double stepScale, const Rng& rng) {
  Candidate out = c;
  out.fullSizeObjective.reset();  // another candidate: not yet scored at the exemplar's size
  out.windowsObjective.reset();
  const std::vector<MoveRule> moves = movesFor(c.params);
  const double p = std::min(1.0, 2.0 / double(moves.size()));
  const size_t forced = size_t(rng.u(kMoveStream) * double(moves.size())) % moves.size();
  for (size_t i = 0; i < moves.size(); ++i) {
    const MoveRule& r = moves[i];
    if (i != forced && rng.u(kMoveStream + 1 + uint32_t(r.index)) >= p) continue;
    const double n = rng.normal(kMoveStream + 40 + uint32_t(r.index)) * r.step * stepScale;
    double v = out.params.p[size_t(r.index)];
    switch (r.kind) {
      case MoveKind::Add: v += n; break;
      case MoveKind::Log2: v = std::max(v, r.lo) * std::exp2(n); break;
      case MoveKind::AddCell: v += n * std::max(1.0, double(out.params.p[2])) / 400.0; break;
    }
    if (r.index == 3) v -= std::floor(v);  // rotation in units of π, π-periodic
    v = std::clamp(v, r.lo, r.hi);
    out.params.p[size_t(r.index)] = float(v);
  }
  if (rng.u(kMoveStream + 90) < 0.3) out.scale *= std::exp2(rng.normal(kMoveStream + 91) * 0.15 * stepScale);
  if (rng.u(kMoveStream + 92) < 0.25)
    out.params.threshold = float(std::clamp(out.params.threshold + rng.normal(kMoveStream + 93) * 0.03 * stepScale, 0.01, 0.99));
  return out;
}

// The objective on the device: candidates rendered in batches (two in flight) and described.
class Evaluator {
 public:
  Evaluator(vk::Context& ctx, const Database& db, const StructureIndex& index, const PackedImage& working, int ww, int wh,
            int g, pptbf::Window origin, int batch)
      : ctx_(ctx),
        db_(db),
        index_(index),
        g_(g),
        tileSide_(std::max(ww, wh)),
        base_(origin),
        sb_(ctx, db.design(), std::max(ww, wh), batch, {0.5f}, true, 2, pptbf::PptbfPass::Variants::General,
            std::min(int(db.header.imageSize), std::max(ww, wh))) {
    base_.width = ww;
    base_.height = wh;
    const PackedImage one[1] = {working};
    const DescriptorValue d = describeOnDevice(ctx, db.design(), int(db.header.imageSize), one)[0];
    target_ = index.vectorOf(d.bytes.data());
    // The granulometry of windows of the candidates' size (component areas depend on the window).
    areas_ = tiledAreas(working);
  }

  // J of a binary of the working image's size, described and tiled exactly as the exemplar's
  // working image is (the full-size stage: a candidate rendered at the exemplar's resolution over
  // its whole extent, majority-downsampled by g).
  double objectiveOfWorkingImage(const PackedImage& im) const {
    const PackedImage one[1] = {im};
    const DescriptorValue d = describeOnDevice(ctx_, db_.design(), int(db_.header.imageSize), one)[0];
    return objectiveOf(d, tiledAreas(im));
  }

  int evaluations() const { return evaluations_; }
  void setOrigin(double ox, double oy) { base_.ox = ox, base_.oy = oy; }

  void evaluate(std::vector<Candidate>& cs) {
    std::vector<StructureItem> items(cs.size());
    std::vector<bool> valid(cs.size(), true);
    for (size_t i = 0; i < cs.size(); ++i) {
      Candidate& c = cs[i];
      c.params.threshold = std::clamp(c.params.threshold, 0.0f, 1.0f);
      try {
        c.params.validate("candidate");
      } catch (const pptbf::ParamsError&) {
        valid[i] = false;
      }
      if (!(c.scale > 0) || !std::isfinite(c.scale)) valid[i] = false;
      pptbf::Window w = base_;
      w.scale = c.scale * g_;
      items[i] = {valid[i] ? c.params : cs[0].params, w, c.params.threshold};
      if (!valid[i]) items[i].window.scale = 1.0;
    }
    const size_t B = size_t(sb_.maxItems());
    std::vector<size_t> starts;
    for (size_t f = 0; f < items.size(); f += B) starts.push_back(f);
    size_t next = 0;
    for (size_t done = 0; done < starts.size(); ++done) {
      while (next < starts.size() && sb_.pending() < 2) {
        const size_t f = starts[next++];
        sb_.submit(std::span(items.data() + f, std::min(B, items.size() - f)));
      }
      const StructureResult r = sb_.collect();
      const size_t f = starts[done];
      for (size_t i = 0; i < r.descriptors.size(); ++i) {
        Candidate& c = cs[f + i];
        c.objective = valid[f + i] ? objectiveOf(r.descriptors[i], componentAreas(r.binaries[i]))
                                   : std::numeric_limits<double>::infinity();
        c.coverage = r.descriptors[i].coverage();
      }
      evaluations_ += int(r.descriptors.size());
    }
  }

 private:
  // J (estimate.h) of a binary with descriptor d and component-area distribution a.
  double objectiveOf(const DescriptorValue& d, const AreaDistribution& a) const {
    const std::vector<float> v = index_.vectorOf(d.bytes.data());
    double s = 0;
    for (size_t k = 0; k < v.size(); ++k) s += double(v[k] - target_[k]) * double(v[k] - target_[k]);
    return std::sqrt(s) + gw_ * (granulometryDistance(a[0], areas_[0]) + granulometryDistance(a[1], areas_[1]));
  }

  // The component-area distribution of `im`, averaged over tiles of the candidates' window size
  // (component areas depend on the window).
  AreaDistribution tiledAreas(const PackedImage& im) const {
    AreaDistribution out = {};
    const std::vector<Tile> tiles = tilesFor(im.width, im.height, tileSide_);
    for (const Tile& t : tiles) {
      std::vector<uint8_t> px(size_t(t.width) * t.height);
      for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x) px[size_t(y) * t.width + x] = im.at(t.x0 + x, t.y0 + y) ? 1 : 0;
      const AreaDistribution a = componentAreas(packBinary(px, t.width, t.height));
      for (int p = 0; p < 2; ++p)
        for (int b = 0; b < kAreaOctaves; ++b) out[size_t(p)][size_t(b)] += a[size_t(p)][size_t(b)] / double(tiles.size());
    }
    return out;
  }

  vk::Context& ctx_;
  const Database& db_;
  const StructureIndex& index_;
  int g_;
  int tileSide_;
  pptbf::Window base_;
  StructureBatch sb_;
  std::vector<float> target_;
  AreaDistribution areas_ = {};
  const double gw_ = kGranulometryWeight;
  int evaluations_ = 0;
};

structure::Binary toGrid(const PackedImage& im) {
  structure::Binary b(im.width, im.height);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) b(x, y) = im.at(x, y) ? 1 : 0;
  return b;
}

PackedImage fromGrid(const structure::Binary& b) { return packBinary(b.data, b.width, b.height); }

// The origin of evaluation window w (integer world coordinates away from the origin's block).
pptbf::Window windowOrigin(uint64_t seed, int w) {
  pptbf::Window o;
  o.ox = std::floor(uniform01(sampleHash(seed, uint64_t(w), kWindowStream)) * 65536.0) + 4096.0;
  o.oy = std::floor(uniform01(sampleHash(seed, uint64_t(w), kWindowStream + 1)) * 65536.0) + 4096.0;
  return o;
}

// 0/1 per pixel: `field` thresholded over itself at the foreground fraction `fraction` (the
// database's convention).
std::vector<uint8_t> ownThresholdBinary(const std::vector<float>& field, float fraction) {
  const pptbf::ThresholdStats st = pptbf::computeThresholdStats(field, fraction);
  std::vector<uint8_t> out(field.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = pptbf::binaryAt(field[i], st) ? 1 : 0;
  return out;
}

// A candidate at the exemplar's size: rendered on the device at the exemplar's resolution over its
// whole extent — the final render's window (origin 0, 0) and quantized scale —, thresholded over
// that window at the exemplar's coverage (finalStructure calibrates to it), majority-downsampled by
// g as the exemplar is, and scored as the exemplar's working image is described. The general
// shader: the candidates' specialized variants would each JIT-compile for seconds on a CPU device.
class FullSizeScorer {
 public:
  FullSizeScorer(vk::Context& ctx, const Evaluator& ev, const PackedImage& exemplar, int g, float coverage)
      : renderer_(ctx), ev_(ev), exemplar_(exemplar), g_(g), coverage_(coverage) {
    renderer_.useGeneralShader(true);
  }
  // J at the exemplar's size (kept in the candidate: it depends only on its parameters and scale).
  double operator()(Candidate& c) {
    if (c.fullSizeObjective) return *c.fullSizeObjective;
    const auto ts = Clock::now();
    const pptbf::Window w{0.0, 0.0, quantizeEstimateScale(c.scale), exemplar_.width, exemplar_.height};
    const std::vector<uint8_t> px = ownThresholdBinary(renderer_.render(c.params, w, false).value, coverage_);
    c.fullSizeObjective = ev_.objectiveOfWorkingImage(downsampleBinary(packBinary(px, exemplar_.width, exemplar_.height), g_));
    lastMs_ = msSince(ts);
    return *c.fullSizeObjective;
  }
  double lastMs() const { return lastMs_; }

 private:
  pptbf::FieldRenderer renderer_;
  const Evaluator& ev_;
  const PackedImage& exemplar_;
  int g_;
  float coverage_;
  double lastMs_ = 0;
};

// Step 6 (estimate.h): the best kFullSizeFinalists distinct finalists, the best database match and
// the references at the exemplar's size (FullSizeScorer). A candidate's distance becomes the mean of
// that and its kFinalWindows-window mean; the lowest finalist wins.
void scoreAtFullSize(FullSizeScorer& full, const EstimateOptions& o, Clock::time_point t0, EstimateResult& res) {
  auto fullSize = [&](Candidate& c) {
    full(c);
    c.windowsObjective = c.objective;
    c.objective = 0.5 * (*c.windowsObjective + *c.fullSizeObjective);
  };
  auto outOfTime = [&] {
    return o.timeBudget > 0 && (msSince(o.budgetStart.value_or(t0)) + 1.5 * full.lastMs()) / 1000.0 > o.timeBudget;
  };
  std::vector<Candidate> fs = res.finalists;
  std::stable_sort(fs.begin(), fs.end(), [](auto& a, auto& b) { return a.objective < b.objective; });
  std::vector<Candidate> scored;
  for (const Candidate& c : fs) {
    if (int(scored.size()) >= kFullSizeFinalists || !std::isfinite(c.objective)) break;
    const bool seen = std::any_of(scored.begin(), scored.end(), [&](const Candidate& d) {
      return d.params.p == c.params.p && d.params.threshold == c.params.threshold && d.scale == c.scale;
    });
    if (seen) continue;
    if (!scored.empty() && outOfTime()) {
      res.stoppedByTime = true;
      break;
    }
    scored.push_back(c);
    fullSize(scored.back());
  }
  res.fullSizeScored = int(scored.size());
  if (scored.empty()) return;
  res.best = *std::min_element(scored.begin(), scored.end(), [](auto& a, auto& b) { return a.objective < b.objective; });
  // The best match on the same footing (its full-size J is step 3's): it wins if it is still the
  // closest (the final render calibrates its threshold like any candidate's). The references, for the report.
  fullSize(res.bestMatch);
  if (res.bestMatch.objective < res.best.objective) res.best = res.bestMatch;
  if (res.referenceNatural) fullSize(*res.referenceNatural), fullSize(*res.referenceBestScale);
}

}  // namespace

double coverageOf(const PackedImage& im) {
  uint64_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) n += im.at(x, y) ? 1 : 0;
  return double(n) / (double(im.width) * im.height);
}

PackedImage packedFrom(const std::vector<uint8_t>& binary, int width, int height) { return packBinary(binary, width, height); }

PackedImage morphToNearestLevel(const PackedImage& exemplar, const Database& db, int* radius) {
  const double c = coverageOf(exemplar);
  double level = db.header.levelFractions[0];
  for (uint32_t l = 0; l < db.header.levels; ++l)
    if (std::fabs(db.header.levelFractions[l] - c) < std::fabs(level - c)) level = db.header.levelFractions[l];
  // One exact squared EDT serves every radius (structure_make.h's dilateDisk / erodeDisk with a
  // disc of radius r keep the pixels with d² ≤ r², resp. foreground with d² > r², of that EDT).
  const bool grow = c < level;
  const structure::Binary grid = toGrid(exemplar);
  structure::Binary seeds = grid;
  if (!grow)
    for (uint8_t& v : seeds.data) v = v ? 0 : 1;
  const structure::Grid<int64_t> d2 = structure::squaredEdt(seeds);
  auto kept = [&](size_t k, int r) { return grow ? d2.data[k] <= int64_t(r) * r : grid.data[k] && d2.data[k] > int64_t(r) * r; };
  const double n = double(grid.size());
  double bestGap = std::fabs(c - level);
  int bestR = 0;
  for (int r = 1; r <= 32; ++r) {
    size_t count = 0;
    for (size_t k = 0; k < grid.size(); ++k) count += kept(k, r) ? 1 : 0;
    const double cm = double(count) / n;
    const double gap = std::fabs(cm - level);
    if (gap < bestGap) bestGap = gap, bestR = r;
    if (grow ? cm >= level : cm <= level) break;
    if (cm <= 0.0 || cm >= 1.0) break;
  }
  if (radius) *radius = grow ? bestR : -bestR;
  if (bestR == 0) return exemplar;
  structure::Binary out(grid.width, grid.height);
  for (size_t k = 0; k < grid.size(); ++k) out.data[k] = kept(k, bestR) ? 1 : 0;
  return fromGrid(out);
}

EstimateResult estimate(vk::Context& ctx, const Database& db, const StructureIndex& index, const PackedImage& exemplar,
                        const EstimateOptions& o, const EstimateProgress& progress) {
  if (o.k < 1 || o.iterations < 0 || o.chains < 1 || o.proposals < 1 || o.monteCarlo < 0)
    throw std::invalid_argument("estimate: bad options");
  const auto t0 = Clock::now();
  EstimateResult res;
  res.exemplarCoverage = coverageOf(exemplar);
  if (res.exemplarCoverage <= 0.0 || res.exemplarCoverage >= 1.0)
    throw std::invalid_argument("estimate: the structure is all one colour");

  // 1. Query.
  const PackedImage queryImage =
      o.queryCoverage == QueryCoverage::Morph ? morphToNearestLevel(exemplar, db, &res.morphRadius) : exemplar;
  res.queryCoverage = coverageOf(queryImage);
  QueryOptions qo;
  qo.k = o.k;
  res.matches = queryStructure(ctx, db, index, queryImage, qo);
  if (res.matches.empty()) throw std::runtime_error("estimate: the database query returned nothing");
  res.timings.queryMs = msSince(t0);

  // 2. The working resolution g: features (the matches' median cell size, R·f exemplar pixels) about
  // kWorkingFeature pixels across, so that the kWorkingSide² window holds a few dozen of them —
  // but no coarser than leaves the exemplar's short side kMinWorkingSide pixels.
  std::vector<double> cells;
  for (const Match& m : res.matches) cells.push_back(double(m.params.p[2]) * m.factor);
  std::nth_element(cells.begin(), cells.begin() + std::ptrdiff_t(cells.size() / 2), cells.end());
  res.featurePixels = cells[cells.size() / 2];
  int g = 1;
  while (2 * g * kWorkingFeature <= res.featurePixels && std::min(exemplar.width, exemplar.height) / (2 * g) >= kMinWorkingSide) g *= 2;
  res.workingFactor = g;
  const PackedImage working = downsampleBinary(exemplar, g);  // as the query describes it
  res.workingWidth = std::min(working.width, kWorkingSide);
  res.workingHeight = std::min(working.height, kWorkingSide);
  const pptbf::Window origin = windowOrigin(o.seed, 0);
  const int batch = std::max(16, std::min(64, o.chains * o.proposals));
  Evaluator ev(ctx, db, index, working, res.workingWidth, res.workingHeight, g, origin, batch);

  // 3. Monte Carlo around the matches: as they are, at the exemplar's coverage at three scales, and perturbed.
  const auto t1 = Clock::now();
  const float cE = float(res.exemplarCoverage);
  std::vector<Candidate> asIs, pool;
  std::vector<int> lineage;
  for (size_t m = 0; m < res.matches.size(); ++m) {
    const Match& mt = res.matches[m];
    Candidate c{mt.params, mt.scale, 0, 0};
    asIs.push_back(c);
    c.params.threshold = cE;
    for (double f : {1.0, std::sqrt(0.5), std::sqrt(2.0)}) {
      Candidate s = c;
      s.scale = c.scale * f;
      pool.push_back(s);
      lineage.push_back(int(m));
    }
    for (int j = 0; j < o.monteCarlo; ++j) {
      pool.push_back(propose(c, 1.5, Rng{o.seed, (uint64_t(1) << 48) | (uint64_t(m) << 16) | uint64_t(j)}));
      lineage.push_back(int(m));
    }
  }
  ev.evaluate(asIs);
  ev.evaluate(pool);
  // The query's candidates at the exemplar's size: each record as it is, rendered over the
  // exemplar's whole extent at its resolution; the best database match is the record with the
  // lowest mean of that J and its working window's.
  FullSizeScorer full(ctx, ev, exemplar, g, float(res.exemplarCoverage));
  {
    const auto ts = Clock::now();
    res.matchFullSize.clear();
    res.matchWorking.clear();
    for (Candidate& c : asIs) res.matchFullSize.push_back(full(c)), res.matchWorking.push_back(c.objective);
    res.timings.matchesFullSizeMs = msSince(ts);
  }
  // The integer switches the refinement keeps: for the best kSweepRecords records, every other
  // tiling (the scale corrected by the sampler's cell factors, so features keep their size) and
  // every other window shape the mixture allows.
  {
    std::vector<size_t> byJ(pool.size());
    for (size_t i = 0; i < byJ.size(); ++i) byJ[i] = i;
    std::stable_sort(byJ.begin(), byJ.end(), [&](size_t a, size_t b) { return pool[a].objective < pool[b].objective; });
    std::vector<int> seen;
    std::vector<Candidate> sweep;
    std::vector<int> sweepLineage;
    for (size_t i : byJ) {
      if (int(seen.size()) >= kSweepRecords) break;
      if (std::find(seen.begin(), seen.end(), lineage[i]) != seen.end() || !std::isfinite(pool[i].objective)) continue;
      seen.push_back(lineage[i]);
      const Candidate& c = pool[i];
      for (int t = 0; t < kTilings; ++t) {
        if (t == c.params.tilingType()) continue;
        Candidate s = c;
        s.params.p[0] = float(t);
        s.scale = c.scale * tilingResolutionFactor(c.params.tilingType()) / tilingResolutionFactor(t);
        sweep.push_back(s);
        sweepLineage.push_back(lineage[i]);
      }
      for (int w : allowedShapes(c.params.featureMixture())) {
        if (w == c.params.windowShape()) continue;
        Candidate s = c;
        s.params.p[8] = float(w);
        sweep.push_back(s);
        sweepLineage.push_back(lineage[i]);
      }
    }
    ev.evaluate(sweep);
    pool.insert(pool.end(), sweep.begin(), sweep.end());
    lineage.insert(lineage.end(), sweepLineage.begin(), sweepLineage.end());
  }
  res.bestMatch = *std::min_element(asIs.begin(), asIs.end(), [](auto& a, auto& b) {
    return a.objective + *a.fullSizeObjective < b.objective + *b.fullSizeObjective;
  });
  std::vector<size_t> order(pool.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return pool[a].objective < pool[b].objective; });
  // Chains start from the best candidates of distinct matches (then any).
  std::vector<Candidate> chain;
  std::vector<bool> usedMatch(res.matches.size(), false), usedCand(pool.size(), false);
  for (size_t i : order)
    if (int(chain.size()) < o.chains && !usedMatch[size_t(lineage[i])] && std::isfinite(pool[i].objective)) {
      chain.push_back(pool[i]);
      usedMatch[size_t(lineage[i])] = usedCand[i] = true;
    }
  for (size_t i : order)
    if (int(chain.size()) < o.chains && !usedCand[i] && std::isfinite(pool[i].objective)) chain.push_back(pool[i]), usedCand[i] = true;
  if (chain.empty()) throw std::runtime_error("estimate: no candidate could be evaluated");
  res.best = chain[0];
  if (res.bestMatch.objective < res.best.objective) res.best = res.bestMatch;
  res.history.push_back(res.best.objective);
  res.timings.monteCarloMs = msSince(t1);

  // Given parameters (the authors' fit, for comparisons): at their natural scale (the exemplar's
  // width spans 400 world units) and with only the scale free (a grid of 2^(i/8), then 2^(i/32)).
  if (o.reference) {
    Candidate nat{*o.reference, o.referenceScale > 0 ? o.referenceScale : 400.0 / exemplar.width, 0, 0};
    std::vector<Candidate> grid;
    for (int i = -24; i <= 24; ++i) grid.push_back(nat), grid.back().scale = nat.scale * std::exp2(i / 8.0);
    ev.evaluate(grid);
    const Candidate coarse = *std::min_element(grid.begin(), grid.end(), [](auto& a, auto& b) { return a.objective < b.objective; });
    std::vector<Candidate> fine;
    for (int i = -4; i <= 4; ++i) fine.push_back(coarse), fine.back().scale = coarse.scale * std::exp2(i / 32.0);
    fine.push_back(nat);
    ev.evaluate(fine);
    res.referenceNatural = fine.back();
    fine.pop_back();
    res.referenceBestScale = *std::min_element(fine.begin(), fine.end(), [](auto& a, auto& b) { return a.objective < b.objective; });
  }

  // 4. Metropolis refinement.
  const auto t2 = Clock::now();
  const int N = o.iterations;
  const double j0 = std::max(res.best.objective, 1e-3);
  std::vector<Candidate> chainBest = chain;
  double lastStepMs = 0;
  for (int k = 0; k < N; ++k) {
    if (o.timeBudget > 0 && (msSince(o.budgetStart.value_or(t0)) + 1.5 * lastStepMs) / 1000.0 > o.timeBudget) {
      res.stoppedByTime = true;
      break;
    }
    const auto ts = Clock::now();
    const double frac = N > 1 ? double(k) / double(N - 1) : 1.0;
    const double stepScale = std::pow(0.15, frac);
    const double T = 0.05 * j0 * std::pow(0.1, frac);
    std::vector<Candidate> props;
    for (size_t c = 0; c < chain.size(); ++c)
      for (int p = 0; p < o.proposals; ++p)
        props.push_back(propose(chain[c], stepScale, Rng{o.seed, (uint64_t(2) << 48) | (uint64_t(c) << 40) | (uint64_t(k) << 16) | uint64_t(p)}));
    {
      // Each step in the next of the kFinalWindows windows, the chains' states scored there too:
      // the search cannot fit one window's accidents.
      const pptbf::Window w = windowOrigin(o.seed, k % kFinalWindows);
      ev.setOrigin(w.ox, w.oy);
      for (const Candidate& c : chain) props.push_back(c);
    }
    ev.evaluate(props);
    for (size_t c = 0; c < chain.size(); ++c) chain[c].objective = props[chain.size() * size_t(o.proposals) + c].objective;
    for (size_t c = 0; c < chain.size(); ++c) {
      const auto first = props.begin() + std::ptrdiff_t(c) * o.proposals;
      const Candidate& y = *std::min_element(first, first + o.proposals, [](auto& a, auto& b) { return a.objective < b.objective; });
      const double dJ = y.objective - chain[c].objective;
      const double u = uniform01(sampleHash(o.seed, (uint64_t(3) << 48) | (uint64_t(c) << 40) | uint64_t(k), kAcceptStream));
      if (dJ <= 0 || (std::isfinite(dJ) && u < std::exp(-dJ / T))) chain[c] = y;
      if (y.objective < res.best.objective) res.best = y;
      if (y.objective < chainBest[c].objective) chainBest[c] = y;
    }
    res.history.push_back(res.best.objective);
    res.steps = k + 1;
    lastStepMs = msSince(ts);
    if (progress) progress(k + 1, N, res.best.objective);
  }
  // 5. The final choice, on more of the plane: the best of each chain, the overall best and the
  // chains' states, scored in all kFinalWindows windows; the lowest mean wins. A candidate that
  // fits one window by chance does not survive this.
  {
    ev.setOrigin(origin.ox, origin.oy);
    std::vector<Candidate> finalists = chainBest;
    finalists.push_back(res.best);
    finalists.insert(finalists.end(), chain.begin(), chain.end());
    ev.evaluate(finalists);
    std::vector<double> sum(finalists.size(), 0.0);
    for (size_t i = 0; i < finalists.size(); ++i) sum[i] = finalists[i].objective;
    auto scoreElsewhere = [&](std::vector<Candidate>& cs, std::vector<double>& acc) {
      for (int w = 1; w < kFinalWindows; ++w) {
        const pptbf::Window ow = windowOrigin(o.seed, w);
        ev.setOrigin(ow.ox, ow.oy);
        std::vector<Candidate> copy = cs;
        ev.evaluate(copy);
        for (size_t i = 0; i < cs.size(); ++i) acc[i] += copy[i].objective;
      }
      ev.setOrigin(origin.ox, origin.oy);
      for (size_t i = 0; i < cs.size(); ++i) cs[i].objective = acc[i] / kFinalWindows;
    };
    scoreElsewhere(finalists, sum);
    res.best = *std::min_element(finalists.begin(), finalists.end(), [](auto& a, auto& b) { return a.objective < b.objective; });
    res.finalists = finalists;
    std::vector<Candidate> others = {res.bestMatch};
    if (res.referenceNatural) others.push_back(*res.referenceNatural), others.push_back(*res.referenceBestScale);
    std::vector<double> acc(others.size());
    for (size_t i = 0; i < others.size(); ++i) acc[i] = others[i].objective;
    scoreElsewhere(others, acc);
    res.bestMatch = others[0];
    if (res.referenceNatural) res.referenceNatural = others[1], res.referenceBestScale = others[2];
  }
  res.timings.refineMs = msSince(t2);

  // 6. The finalists at the exemplar's size.
  const auto t3 = Clock::now();
  scoreAtFullSize(full, o, t0, res);
  res.timings.fullSizeMs = msSince(t3);
  res.evaluations = ev.evaluations();
  res.timings.totalMs = msSince(t0);
  return res;
}

double quantizeEstimateScale(double s) { return std::max(1.0, std::round(s * 512.0)) / 512.0; }

namespace {

double binaryCoverage(const std::vector<float>& field, const pptbf::ThresholdStats& st) {
  uint64_t n = 0;
  for (float v : field) n += pptbf::binaryAt(v, st) ? 1 : 0;
  return double(n) / double(field.size());
}

}  // namespace

FinalStructure finalStructure(vk::Context& ctx, const Candidate& c, int width, int height, double target) {
  FinalStructure f;
  f.params = c.params;
  f.scale = quantizeEstimateScale(c.scale);
  f.window = pptbf::Window{0.0, 0.0, f.scale, width, height};
  pptbf::FieldRenderer renderer(ctx);
  const pptbf::FieldImage img = renderer.render(c.params, f.window, false);
  const pptbf::FieldImage stats = renderer.render(c.params, structure::referenceStatisticsWindow(), false);
  // Coverage grows with the foreground fraction: bisection, keeping the nearest value seen.
  double lo = 0.0, hi = 1.0, bestT = c.params.threshold, bestGap = 2.0;
  target = std::min(target, 1.0);
  auto tryT = [&](double t) {
    const float tf = float(t);
    const double cov = binaryCoverage(img.value, pptbf::computeThresholdStats(stats.value, tf));
    const double gap = std::fabs(cov - target);
    if (gap < bestGap || (gap == bestGap && tf == c.params.threshold)) bestGap = gap, bestT = tf;
    return cov;
  };
  tryT(c.params.threshold);
  for (int it = 0; it < 32 && bestGap > 1e-4 && target >= 0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (tryT(mid) < target) lo = mid;
    else hi = mid;
  }
  f.params.threshold = float(bestT);
  const pptbf::ThresholdStats st = pptbf::computeThresholdStats(stats.value, f.params.threshold);
  f.binary.resize(img.value.size());
  uint64_t n = 0;
  for (size_t i = 0; i < img.value.size(); ++i) n += f.binary[i] = pptbf::binaryAt(img.value[i], st) ? 1 : 0;
  f.coverage = double(n) / double(f.binary.size());
  return f;
}

std::vector<uint8_t> renderOwnThreshold(vk::Context& ctx, const pptbf::Params& params, double scale, int width, int height) {
  pptbf::FieldRenderer renderer(ctx);
  return ownThresholdBinary(renderer.render(params, pptbf::Window{0.0, 0.0, scale, width, height}, false).value, params.threshold);
}

}  // namespace spt::estimator
