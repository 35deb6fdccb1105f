#pragma once
// ThresholdPass: binary structure = field > threshold (shaders/threshold.comp), on the GPU.
// Created once for a size; owns its pipeline and its output buffer (u32 per pixel, 0/1).
// record() never reads back and ends with a compute barrier (its output is then visible to
// later compute shaders and transfers).
#include <cstdint>
#include <optional>

#include "engine/pptbf/transition.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::structure {

class ThresholdPass {
 public:
  // `field`: width·height floats (row-major, j = 0 bottom), e.g. the PPTBF pass's output.
  // `transition` (optional): width·height floats t of a transition (TransitionPass::transition()).
  ThresholdPass(vk::Context& ctx, const vk::Buffer& field, int width, int height,
                const vk::Buffer* transition = nullptr);

  // The raw threshold value: thresholdValue() of guidance_reference.h, or rawThreshold() for REF.
  void record(VkCommandBuffer cmd, float threshold) const;
  // A transition: pixel k's threshold is transitionBlend(A.threshold, B.threshold, t[k], A, B)
  // (engine/pptbf/transition.h).
  void recordTransition(VkCommandBuffer cmd, const pptbf::BlendSide& a, const pptbf::BlendSide& b) const;

  const vk::Buffer& binary() const { return binary_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  bool hasT_ = false;
  vk::Buffer binary_;
  vk::ComputePipeline pipeline_;
  VkDescriptorSet set_;
};

}  // namespace spt::structure
