#pragma once
// PptbfPass: the PPTBF of a window of the plane on the GPU (shaders/pptbf.comp). Created once
// for a maximum window size; owns its pipelines, the parameter uniform buffer, the tables and the
// persistent output buffers. record() dispatches the window in tiles (no single dispatch runs
// long enough for a GPU watchdog), never reads back, and ends with a compute barrier.
//
// Submissions in flight: the parameters and the window travel inside the command buffer
// (vkCmdUpdateBuffer), every record() starts with a barrier against earlier work on the pass's
// buffers, and buffers that grow are retired through the Context (freed once no sequence can use
// them). So several sequences may record the same pass with different parameters and be in
// flight together: each sees its own parameters, in submission order, and each must copy the
// field out (or consume it) before the next one's commands overwrite it.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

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
  PptbfPass(const PptbfPass&) = delete;
  PptbfPass& operator=(const PptbfPass&) = delete;

  // The parameters of the following record() calls (host only: record() puts them in the command
  // buffer). `keys` = NegativeKeys::Reference reproduces REF's undefined negative-key conversion.
  void setParams(const Params& params, NegativeKeys keys = NegativeKeys::Periodic);
  // Fills field() and label() for `window` (width ≤ maxWidth, height ≤ maxHeight):
  // index i + j·window.width, j = 0 the bottom row. Only rows [rowBegin, rowEnd) are computed
  // (rowEnd < 0: to the top), so a caller can split a large window over several submissions.
  void record(VkCommandBuffer cmd, const Window& window, int rowBegin = 0, int rowEnd = -1);
  // The same over the 64×64 tiles of rows [rowBegin, rowEnd) that `needed(x, y, w, h)` accepts
  // (TransitionPass: a side's plain PPTBF only where some pixel has its t); the other tiles'
  // pixels are left as they were.
  void record(VkCommandBuffer cmd, const Window& window, int rowBegin, int rowEnd,
              const std::function<bool(int, int, int, int)>& needed);

  const vk::Buffer& field() const;  // f32: the PPTBF value vv
  const vk::Buffer& label() const;  // f32: ℓ in [0, 1], the random value of the nearest cell
  int maxWidth() const;
  int maxHeight() const;
  // Pixels per dispatch for the current parameters (relaxation tilings get smaller tiles).
  int tilePixels() const;
  // Forces the dispatch tile size (0, 0 = automatic); tiles never change the pixels.
  void setTileSize(int width, int height);
  // vkCreateComputePipelines time of the pipelines this pass made so far (0 for those the
  // Context had already compiled).
  double pipelineCreateMs() const;

  // Per-key point-set cache (point_cache.h) and, for files with a cellular window, the border
  // cache built on it (shaders/pptbf_borders.comp); on by default. Off: every pixel runs
  // distribute() and marches its own borders; the pixels are the same either way (tested).
  // Windows with few pixels per key (coarse pyramid levels) skip the caches, where filling them
  // would cost more than it saves; `evenForFewPixels` fills them anyway (tests).
  void setPointCacheEnabled(bool enabled, bool evenForFewPixels = false);
  // Which shader variants run. Specialized (default): the main passes are specialized to the
  // file's switches (cache-only, or in place when no cache is filled); a variant that was never
  // compiled on this machine (vk::Context::programIsWarm) is replaced by the general shader when
  // that one is warm, which gives the same pixels without a JIT compile. General: the general
  // shader only, which reads the switches from the uniforms and computes cache misses in place.
  // SpecializedAlways: never the fallback (tests compare the variants with it, bit for bit).
  enum class Variants { Specialized, General, SpecializedAlways };
  void setVariants(Variants v);
  void setSpecialized(bool specialized) { setVariants(specialized ? Variants::SpecializedAlways : Variants::General); }
  // Makes sure the pipelines this file can use are compiled and JIT-warm: records one empty
  // dispatch of each of its specialized variants (`specialized`) and of the pipelines every file
  // shares: the general shader and the cache pre-passes (`shared`). See warm_up.h.
  void recordWarmUp(VkCommandBuffer cmd, bool specialized = true, bool shared = true);
  // The last record() ran the general shader where a specialized variant was wanted (not warm).
  bool lastUsedFallback() const;

  // ---- Transition side mode (TransitionPass; shaders/pptbf_side.comp, docs/transitions.md §7) ----
  // The pass becomes side `side` (0 = A, 1 = B) of the pair (a, b): its point-set cache is filled
  // with the raw points (jitter 1; the stages jitter them per pixel), its variants are specialized
  // to its side's switches (cellular where either side is, L2 where both are), and record() is
  // refused. The buffers belong to the caller (TransitionPass) and must outlive the records:
  // pairUniforms (gpu::Uniforms[2], storage), sides (PPTBF_TRANSITION_SIDE_FIELDS[2]), t (one
  // float per window pixel) and geometry (storage and uniform texel, kSideGeomWords per band pixel).
  struct SideBuffers {
    const vk::Buffer* pairUniforms = nullptr;
    const vk::Buffer* sides = nullptr;
    const vk::Buffer* t = nullptr;
    const vk::Buffer* geometry = nullptr;
  };
  // uniformT ≥ 0: every pixel the stages compute has this t (and sides[0].uniformT says so): the
  // cells' borders are cached at it (pptbf_side_cells/borders.comp), else marched in place.
  void setTransitionSide(int side, const Params& a, const Params& b, const SideBuffers& buffers,
                         NegativeKeys keys = NegativeKeys::Periodic, float uniformT = -1.0f);
  // Creates the in-place variants of these stages (every stage runs one: as its main pass, or as
  // the fix-up of its cache-only main pass), the slowest to create, concurrently; thread-safe
  // against another PptbfPass doing the same (TransitionPass runs both sides' at once).
  void prefetchTransitionStages(std::span<const int> stages);
  // Records stage `stage` (gpu::kSideStage*; geometry and blend on side A, value on side B) over
  // the 64×64 tiles of rows [rowBegin, rowEnd) that `needed(x, y, w, h)` accepts. `reuseCache`:
  // this pass's previous stage filled the point-set cache for the same window and rows (the
  // blend stage after the geometry stage), so it is not filled again.
  void recordTransitionStage(VkCommandBuffer cmd, const Window& window, int stage, int rowBegin, int rowEnd,
                             const std::function<bool(int, int, int, int)>& needed, bool reuseCache);

  struct PointCacheStats {
    bool used = false;  // the last record() filled and used the cache
    int64_t slots = 0;  // keys it planned (0 when the window has too many blocks)
    int64_t borderEntries = 0;  // (slot, point, sector) entries of the border cache it filled (0: none)
  };
  PointCacheStats lastPointCache() const;
  // The pixels the last record()'s cache-only pass missed and its fix-up pass computed
  // (pptbf_interface.h kPptbfBindingMisses: word 0 the count, words 4 + 3c .. 6 + 3c the indirect
  // dispatch of chunk c < kFixupChunks), for tests.
  const vk::Buffer& missList() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spt::pptbf
