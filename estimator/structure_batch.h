#pragma once
// StructureBatch: many (parameters, window) pairs → their binary structures at several
// foreground fractions and the descriptors of those, all on the device in one submission:
// PptbfBatch (the fields) → ThresholdStatsPass (REF's percentile thresholds of each window) →
// DescriptorPass (bit packing, counts, descriptor bytes); only the descriptors (and, on request,
// the packed binaries) are read back. Several batches may be in flight: submit() returns at once
// (it waits only when every readback slot is taken) and collect() waits for the oldest.
#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/pptbf_pass.h"
#include "engine/pptbf/plane.h"
#include "estimator/descriptor.h"

namespace spt::vk {
class Context;
}

namespace spt::estimator {

struct StructureItem {
  pptbf::Params params;
  pptbf::Window window;  // width, height ≤ the batch's image size
  // ≥ 0: this item's foreground fraction, in place of the batch's levels (a batch of one level):
  // the estimator's candidates each carry their own threshold.
  float level = -1.0f;
};

struct StructureResult {
  std::vector<DescriptorValue> descriptors;  // [item · levels + level]
  std::vector<PackedImage> binaries;         // same order, when keepBinaries
  // Device time of the batch's stages (timestamp queries; 0 where the device has none).
  double pptbfMs = 0, statsMs = 0, descriptorMs = 0;
};

class StructureBatch {
 public:
  // `variants`: the PPTBF shader variants of the per-window mode (lavapipe). General by default:
  // every sample is a different file, and each specialized variant costs a JIT compile (seconds)
  // the first time on a machine; SpecializedAlways runs ≈ 1.5× faster per pixel once compiled
  // (docs/performance.md). The pixels are the same either way.
  // `tileSize` (0 = imageSize): windows larger than it are described by tiles of that size spread
  // over them, their counts summed (descriptor.h tilesFor), like a query image.
  StructureBatch(vk::Context& ctx, const DescriptorDesign& design, int imageSize, int maxItems,
                 std::vector<float> levels, bool keepBinaries = false, int inFlight = 2,
                 pptbf::PptbfPass::Variants variants = pptbf::PptbfPass::Variants::General, int tileSize = 0);
  ~StructureBatch();
  StructureBatch(const StructureBatch&) = delete;
  StructureBatch& operator=(const StructureBatch&) = delete;

  // Records and submits one batch (≤ maxItems items); at most `inFlight` may be pending.
  void submit(std::span<const StructureItem> items);
  size_t pending() const;
  // Waits for the oldest pending batch and returns its results.
  StructureResult collect();
  // submit + collect (nothing else pending).
  StructureResult run(std::span<const StructureItem> items);

  int maxItems() const;
  int levels() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spt::estimator
