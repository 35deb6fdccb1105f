#pragma once
// FieldRenderer: renders the PPTBF field (and the label value ℓ) of any window of the plane on
// the GPU, dispatching large windows in bands of rows, and reads the result back to the host.
#include <functional>
#include <memory>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"
#include "engine/vk/context.h"
#include "engine/vk/sequence.h"

namespace spt::pptbf {

class PptbfPass;

struct FieldImage {
  int width = 0, height = 0;
  std::vector<float> value;  // row-major i + j·W, j = 0 the bottom row (REF's buffer order)
  std::vector<float> label;  // ℓ in [0, 1] per pixel (empty unless requested)
};

// Progress callback: (pixels done, pixels total).
using Progress = std::function<void(uint64_t, uint64_t)>;

// Evaluates `window` into pass.field()/label() (the pass has its parameters) in row bands of
// about 2^20 pixels, one submission each: progress for large windows, and short submissions
// for GPU watchdogs (every pixel depends only on its world position, so bands are seamless).
// `afterLast` records into the last band's sequence (a readback copy, the passes that consume
// the field). Returns the device milliseconds of the PPTBF (0 without timestamp queries).
double evaluateInBands(vk::Context& ctx, PptbfPass& pass, const Window& window, const Progress& progress = {},
                       const std::function<void(vk::Sequence&)>& afterLast = {});

class FieldRenderer {
 public:
  explicit FieldRenderer(vk::Context& ctx);
  ~FieldRenderer();
  FieldRenderer(const FieldRenderer&) = delete;
  FieldRenderer& operator=(const FieldRenderer&) = delete;
  FieldImage render(const Params& params, const Window& window, bool withLabels,
                    const Progress& progress = {}, NegativeKeys keys = NegativeKeys::Periodic);
  double lastDeviceMs() const { return deviceMs_; }
  // The pass (e.g. to choose its variants in tests); made by the first render().
  PptbfPass* pass();
  // Render with the general shader only (no specialized variant's JIT compile at its first use:
  // for renders of many different files on a CPU device).
  void useGeneralShader(bool general) { general_ = general; }

 private:
  struct Impl;
  vk::Context& ctx_;
  std::unique_ptr<Impl> impl_;
  double deviceMs_ = 0;
  bool general_ = false;
};

}  // namespace spt::pptbf
