#include "estimator/sampler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "engine/io/presets.h"

namespace spt::estimator {
namespace {

// One hash stream per random choice (never reorder: the numbers are part of kSamplerVersion).
enum Stream : uint32_t {
  kPermA = 1, kPermC, kOriginX, kOriginY,
  kJitter = 10, kResolution, kRotationOn, kRotation, kAspectOn, kAspect,
  kTurbOn, kTurbAmp, kTurbGain, kTurbFreq,
  kArity = 30, kLarpOn, kLarp, kWnormOn, kWnorm, kSmooth, kBlendPick, kBlend, kSigw,
  kFnormOn = 50, kFnorm, kCorrelOn, kCorrel, kAnisoOn, kAniso, kJmin, kJspan, kSigcos, kSigcosvarOn,
  kSigcosvar, kFreqOn, kFreq, kPhasePick, kPhase, kThickOn, kThick, kCurvOn, kCurv, kOrientOn, kOrient,
};

uint64_t mix64(uint64_t z) {  // splitmix64's finalizer
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Multiples of 2^-12: exact in f32 for the ranges used, and printed exactly by %.9g.
float q12(double x) { return float(std::round(x * 4096.0) / 4096.0); }

struct Draw {
  uint64_t seed, index;
  uint32_t attempt;
  double u(uint32_t stream) const { return uniform01(sampleHash(seed, index, stream, attempt)); }
  bool chance(uint32_t stream, double p) const { return u(stream) < p; }
  double range(uint32_t stream, double lo, double hi) const { return lo + (hi - lo) * u(stream); }
  // lo · 2^(u·octaves): log-uniform over `octaves` doublings.
  double octaves(uint32_t stream, double lo, double octaves) const { return lo * std::exp2(u(stream) * octaves); }
  int integer(uint32_t stream, int lo, int hi) const {  // uniform in lo..hi
    return lo + std::min(int(u(stream) * double(hi - lo + 1)), hi - lo);
  }
};

// Cell size factor per tiling: sub-divided tessellations have smaller features for the same
// resolution (REF's own sampler doubled the resolution for tiling 2 and ids ≥ 10, spec §8.3).
double resolutionFactor(int tiling) {
  if (tiling >= 10) return 3.0;
  if (tiling == 2) return 2.0;
  if (tiling == 1 || tiling == 3 || tiling == 7 || tiling == 9) return 1.5;
  return 1.0;
}

struct Category {
  int tiling, shape, mixture;
};

// Stratified categories: block b = index / kStrataBlock holds every (mixture, tiling, shape
// slot) once, permuted by an affine map with hashed coefficients (a coprime to the block size).
Category categoryAt(uint64_t seed, uint64_t index) {
  const uint64_t block = index / kStrataBlock, r = index % kStrataBlock;
  uint64_t a = 1 + 2 * (sampleHash(seed, block, kPermA) % (kStrataBlock / 2));  // odd
  if (a % 3 == 0) a = (a + 2) % kStrataBlock;                                    // and not a multiple of 3
  const uint64_t c = sampleHash(seed, block, kPermC) % kStrataBlock;
  const uint64_t q = (a * r + c) % kStrataBlock;
  Category cat;
  cat.mixture = int(q % kMixtures);
  cat.tiling = int((q / kMixtures) % kTilings);
  const int slot = int(q / (kMixtures * kTilings));  // 0..11
  const std::vector<int> shapes = allowedShapes(cat.mixture);
  cat.shape = shapes[size_t(slot) % shapes.size()];
  return cat;
}

pptbf::Params drawParams(const Category& cat, const Draw& d) {
  pptbf::Params P;
  P.threshold = 0.5f;
  auto& p = P.p;
  p[0] = float(cat.tiling);
  p[1] = q12(d.u(kJitter));
  const double uR = d.u(kResolution);
  const int R = int(std::lround(6.0 * resolutionFactor(cat.tiling) * std::exp2(uR * 3.0)));  // 6..48 px × factor
  p[2] = float(R);
  p[3] = d.chance(kRotationOn, 0.25) ? 0.0f : q12(d.u(kRotation));  // units of π; [0, 1) suffices (π-symmetric)
  // X stretch 1..4, at most 96 px / (6·2^(3·uR)) = 2^(4 − 3·uR): a stretched cell stays within a window.
  p[4] = d.chance(kAspectOn, 0.4) ? 1.0f : q12(d.octaves(kAspect, 1.0, std::min(2.0, 4.0 - 3.0 * uR)));
  if (d.chance(kTurbOn, 0.35)) {  // no Brownian distortion
    p[5] = 0.0f, p[6] = 0.0f, p[7] = 1.0f;
  } else {
    // Amplitude relative to the cell (the displacement is A0·400 world units, spec §2):
    // 1/32 .. 1/2 of a cell, at Ft/2 .. noise cycles per cell.
    const double rel = d.octaves(kTurbAmp, 1.0 / 32.0, 4.0);
    p[5] = std::max(q12(rel * R / 400.0), 1.0f / 4096.0f);
    p[6] = q12(d.range(kTurbGain, 0.0, 0.8));
    p[7] = q12(d.octaves(kTurbFreq, 0.25, 4.0));
  }
  p[8] = float(cat.shape);
  p[9] = float(d.integer(kArity, 2, 10));  // 2^arity polygon vertices (rounded anyway)
  p[10] = d.chance(kLarpOn, 0.35) ? 0.0f : q12(d.u(kLarp));
  p[11] = d.chance(kWnormOn, 0.5) ? 2.0f : q12(d.range(kWnorm, 1.0, 3.0));
  p[12] = q12(d.range(kSmooth, 0.0, 2.0));
  {
    const double pick = d.u(kBlendPick);
    p[13] = pick < 0.3 ? 1.0f : pick < 0.5 ? 0.0f : q12(d.u(kBlend));
  }
  p[14] = q12(d.octaves(kSigw, 1.0 / 16.0, 6.0));  // 1/16 .. 4
  p[15] = float(cat.mixture);
  const bool kernels = cat.mixture >= 1 && cat.mixture <= 4;
  if (!kernels) {
    // Constant feature (mixture 0; 5 = 0 scaled by cos²φ0): the feature parameters change nothing;
    // REF's window-only sweep values (spec §8.3), phase 0 (φ0 = π/2 would zero mixture 5).
    const float fixed[12] = {2.0f, 0.0f, 0.0f, 1.0f, 1.0f, 4.0f, 0.2f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f};
    for (int i = 0; i < 12; ++i) p[16 + i] = fixed[i];
    return P;
  }
  p[16] = d.chance(kFnormOn, 0.5) ? 2.0f : q12(d.range(kFnorm, 1.0, 3.0));
  p[17] = d.chance(kCorrelOn, 0.4) ? 0.0f : q12(d.u(kCorrel));
  p[18] = d.chance(kAnisoOn, 0.4) ? 0.0f : q12(d.range(kAniso, 0.0, 5.0));
  const int jmin = d.integer(kJmin, 1, 10);
  p[19] = float(jmin);
  p[20] = float(std::min(jmin + d.integer(kJspan, 0, 3), 12));
  if (cat.mixture == 3)  // bombing: σ grows with the anisotropy (REF's sweep: 1 at η 0, 3..9 at 2.5, 10 at 5)
    p[21] = q12(std::min(10.0, d.range(kSigcos, 0.7, 1.3) * std::exp2(0.65 * double(p[18]))));
  else if (cat.mixture == 4)
    p[21] = q12(d.octaves(kSigcos, 0.25, 3.0));  // 0.25 .. 2
  else
    p[21] = q12(d.octaves(kSigcos, 0.5, 3.5));   // 0.5 .. 5.7
  p[22] = d.chance(kSigcosvarOn, 0.4) ? 0.0f : q12(d.u(kSigcosvar));
  p[23] = d.chance(kFreqOn, 0.4) ? 0.0f : float(std::lround(std::exp2(d.u(kFreq) * 4.0)));  // 1..16
  {
    const double pick = d.u(kPhasePick);
    p[24] = pick < 0.6 ? 0.0f : pick < 0.8 ? 1.0f : q12(d.u(kPhase));
  }
  p[25] = d.chance(kThickOn, 0.4) ? 1.0f : q12(d.range(kThick, 0.02, 1.0));
  p[26] = d.chance(kCurvOn, 0.4) ? 0.0f : q12(d.u(kCurv));
  p[27] = d.chance(kOrientOn, 0.4) ? 0.0f : q12(d.range(kOrient, 0.0, 0.5));
  return P;
}

// ---- published files, canonicalized for nearPublished ----
struct Canon {
  int tiling, mixtureClass, shapeClass;
  std::vector<double> v;  // normalized: compared by max |Δ|
  std::vector<bool> circular;
};

int mixtureClass(int m) { return m == 5 ? 0 : m; }

Canon canonical(const pptbf::Params& P) {
  const auto& p = P.p;
  Canon c;
  c.tiling = P.tilingType();
  const int m = P.featureMixture();
  c.mixtureClass = mixtureClass(m);
  const bool selecting = m == 3 || m == 4;  // no window (only the footprint, shape 0 or not)
  c.shapeClass = selecting ? (P.windowShape() == 0 ? 0 : 1) : P.windowShape();
  double rot = p[3], aspect = p[4];
  if (aspect < 1.0) aspect = 1.0 / aspect, rot += 0.5;
  rot -= std::floor(rot);
  auto add = [&](double value, double range, bool circ = false) {
    c.v.push_back(value / range);
    c.circular.push_back(circ);
  };
  add(p[1], 1.0);
  add(rot, 1.0, true);
  add(std::log2(aspect), std::log2(10.0));
  add(double(p[5]) * 400.0 / std::max(1.0, double(p[2])), 0.5);  // relative amplitude
  add(p[5] == 0.0f ? 0.0 : double(p[6]), 1.0);
  add(p[5] == 0.0f ? 0.0 : double(p[7]), 4.0);
  if (!selecting) {
    add(std::floor(double(p[9]) + 0.5), 8.0);
    add(p[10], 1.0), add(p[11], 2.0), add(p[12], 2.0), add(p[13], 1.0);
    add(std::log2(std::max(double(p[14]), 0.01)), std::log2(400.0));
  }
  if (c.mixtureClass != 0) {
    add(p[16], 2.0), add(p[17], 1.0), add(p[18], 5.0), add(p[19], 12.0), add(p[20], 12.0);
    add(p[21], 10.0), add(p[22], 1.0), add(p[23], 16.0), add(p[24], 1.0), add(p[25], 1.0);
    add(p[26], 1.0), add(p[27], 0.5);
  }
  return c;
}

const std::vector<std::pair<std::string, Canon>>& publishedCanon() {
  static std::once_flag once;
  static std::vector<std::pair<std::string, Canon>> all;
  std::call_once(once, [] {
    for (const io::PresetEntry& e : io::presets()) all.emplace_back(e.name, canonical(pptbf::parseParams(e.text, e.name)));
  });
  return all;
}

}  // namespace

double tilingResolutionFactor(int tiling) { return resolutionFactor(tiling); }

uint64_t sampleHash(uint64_t seed, uint64_t index, uint32_t stream, uint32_t attempt) {
  uint64_t h = mix64(seed ^ 0x5b1e5a3d9c2f7e11ull);
  h = mix64(h ^ (index * 0x9e3779b97f4a7c15ull));
  h = mix64(h ^ (uint64_t(stream) << 32 | attempt));
  return h;
}

double uniform01(uint64_t hash) { return double(hash >> 40) * (1.0 / 16777216.0); }

std::vector<int> allowedShapes(int mixture) {
  if (mixture == 0 || mixture == 5) return {1, 2, 3};
  return {0, 1, 2, 3};
}

double publishedDistance(const pptbf::Params& params, std::string* nearestName) {
  const Canon c = canonical(params);
  double best = 1.0;
  for (const auto& [name, f] : publishedCanon()) {
    if (f.tiling != c.tiling || f.mixtureClass != c.mixtureClass || f.shapeClass != c.shapeClass) continue;
    double worst = 0.0;
    for (size_t i = 0; i < c.v.size() && worst < best; ++i) {
      double dv = std::fabs(c.v[i] - f.v[i]);
      if (c.circular[i]) dv = std::min(dv, 1.0 - dv);
      worst = std::max(worst, dv);
    }
    if (worst < best) {
      best = worst;
      if (nearestName) *nearestName = name;
    }
  }
  return best;
}

std::optional<std::string> nearPublished(const pptbf::Params& params) {
  std::string name;
  if (publishedDistance(params, &name) < kPublishedMargin) return name;
  return std::nullopt;
}

pptbf::Window windowAt(uint64_t seed, uint64_t index, uint32_t stream, int size) {
  // Integer origins in [0, 2^20) world units: far apart per sample, every pixel exact in f32.
  const double ox = std::floor(uniform01(sampleHash(seed, index, kOriginX, stream)) * 1048576.0);
  const double oy = std::floor(uniform01(sampleHash(seed, index, kOriginY, stream)) * 1048576.0);
  return pptbf::Window{ox, oy, 1.0, size, size};
}

Sample sampleAt(uint64_t seed, uint64_t index) {
  Sample s;
  s.index = index;
  const Category cat = categoryAt(seed, index);
  for (uint32_t attempt = 0;; ++attempt) {
    s.params = drawParams(cat, Draw{seed, index, attempt});
    s.attempts = int(attempt) + 1;
    if (!nearPublished(s.params) || attempt >= 1000) break;
  }
  s.params.validate("sampler");
  s.window = windowAt(seed, index, 0);
  return s;
}

}  // namespace spt::estimator
