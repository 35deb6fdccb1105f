#pragma once
// FieldRenderer: renders the PPTBF field (and the label value ℓ) of any window of the plane on
// the GPU, dispatching large windows in tiles, and reads the result back to the host.
#include <functional>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"
#include "engine/vk/context.h"

namespace spt::pptbf {

struct FieldImage {
  int width = 0, height = 0;
  std::vector<float> value;  // row-major i + j·W, j = 0 the bottom row (REF's buffer order)
  std::vector<float> label;  // ℓ in [0, 1] per pixel (empty unless requested)
};

class FieldRenderer {
 public:
  explicit FieldRenderer(vk::Context& ctx);
  ~FieldRenderer();
  // Progress callback: (pixels done, pixels total).
  using Progress = std::function<void(uint64_t, uint64_t)>;
  FieldImage render(const Params& params, const Window& window, bool withLabels,
                    const Progress& progress = {}, NegativeKeys keys = NegativeKeys::Periodic);
  double lastDeviceMs() const { return deviceMs_; }

 private:
  struct Impl;
  vk::Context& ctx_;
  Impl* impl_;
  double deviceMs_ = 0;
};

}  // namespace spt::pptbf
