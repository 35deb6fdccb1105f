#pragma once
// Target guidance: the synthesizer's input contract with the structure passes.
//
// Per output pixel, at every level: vec4 {distanceCode, labelCode, chi, 0}
//   distanceCode ∈ [−1, 1]  a monotone code of the signed distance to the structure border,
//                           > 0 inside the foreground;
//   labelCode    ∈ [0, 1]   per-region label value (compared for equality after ×1024 rounding);
//   chi          ∈ [0, 1]   per-pixel guidance weight χ (0 in the ε band around the threshold).
// The exemplar side uses the same {distanceCode, labelCode} (ExemplarInput::guidance).
// Buffers: rect.w·rect.h vec4 (16 bytes), row-major, first row = rect.y0 (bottom, y up).
//
// Level k pixel (x, y) covers finest pixels [2^k x, 2^k x + 2^k) × [2^k y, …). A source may render
// coarse levels directly (e.g. the PPTBF at pixel size 2^k) or downsample the finest level; the
// host helper below downsamples: distance code = mean of the 2^k×2^k finest pixels, label = the
// finest pixel at (2^k x + 2^(k−1), 2^k y + 2^(k−1)) (the centre sample), χ = the MINIMUM (a
// coarse pixel touching the ε band is free, like the band itself). Whatever a source does, it must
// be a function of the absolute position only, so windows agree.
#include <glm/vec4.hpp>
#include <vulkan/vulkan.h>

#include <functional>
#include <memory>
#include <vector>

#include "engine/structure/grid.h"
#include "engine/synthesis/common.h"
#include "engine/vk/buffer.h"
#include "engine/vk/sequence.h"

namespace spt::synthesis {

class GuidanceSource {
 public:
  virtual ~GuidanceSource() = default;
  // Records commands that write the guidance of `rect` (absolute pixels of `level`) into dst
  // (at least rect.area()·16 bytes) and make it visible to later compute reads. The
  // synthesizer calls it once per level per window, inside its own sequence.
  virtual void record(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst) = 0;
  // As record(), free to cut its commands into several sequences (interactive callers, see
  // Synthesizer::record): `split` takes the sequence recorded so far and returns the one to
  // record the rest into; no part should hold much more than `partPixels` PPTBF pixels of work.
  // Returns the sequence that holds the last commands. The commands, and so the results, are the
  // same. By default: record() into seq, uncut.
  using Split = std::function<vk::Sequence&(vk::Sequence& recorded)>;
  virtual vk::Sequence& recordSplit(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst, const Split& split,
                                    long long partPixels) {
    (void)split, (void)partPixels;
    record(seq, level, rect, dst);
    return seq;
  }
};

// Host function filling `out` (rect.area() values, layout above) for a level's rect.
using HostGuidanceFn = std::function<void(int level, const Rect& rect, std::vector<glm::vec4>& out)>;

// A finest-level host function turned into every level by the downsampling rules above.
HostGuidanceFn downsampledGuidance(HostGuidanceFn finest);

// A GuidanceSource that calls a host function and uploads (a staging buffer per record, kept by
// the sequence until the device has finished it).
class HostGuidance : public GuidanceSource {
 public:
  HostGuidance(vk::Context& ctx, HostGuidanceFn fn) : ctx_(ctx), fn_(std::move(fn)) {}
  void record(vk::Sequence& seq, int level, const Rect& rect, vk::Buffer& dst) override;
  const HostGuidanceFn& function() const { return fn_; }

 private:
  vk::Context& ctx_;
  HostGuidanceFn fn_;
};

// ---- stand-ins for tests and tools (the real guidance comes from engine/structure) ----
struct CodeParams {
  float range = 32.0f;  // distance (pixels) where the code saturates
  float power = 0.5f;   // code = sign(d)·min(|d|/range, 1)^power
  float band = 1.5f;    // χ = 0 where |d| ≤ band (pixels), the ε band
  float chi = 1.0f;     // χ elsewhere
};
float distanceCode(float signedDistance, const CodeParams& p);

// Exemplar guidance from a binary structure (bottom-up): {code, labelCode = foreground ? 1 : 0}.
std::vector<glm::vec4> exemplarGuidanceFromBinary(const structure::Binary& b, const CodeParams& p = {});

// An infinite target: `b` (bottom-up) mirrored-tiled over the plane (period 2w × 2h), scaled by
// an integer factor, with its exact signed distance computed on the periodic image; finest level.
HostGuidanceFn tiledBinaryGuidance(const structure::Binary& b, int scale = 1, const CodeParams& p = {});
// The infinite binary structure of tiledBinaryGuidance at a finest pixel.
uint8_t tiledBinaryAt(const structure::Binary& b, int scale, int x, int y);

}  // namespace spt::synthesis
