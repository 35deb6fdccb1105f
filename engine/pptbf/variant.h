#pragma once
// Variants of the PPTBF shaders: the specialization constants (pptbf_interface.h kSpec*) that
// fold a file's switches into the compiled code (on lavapipe a branch runs both of its sides,
// masked, so code a file never takes still costs its time). Shared by PptbfPass and PptbfBatch.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/pptbf/gpu_layout.h"

namespace spt::pptbf {

struct Variant {
  bool cacheOnly = false, cellular = true;
  int32_t mixture = -1, shape = -1;  // −1: from the uniforms
  bool l2 = false;                   // the window and feature norms are both 2
  int32_t freq = -1;                 // −1: from the uniforms; 0: frequency 0; 1: not 0
  bool borderCache = true;           // cache-only: the border cache is filled (else marched in place)
  bool inPlace = false;              // no cache is read
  uint32_t key() const {
    return uint32_t(cacheOnly) | uint32_t(cellular) << 1 | uint32_t(mixture + 1) << 2 | uint32_t(shape + 1) << 6 |
           uint32_t(l2) << 10 | uint32_t(freq + 1) << 11 | uint32_t(borderCache) << 13 | uint32_t(inPlace) << 14;
  }
  std::vector<uint32_t> specConstants() const {
    std::vector<uint32_t> s(8);
    s[gpu::kSpecCacheOnly] = cacheOnly;
    s[gpu::kSpecCellular] = cellular;
    s[gpu::kSpecMixture] = uint32_t(mixture);
    s[gpu::kSpecShape] = uint32_t(shape);
    s[gpu::kSpecL2] = l2;
    s[gpu::kSpecFreq] = uint32_t(freq);
    s[gpu::kSpecBorderCache] = borderCache;
    s[gpu::kSpecInPlace] = inPlace;
    return s;
  }
};

// Sector masks have 32 bits (pptbf_point_cache.glsl); files with 2^nexp > 32 sectors (Δα < 11°)
// march their borders in place: a point inside a key needs all its sectors, which costs more
// than the pixels' own marches at the sizes users render.
constexpr int kMaxBorderSectors = 33;
inline int borderSectorCount(const gpu::Uniforms& u) { return int(std::lround(2.0 * 3.14159265358979 / double(u.dalpha))) + 1; }

// The file's switches folded in; cache-only (else in place, for windows that fill no cache).
inline Variant specializedFor(const gpu::Uniforms& v, bool cacheOnly, bool borderCache) {
  Variant r;
  r.cacheOnly = cacheOnly;
  r.inPlace = !cacheOnly;
  r.borderCache = cacheOnly && borderCache;
  r.cellular = v.wblend != 0.0f;
  if (v.mixture >= 0 && v.mixture <= 5) r.mixture = v.mixture;
  if (v.shape >= 0 && v.shape <= 3) r.shape = v.shape;
  r.l2 = v.wnorm == 2.0f && v.fnorm == 2.0f;
  r.freq = v.freq != 0 ? 1 : 0;
  return r;
}

// The variants a render of the file uses where its caches are filled: the cache-only one (with
// the border cache unless the file's borders are marched in place) and the in-place one of its
// fix-up pass. Prefetched by PptbfPass and compiled by spt presets warm: one rule for both.
inline Variant cacheOnlyVariantFor(const gpu::Uniforms& u) {
  return specializedFor(u, true, u.wblend == 0.0f || borderSectorCount(u) <= kMaxBorderSectors);
}
inline Variant inPlaceVariantFor(const gpu::Uniforms& u) { return specializedFor(u, false, false); }

// The general shader without the in-place point process and border march: every file's
// switches from the uniforms, only cache reads compiled in (its misses go to the general
// shader's fix-up pass). Shared by all files, so one JIT compile serves any number of them: the
// general mode's main pass wherever the caches are filled (the estimator's and database's many
// files). On lavapipe the masked distribute() a cache hit skips still costs its time otherwise.
inline Variant generalCacheOnlyVariant(bool borderCache) {
  Variant r;
  r.cacheOnly = true;
  r.borderCache = borderCache;
  return r;
}

}  // namespace spt::pptbf
