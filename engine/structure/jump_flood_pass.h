#pragma once
// JumpFloodPass: signed distance to the structure border by jump flooding (shaders/jfa_init,
// jfa_step, jfa_resolve; algorithm, word format, variant, clamp and window padding in
// jfa_reference.h). Created once for a size; owns its pipelines and persistent buffers: two word
// buffers (ping-pong, u32 per pixel: class | seed, read by the steps as R32_UINT texel buffers) and
// the distance (f32 per pixel, + inside, |d| ≤ clamp).
// For a window that must agree with its neighbours, run it on the window grown by
// jfaPadding(config) on every side and use the core. record() never reads back and ends with a
// compute barrier. The grid must have at most maxTexelBufferElements pixels (2^27 on lavapipe).
#include <cstdint>
#include <vector>

#include "engine/structure/jfa_reference.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::structure {

class JumpFloodPass {
 public:
  // `binary`: width·height u32 (0 background, else foreground), e.g. ThresholdPass::binary().
  JumpFloodPass(vk::Context& ctx, const vk::Buffer& binary, int width, int height,
                const JfaConfig& config = {});

  void record(VkCommandBuffer cmd) const;

  const vk::Buffer& distance() const { return distance_; }
  // The words after the last step (jfaSeeds in jfa_reference.h).
  const vk::Buffer& seeds() const { return seeds_[finalSeeds_]; }
  const JfaConfig& config() const { return config_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int dispatchCount() const { return int(steps_.size()) + 2; }

 private:
  int width_, height_;
  JfaConfig config_;
  std::vector<int> steps_;
  vk::Buffer seeds_[2];
  vk::Buffer distance_;
  int finalSeeds_;
  vk::ComputePipeline init_, step_, resolve_;
  VkDescriptorSet initSet_, stepSet_[2], resolveSet_;  // stepSet_[k]: seeds_[k] → seeds_[1 − k]
};

}  // namespace spt::structure
