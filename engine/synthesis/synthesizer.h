#pragma once
// The GPU synthesizer (paper §5.1 on Lefebvre–Hoppe 2005): per window of the infinite plane,
//   coarsest level: structure-guided block initialization → jitter → correction passes;
//   each finer level: upsample + jitter → correction passes (2×2 parity sub-passes);
//   finest level: the coordinate map → every exemplar map looked up through it.
// State is a coordinate map per level, never colours. Every random choice hashes (seed, level,
// absolute position), and each level computes the window grown by the dependency radius of
// everything finer (planLevels), so a window computed alone equals the same pixels of any larger
// window, at any offset. Everything between the guidance upload and the output stays on the
// device.
//
// The Synthesizer holds what every window shares (the exemplar's data on the device, the
// pipelines); a Workspace holds one window's state (every level's buffers and descriptor sets,
// the outputs, their readback, the timestamps), created once and grown when a larger window
// comes (the old buffers are retired, new sets made: nothing a pending sequence uses is
// rewritten). One Workspace per window in flight: recorded into different sequences they can be
// submitted together (Session keeps two tiles in flight).
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "engine/synthesis/common.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"
#include "engine/vk/sequence.h"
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

  // One window's device state (see above).
  class Workspace {
   public:
    explicit Workspace(Synthesizer& syn);
    ~Workspace();
    Workspace(const Workspace&) = delete;
    Workspace& operator=(const Workspace&) = delete;
    // Finest-level outputs of the last recorded window: w·h ivec2 and nMaps × w·h vec4 (map m at
    // offset m·w·h), bottom-up rows; and the finest level's guidance (its rect, planLevels()[0]).
    const vk::Buffer& coords() const;
    const vk::Buffer& maps() const;
    const vk::Buffer& finestGuidance() const;
    // The host copy of the last window recorded with readBack, once its sequence has finished.
    SynthesisResult result() const;
    // The finest level's guidance of that window's rect (with readBack): rect.area() vec4.
    std::vector<glm::vec4> guidanceResult() const;
    const Rect& window() const;
    const Rect& finestRect() const;
    // Device milliseconds of the last finished window: [0] guidance upload, [1 + i] level
    // levels−1−i (coarsest first), [levels + 1] lookup; and per kind of pass, summed over levels
    // {"guidance", "init", "upsample", "copy", "correct", "commit", "lookup"}. Empty without
    // timestamp support.
    std::vector<double> timings() const;
    std::vector<std::pair<const char*, double>> passTimings() const;

   private:
    friend class Synthesizer;
    struct State;
    std::unique_ptr<State> s_;
  };

  // Records the whole synthesis of `window` (finest-level absolute pixels) into seq; guidance is
  // asked for every level's rectangle (GuidanceSource::record, inside seq). readBack: also copies
  // the outputs (maps only withMaps) and the finest guidance to the workspace's host buffers.
  // Splitting (interactive callers: a CPU device runs one submission at a time and a window's
  // frame waits behind it): `split`, when given, is called between the guidance of two levels,
  // after the guidance, and between two levels' passes, with the sequence recorded so far; it
  // returns the sequence to record the rest into (the caller submits the parts in order). With
  // `partPixels` > 0 it is also called inside a level's guidance (GuidanceSource::recordSplit:
  // the PPTBF in bands) and between correction sub-passes, so that no part holds much more than
  // about partPixels PPTBF pixels of work (a sub-pass's class pixel counts ≈ 0.45 of one). The
  // commands, and so the results, are the same.
  using Split = std::function<vk::Sequence&(vk::Sequence& recorded)>;
  void record(vk::Sequence& seq, const Rect& window, GuidanceSource& guidance, Workspace& ws, bool readBack = false,
              bool withMaps = true, const Split& split = {}, long long partPixels = 0);

  // Convenience on the Synthesizer's own workspace: record + submit + download.
  SynthesisResult synthesize(const Rect& window, GuidanceSource& guidance, bool withMaps = true);
  // Large outputs in bounded memory: tiles of at most tile×tile, each synthesized alone (the
  // seamless guarantee makes them agree), handed to `sink` in row-major tile order.
  void synthesizeTiled(const Rect& window, int tile, GuidanceSource& guidance,
                       const std::function<void(const SynthesisResult&)>& sink, bool withMaps = true);
  // The own workspace's last window (after synthesize()): outputs and timings.
  const vk::Buffer& coordBuffer() const { return own_->coords(); }
  const vk::Buffer& mapBuffer() const { return own_->maps(); }
  std::vector<double> lastTimings() const { return own_->timings(); }
  std::vector<std::pair<const char*, double>> lastPassTimings() const { return own_->passTimings(); }

 private:
  int kCount() const;
  void makeCorrectPipeline();

  vk::Context& ctx_;
  std::shared_ptr<const ExemplarAnalysis> ex_;
  Params params_;
  // Exemplar data, all levels concatenated.
  vk::Buffer app_, nbh_, eguide_, maps_, kcoh_;
  std::vector<vk::Buffer> projLevel_;  // per level, uniform
  std::unique_ptr<vk::ComputePipeline> init_, upsample_, correct_, commit_, lookup_;
  int correctK_ = -1;          // the k-coherence count correct_ is specialized to
  uint64_t pipelineGeneration_ = 1;  // bumped when correct_ is remade (workspaces remake their sets)
  std::unique_ptr<Workspace> own_;
};

// Exemplar (column, row-from-bottom) → the file convention of coordinate images: R = column,
// G = row of the exemplar pixel, 0-based, row 0 = TOP row of the exemplar file.
glm::ivec2 fileCoordinate(glm::ivec2 u, int exemplarHeight);

}  // namespace spt::synthesis
