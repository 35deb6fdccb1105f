#pragma once
// DescriptorPass: structure descriptors (descriptor.h) of many binary images on the device.
// Images come either from field slices thresholded at their raw thresholds (recordPack: the
// database build, straight after PptbfBatch and ThresholdStatsPass, no host round trip) or from
// the host (recordUpload: query structures). recordDescribe then runs shaders/db_s2.comp and
// db_chords.comp per tile and db_finalize.comp per image; out() holds, per image,
// descriptorWords() words of descriptor bytes then the foreground and pixel counts.
//
// Like the engine's passes, everything a record needs travels in the command buffer (tables by
// vkCmdUpdateBuffer) and each record starts with a barrier, so sequences may be in flight
// together as long as each copies out() before the next one's commands overwrite it.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "estimator/descriptor.h"
#include "engine/vk/buffer.h"

namespace spt::vk {
class Context;
}

namespace spt::estimator {

// One binary image in the pass's bit buffer.
struct BitImage {
  int width = 0, height = 0;
  uint64_t bitsOffset = 0;  // first word
  int stride() const { return (width + 31) / 32; }
  uint64_t words() const { return uint64_t(stride()) * uint64_t(height); }
};

// field > stats[statsIndex].raw → image `image` of the last layout.
struct PackJob {
  uint64_t fieldOffset = 0;  // first float of the slice (index x + y·width)
  uint32_t statsIndex = 0;   // entry of the ThresholdStatsPass stats buffer
};

class DescriptorPass {
 public:
  // Capacity: images, bit words, tiles (an image has tilesFor(w, h, tileSize).size() tiles).
  DescriptorPass(vk::Context& ctx, const DescriptorDesign& design, int tileSize, int maxImages, uint64_t maxBitWords,
                 int maxTiles);
  ~DescriptorPass();
  DescriptorPass(const DescriptorPass&) = delete;
  DescriptorPass& operator=(const DescriptorPass&) = delete;

  // Lays `sizes` (width, height) out in the bit buffer, one after the other; throws
  // std::invalid_argument beyond the capacity or for an image over kMaxDescribedPixels.
  std::vector<BitImage> layout(std::span<const std::pair<int, int>> sizes) const;

  // Packs field slices: job i → images[i].
  void recordPack(VkCommandBuffer cmd, const vk::Buffer& field, const vk::Buffer& stats, std::span<const BitImage> images,
                  std::span<const PackJob> jobs);
  // Copies host images into the bit buffer (images[i] ← packed[i], same sizes).
  void recordUpload(VkCommandBuffer cmd, std::span<const BitImage> images, std::span<const PackedImage> packed);
  // Describes images[i] into out() at i · outWordsPerImage(). Ends with a compute barrier.
  void recordDescribe(VkCommandBuffer cmd, std::span<const BitImage> images);

  const vk::Buffer& out() const;
  const vk::Buffer& bits() const;
  int outWordsPerImage() const;  // descriptorWords() + 2
  int descriptorWords() const;
  const DescriptorDesign& design() const;
  int tileSize() const;
  // Reads one image's result from out()'s words (mapped readback copy).
  static DescriptorValue decode(const DescriptorDesign& design, const uint32_t* words);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Largest image recordDescribe accepts (its integer sums stay in 32 bits): the tiles' pixels.
inline constexpr uint64_t kMaxDescribedPixels = uint64_t(1) << 23;

// Blocking helper for queries: the device descriptors of host images.
std::vector<DescriptorValue> describeOnDevice(vk::Context& ctx, const DescriptorDesign& design, int tileSize,
                                              std::span<const PackedImage> images);

}  // namespace spt::estimator
