#pragma once
// The GPU synthesizer (paper §5.1 on Lefebvre–Hoppe 2005): per window of the infinite plane,
//   coarsest level: structure-guided block initialization → jitter → correction passes;
//   each finer level: upsample + jitter → correction passes (2×2 parity sub-passes);
//   finest level: the coordinate map → every exemplar map looked up through it.
// State is a coordinate map per level, never colours. Every random choice hashes (seed, level,
// absolute position), and each level computes the window grown by the dependency radius of
// everything finer (planLevels), so a window computed alone equals the same pixels of any larger
// window, at any offset. Buffers are created once per size (grown when a larger window comes)
// and everything between the guidance upload and the output stays on the device.
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <memory>
#include <utility>
#include <vector>

#include "engine/synthesis/common.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/timestamps.h"

namespace spt::synthesis {

// What comes back to the host for one window.
struct SynthesisResult {
  Rect window;
  // Row-major, row 0 = window.y0 (bottom, y up): exemplar (column, row from the bottom).
  std::vector<glm::ivec2> coords;
  // Per exemplar map, window.w·h RGBA (bottom-up rows, like coords).
  std::vector<std::vector<glm::vec4>> maps;
};

class Synthesizer {
 public:
  Synthesizer(vk::Context& ctx, std::shared_ptr<const ExemplarAnalysis> exemplar, Params params = {});
  ~Synthesizer();
  Synthesizer(const Synthesizer&) = delete;
  Synthesizer& operator=(const Synthesizer&) = delete;

  const Params& params() const { return params_; }
  void setParams(const Params& p);  // initBlock must stay that of the analysis
  const ExemplarAnalysis& exemplar() const { return *ex_; }
  int levels() const { return ex_->levels; }

  // Records the whole synthesis of `window` (finest-level absolute pixels) into cmd; guidance is
  // asked for every level's rectangle (GuidanceSource::record, inside cmd). Afterwards
  // coordBuffer() holds window.w·h ivec2 and mapBuffer() nMaps × window.w·h vec4 (map m at
  // offset m·w·h), both bottom-up rows. Buffers grow here when needed (not while cmd runs).
  void record(VkCommandBuffer cmd, const Rect& window, GuidanceSource& guidance);
  const vk::Buffer& coordBuffer() const { return outCoords_; }
  const vk::Buffer& mapBuffer() const { return outMaps_; }
  // Device milliseconds of the last finished record(): [0] guidance upload, [1 + i] level
  // levels−1−i (coarsest first), [levels + 1] lookup. Empty without timestamp support.
  std::vector<double> lastTimings() const;
  // Device milliseconds of the last finished record() per kind of pass, summed over levels:
  // {"guidance", "init", "upsample", "copy", "correct", "commit", "lookup"}. Empty without
  // timestamp support.
  std::vector<std::pair<const char*, double>> lastPassTimings() const;

  // Convenience: record + submit + download.
  SynthesisResult synthesize(const Rect& window, GuidanceSource& guidance, bool withMaps = true);

  // Large outputs in bounded memory: tiles of at most tile×tile, each synthesized alone (the
  // seamless guarantee makes them agree), handed to `sink` in row-major tile order.
  void synthesizeTiled(const Rect& window, int tile, GuidanceSource& guidance,
                       const std::function<void(const SynthesisResult&)>& sink, bool withMaps = true);

 private:
  struct Level;
  void ensureCapacity(const std::vector<LevelPlan>& plan, const Rect& window);
  void bindSets();

  vk::Context& ctx_;
  std::shared_ptr<const ExemplarAnalysis> ex_;
  Params params_;
  // Exemplar data, all levels concatenated.
  vk::Buffer app_, nbh_, eguide_, maps_, kcoh_;
  std::vector<vk::Buffer> projLevel_;  // per level, uniform
  std::vector<std::unique_ptr<Level>> level_;
  vk::Buffer outCoords_, outMaps_;
  size_t outCapacity_ = 0;
  std::unique_ptr<vk::ComputePipeline> init_, upsample_, correct_, commit_, lookup_;
  int correctK_ = -1;  // the k-coherence count correct_ is specialized to
  int kCount() const;
  void makeCorrectPipeline();
  VkDescriptorSet lookupSet_ = VK_NULL_HANDLE;
  std::unique_ptr<vk::Timestamps> timestamps_;  // one after every pass (see record())
  std::vector<int> tsKind_;      // kind (index into kPassKinds) of the interval ending at query i
  std::vector<uint32_t> tsLevel_;  // the queries of lastTimings()' boundaries
  uint32_t tsCapacity_ = 0;
};

// Exemplar (column, row-from-bottom) → the file convention of coordinate images: R = column,
// G = row of the exemplar pixel, 0-based, row 0 = TOP row of the exemplar file.
glm::ivec2 fileCoordinate(glm::ivec2 u, int exemplarHeight);

}  // namespace spt::synthesis
