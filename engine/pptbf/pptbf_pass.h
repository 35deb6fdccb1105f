#pragma once
// PptbfPass: the PPTBF of a window of the plane on the GPU (shaders/pptbf.comp). Created once
// for a maximum window size; owns its pipeline, the parameter uniform buffer, the tables and
// the persistent output buffers. record() dispatches the window in tiles (no single dispatch
// runs long enough for a GPU watchdog), never reads back, and ends with a compute barrier.
#include <cstdint>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::pptbf {

class PptbfPass {
 public:
  PptbfPass(vk::Context& ctx, int maxWidth, int maxHeight);
  ~PptbfPass();

  // Uploads the parameters (host → uniform buffer); call before record() when they change.
  // `keys` = NegativeKeys::Reference reproduces REF's undefined negative-key conversion.
  void setParams(const Params& params, NegativeKeys keys = NegativeKeys::Periodic);
  // Fills field() and label() for `window` (width ≤ maxWidth, height ≤ maxHeight):
  // index i + j·window.width, j = 0 the bottom row. Only rows [rowBegin, rowEnd) are computed
  // (rowEnd < 0: to the top), so a caller can split a large window over several submissions.
  void record(VkCommandBuffer cmd, const Window& window, int rowBegin = 0, int rowEnd = -1);

  const vk::Buffer& field() const;  // f32: the PPTBF value vv
  const vk::Buffer& label() const;  // f32: ℓ in [0, 1], the random value of the nearest cell
  int maxWidth() const;
  int maxHeight() const;
  // Pixels per dispatch for the current parameters (relaxation tilings get smaller tiles).
  int tilePixels() const;
  // Forces the dispatch tile size (0, 0 = automatic); tiles never change the pixels.
  void setTileSize(int width, int height);
  // vkCreateComputePipelines time of the pipelines this pass made so far (the JIT on lavapipe;
  // 0 for those the Context had already compiled).
  double pipelineCreateMs() const;

  // Per-key point-set cache (point_cache.h) and, for files with a cellular window, the border
  // cache built on it (shaders/pptbf_borders.comp); on by default. Off: every pixel runs
  // distribute() and marches its own borders; the pixels are the same either way (tested).
  // Windows with few pixels per key (coarse pyramid levels) skip the caches, where filling them
  // would cost more than it saves; `evenForFewPixels` fills them anyway (tests).
  void setPointCacheEnabled(bool enabled, bool evenForFewPixels = false);
  // Main passes specialized to the file's switches (cache-only, or in place when no cache is
  // filled), on by default. Off: the general shader, which reads the switches from the uniforms
  // and computes cache misses in place (tests compare the two, bit for bit).
  void setSpecialized(bool specialized);
  struct PointCacheStats {
    bool used = false;  // the last record() filled and used the cache
    int64_t slots = 0;  // keys it planned (0 when the window has too many blocks)
    int64_t borderEntries = 0;  // (slot, point, sector) entries of the border cache it filled (0: none)
  };
  PointCacheStats lastPointCache() const;
  // The pixels the last record()'s cache-only pass missed and its fix-up pass computed
  // (shaders/pptbf.comp binding 8: word 0 the count, words 4 + 3c .. 6 + 3c the indirect
  // dispatch of chunk c < 256), for tests.
  const vk::Buffer& missList() const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace spt::pptbf
