#pragma once
// GuidancePass: distance code, label and χ per pixel (shaders/guidance.comp; definitions in
// guidance_reference.h). Created once for a size; owns its pipeline and its output buffer of
// GuidancePixel (16 bytes per pixel: code, χ, label, reserved). Changing χ, ε (the band) or
// the threshold only re-records this pass (and threshold + jump flood for a new threshold); the
// PPTBF is not re-evaluated. record() never reads back and ends with a compute barrier.
#include "engine/structure/guidance_reference.h"
#include "engine/pptbf/transition.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::structure {

class GuidancePass {
 public:
  // field: raw PPTBF values, ell: the PPTBF's ℓ, distance: JumpFloodPass::distance(); each
  // width·height floats.
  // `transition` (optional): t per pixel; then record(params, &bandB, sides) gives pixel k the band
  // transitionBlend(params.band, bandB, t[k], sides) (engine/pptbf/transition.h).
  GuidancePass(vk::Context& ctx, const vk::Buffer& field, const vk::Buffer& ell,
               const vk::Buffer& distance, int width, int height, const vk::Buffer* transition = nullptr);

  void record(VkCommandBuffer cmd, const GuidanceParams& params, const Band* bandB = nullptr,
              const pptbf::BlendSide& sideA = {}, const pptbf::BlendSide& sideB = {}) const;

  // Computes only the pixels [x0, x1) × [y0, y1) from now on (default: all); the others keep
  // what they held. The viewer's tiles show their core alone: their pad is the jump flood's.
  void setRect(int x0, int y0, int x1, int y1);

  const vk::Buffer& guidance() const { return guidance_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  int x0_ = 0, y0_ = 0, x1_, y1_;
  bool hasT_ = false;
  vk::Buffer guidance_;
  vk::ComputePipeline pipeline_;
  VkDescriptorSet set_;
};

}  // namespace spt::structure
