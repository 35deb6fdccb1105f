#pragma once
// By-example estimation (paper §4; docs/estimator.md §9): the PPTBF parameters, scale and
// threshold of a binary structure.
//   1. Query: the exemplar, brought to the database's nearest foreground fraction by
//      morphological erosion or dilation (or at its own coverage), is described and the FLANN
//      index gives the top K records (each at a downsampling factor f: scale 1/f world units per
//      exemplar pixel).
//   2. Working resolution g: the matches' median cell size about kWorkingFeature pixels.
//   3. Monte Carlo: each record at the exemplar's coverage at three scales, and perturbed; each
//      record as it is also rendered at the exemplar's size (FullSizeScorer), which picks the
//      best database match.
//   4. Metropolis refinement: `chains` chains from the best distinct starting points; each step
//      proposes `proposals` moves per chain (one device batch for all) in the next of
//      kFinalWindows windows of the plane; a chain moves to its best proposal with the Metropolis
//      rule at an annealed temperature; the step sizes shrink.
//   5. Final choice: the chains' best and current states scored in all kFinalWindows windows.
//   6. Full size: the best kFullSizeFinalists of them rendered at the exemplar's size and
//      resolution (the final render's window), majority-downsampled by g as the exemplar is and
//      scored over its whole extent; distance = the mean of that and the step-5 mean.
// The objective J: the L2 distance, in the index space of the database's descriptor (coverage × 4
// included), between the exemplar (majority-downsampled by g) and the candidate's binary
// (rendered on the device at scale·g world units per pixel in a window of at most kWorkingSide²,
// thresholded at its own foreground fraction), plus kGranulometryWeight × the earth mover's
// distances of their component-area distributions (both phases; structure_distance.h). Every
// random choice is a hash of (seed, stage, chain, step, proposal, parameter): a fixed seed and
// iteration count give the same estimate on any run.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "estimator/database.h"
#include "estimator/descriptor.h"
#include "estimator/index.h"
#include "estimator/query.h"

namespace spt::vk {
class Context;
}

namespace spt::estimator {

inline constexpr int kWorkingSide = 96;    // the candidates' render window, at most (pixels)
inline constexpr int kMinWorkingSide = 96;  // the exemplar's short side at the working factor, at least
inline constexpr double kWorkingFeature = 16;  // feature size at the working resolution (pixels), about
inline constexpr int kSweepRecords = 3;        // records whose tiling and window shape are swept
inline constexpr double kGranulometryWeight = 1.0;  // J = descriptor distance + this · (G_bg + G_fg)
inline constexpr int kFinalWindows = 4;     // windows the finalists (and the reported distances) are scored in
inline constexpr int kFullSizeFinalists = 6;  // finalists rendered at the exemplar's size (step 6)
inline constexpr int kMinExemplarSide = 32;
inline constexpr int kMaxExemplarSide = 4096;

enum class QueryCoverage { Morph, Own };

struct EstimateOptions {
  int k = 16;
  int iterations = 40;        // Metropolis steps
  double timeBudget = 0;      // seconds for the whole estimate (0 = none); checked between steps
  // Where the budget counts from (default: the call of estimate()); the CLI gives its own start,
  // so that loading the database counts too.
  std::optional<std::chrono::steady_clock::time_point> budgetStart;
  uint64_t seed = 1;
  int chains = 4, proposals = 6;
  int monteCarlo = 3;         // random perturbations per database match
  QueryCoverage queryCoverage = QueryCoverage::Morph;
  // Parameters to score beside the search (not used by it): EstimateResult::reference*.
  std::optional<pptbf::Params> reference;
  double referenceScale = 0;  // its "natural" scale, world units per exemplar pixel (0: 400 / exemplar width)
};

// A PPTBF parameter set (threshold = foreground fraction) at a scale in world units per exemplar pixel.
struct Candidate {
  pptbf::Params params;
  double scale = 1.0;
  double objective = 0;  // J (lower is better); after step 6, the mean of the two below
  double coverage = 0;   // of its working binary
  // Step 6 (when it scored this candidate): J at the exemplar's size, and the step-5 windows' mean J.
  std::optional<double> fullSizeObjective, windowsObjective;
};

struct EstimateTimings {
  double queryMs = 0, monteCarloMs = 0, refineMs = 0, fullSizeMs = 0, totalMs = 0;
  double matchesFullSizeMs = 0;  // step 3's records at the exemplar's size (inside monteCarloMs)
};

struct EstimateResult {
  double exemplarCoverage = 0;
  double queryCoverage = 0;      // of the image described for the query (after erosion/dilation)
  int morphRadius = 0;           // > 0 dilation, < 0 erosion (pixels), 0 none
  int workingFactor = 1;         // g
  double featurePixels = 0;      // the matches' median cell size, exemplar pixels
  int workingWidth = 0, workingHeight = 0;
  std::vector<Match> matches;    // top K of the database
  // Each match as it is (step 3): J at the exemplar's size, and J in the working window.
  std::vector<double> matchFullSize, matchWorking;
  // The best database match as it is (its level's threshold, scale 1/f): the lowest mean of its J
  // at the exemplar's size and in the working window.
  Candidate bestMatch;
  Candidate best;                // refined
  // EstimateOptions::reference at its natural scale (400 / exemplar width) and at the best scale.
  std::optional<Candidate> referenceNatural, referenceBestScale;
  std::vector<double> history;   // best J after the Monte Carlo stage and after each step
  std::vector<Candidate> finalists;  // step 5's, with their kFinalWindows-window mean J
  int fullSizeScored = 0;             // finalists scored at the exemplar's size (step 6)
  int evaluations = 0, steps = 0;
  bool stoppedByTime = false;
  EstimateTimings timings;
};

// Progress: (steps done, steps total, best J so far).
using EstimateProgress = std::function<void(int, int, double)>;

EstimateResult estimate(vk::Context& ctx, const Database& db, const StructureIndex& index, const PackedImage& exemplar,
                        const EstimateOptions& options, const EstimateProgress& progress = {});

// The exemplar at the database level nearest its coverage, by erosion (radius < 0) or dilation
// with a disc: the radius whose coverage is nearest that level.
PackedImage morphToNearestLevel(const PackedImage& exemplar, const Database& db, int* radius = nullptr);

double coverageOf(const PackedImage& image);

// ---- the final render (what `spt render --params P --size WxH --scale S` gives) ----------------

// Scales are multiples of 1/512 (as `spt synth` rounds them), at least 1/512.
double quantizeEstimateScale(double scale);

struct FinalStructure {
  pptbf::Params params;   // threshold calibrated on the reference statistics window
  double scale = 1;       // world units per exemplar pixel (quantized)
  pptbf::Window window;   // origin 0, 0; the exemplar's size
  std::vector<uint8_t> binary;  // 0/1, index i + j·W, j = 0 the bottom row
  double coverage = 0;
};

// Renders `c` at the exemplar's size (origin 0, 0, scale quantized) and chooses the threshold whose
// binary — thresholded with the statistics of the reference window (origin 0, 400×400, scale 1,
// as `spt render` and `spt synth` do) — has the coverage nearest `targetCoverage`; with a negative
// target the candidate's threshold is kept.
FinalStructure finalStructure(vk::Context& ctx, const Candidate& c, int width, int height, double targetCoverage);

// A binary render of `params` at `scale` world units per pixel, thresholded over its own window
// (the database's convention), for pictures.
std::vector<uint8_t> renderOwnThreshold(vk::Context& ctx, const pptbf::Params& params, double scale, int width, int height);

PackedImage packedFrom(const std::vector<uint8_t>& binary, int width, int height);

}  // namespace spt::estimator
