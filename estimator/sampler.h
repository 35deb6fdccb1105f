#pragma once
// The structure database's sampler: a deterministic map (seed, sample index) → a full PPTBF
// parameter set and the database window it is rendered in (docs/estimator.md, "Sampler").
//
// Every random choice is a function of a hash of (seed, index, stream[, attempt]) — never of
// call order — so any shard, any resume and any machine draws the same sample for an index.
// Values are quantized to multiples of 2^-12 (exact in f32 and in the %.9g text), and the only
// libm call is exp2 (log-uniform draws), whose results are rounded to that grid.
//
// Categories are stratified: each block of kStrataBlock consecutive indices holds every
// (mixture 0..5, tiling 0..17, shape slot 0..11) triple once, in a hashed order, so every
// tiling, mixture and (allowed) window shape has its exact share in every block.
// Samples that fall near a published file (nearPublished) are drawn again with the next attempt.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"

namespace spt::estimator {

// Bumped whenever sampleAt's output changes for any index: a database records the version it
// was built with, and one of another version is refused (its parameters would not match).
inline constexpr uint32_t kSamplerVersion = 1;
inline constexpr uint64_t kDefaultSeed = 1;

// The database window: kImageSize² pixels at one world unit per pixel (the resolution parameter
// is then the cell size in pixels), at an origin drawn per sample.
inline constexpr int kImageSize = 96;
inline constexpr int kLevelCount = 3;
inline constexpr float kLevels[kLevelCount] = {0.2f, 0.5f, 0.8f};  // foreground fractions

inline constexpr int kTilings = 18, kShapes = 4, kMixtures = 6;
inline constexpr int kShapeSlots = 12;  // lcm(3, 4): shapes cycle within a stratum block
inline constexpr int kStrataBlock = kMixtures * kTilings * kShapeSlots;  // 1296

struct Sample {
  uint64_t index = 0;
  pptbf::Params params;    // threshold = 0.5 (the database applies kLevels)
  pptbf::Window window;    // kImageSize², scale 1, origin from the hash
  int attempts = 1;        // draws made (> 1: earlier draws were near a published file)
};

// The sample for `index` (deterministic; valid parameters, checked by Params::validate).
Sample sampleAt(uint64_t seed, uint64_t index);

// The same parameters in another window of the plane: kImageSize² (or `size`²) at scale 1 with
// an origin drawn from (seed, index, `stream`) — the held-out queries of `spt db eval`.
pptbf::Window windowAt(uint64_t seed, uint64_t index, uint32_t stream, int size = kImageSize);

// Window shapes a mixture can have: shape 0 normalizes by the window sum, which makes the
// constant features of mixtures 0 and 5 a constant field, so those get shapes 1..3.
std::vector<int> allowedShapes(int mixture);

// The published file `params` is near, or nullopt. Near = same tiling and mixture class (0 and
// 5 are one class: both are a constant feature), same window shape where it matters, and every
// parameter the structure depends on within 10 % of its range (resolution excluded: the scale
// is free at estimation; turbulence amplitude compared relative to the cell size; rotation
// modulo π; aspect ratios below 1 turned into their inverse with a quarter turn).
std::optional<std::string> nearPublished(const pptbf::Params& params);
// The largest normalized difference over the compared parameters between `params` and the
// nearest published file of its class (1 when no file shares its class): near ⇔ < 0.1.
double publishedDistance(const pptbf::Params& params, std::string* nearestName = nullptr);
inline constexpr double kPublishedMargin = 0.1;

// The sampler's cell size factor of a tiling (sub-divided tessellations have smaller features for
// the same resolution): the estimator keeps the feature size when it changes a record's tiling.
double tilingResolutionFactor(int tiling);

// Hash helpers (exposed for tests): a 64-bit mix of the inputs, and a uniform double in [0, 1)
// on the 2^-24 grid.
uint64_t sampleHash(uint64_t seed, uint64_t index, uint32_t stream, uint32_t attempt = 0);
double uniform01(uint64_t hash);

}  // namespace spt::estimator
