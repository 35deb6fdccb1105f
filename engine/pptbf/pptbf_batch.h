#pragma once
// PptbfBatch: many (parameter set, window) pairs evaluated by one submission — the structure
// database renders hundreds of thousands of small windows. Each window gets its own slice of the
// output buffers and exactly the pixels PptbfPass gives it alone (tested, in both modes):
//   Grouped   (shaders/pptbf_batch.comp) per window its parameter set (a storage array), plane
//             constants and block-table entries (concatenated); the windows are bucketed by the
//             shader variant their files specialize to (variant.h; in place), and each bucket is
//             ONE dispatch per tile with work group z = the window. Few dispatches: for GPUs.
//   PerWindow PptbfPass records every window in turn into the same command buffer (its
//             parameters travel in it) and copies the field to the window's slice. On lavapipe
//             this is 2.2× faster than Grouped (docs/performance.md, "Batches"): llvmpipe keeps a
//             parameter that comes from a work-group-z index per lane instead of one scalar
//             (+35 %), and only PptbfPass has the per-key point-set cache (×1.6).
// Default: PerWindow on a CPU device, Grouped otherwise.
//
// Like PptbfPass, everything a record() needs travels inside the command buffer and every record
// starts with a barrier against earlier work on the buffers, so batches may be in flight
// together (each must consume its slices before the next one overwrites them).
#include <memory>
#include <span>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/reference.h"
#include "engine/vk/buffer.h"

namespace spt::pptbf {

struct BatchItem {
  Params params;
  Window window;  // width ≤ maxWidth, height ≤ maxHeight
  NegativeKeys keys = NegativeKeys::Periodic;
};

class PptbfBatch {
 public:
  enum class Mode { Grouped, PerWindow };
  PptbfBatch(vk::Context& ctx, int maxItems, int maxWidth, int maxHeight);
  void setMode(Mode mode);
  Mode mode() const;
  // PerWindow: which PptbfPass shader variants run (PptbfPass::setVariants; the pixels are the
  // same). A build of many different files uses General: with Specialized, a fresh machine
  // JIT-compiles a variant for nearly every file until the general shader happens to be warm.
  void setPassVariants(PptbfPass::Variants variants);
  ~PptbfBatch();
  PptbfBatch(const PptbfBatch&) = delete;
  PptbfBatch& operator=(const PptbfBatch&) = delete;

  // Item i's field and ℓ go to slice i: floats [i·slicePixels(), …), index x + y·width of its
  // window, y = 0 the bottom row. Ends with a compute barrier.
  void record(VkCommandBuffer cmd, std::span<const BatchItem> items);

  const vk::Buffer& field() const;
  const vk::Buffer& label() const;
  size_t slicePixels() const;  // maxWidth · maxHeight
  int maxItems() const;
  // Shader variants (buckets) the last record() dispatched (Grouped; 0 for PerWindow).
  int lastBuckets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spt::pptbf
