#pragma once
// PptbfBatch: many (parameter set, window) pairs evaluated by one submission
// (shaders/pptbf_batch.comp) — the structure database renders hundreds of thousands of small
// windows. Per window: its parameter set (uniform block in a storage array), its plane constants
// and its block-table entries (concatenated), and its own slice of the output buffers. The
// windows are bucketed by the shader variant their files specialize to (variant.h; in place, no
// per-key caches), each bucket is one dispatch per tile with work group z = the window, and each
// window gives exactly the pixels PptbfPass gives it alone (tested).
//
// Like PptbfPass, everything a record() needs travels inside the command buffer and every record
// starts with a barrier against earlier work on the buffers, so batches may be in flight
// together (each must consume its slices before the next one overwrites them).
#include <memory>
#include <span>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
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
  PptbfBatch(vk::Context& ctx, int maxItems, int maxWidth, int maxHeight);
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
  // Shader variants (buckets) the last record() dispatched.
  int lastBuckets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spt::pptbf
