#pragma once
// TextureTiles: texture mode — the colour of the infinite semi-procedural texture, tile by tile,
// from a synthesis::Session (the engine's `spt synth` job: exemplar analysis, procedural guidance,
// Synthesizer). The session is built on a background thread (the exemplar analysis takes about a
// second) while the structure tiles show a preview; each tile is then one synthesized window
// (Synthesizer::record into the tile's own submission, its first map copied into the slot).
// Windows of the infinite texture are seamless, so tiles synthesized alone agree with each other
// and with `spt synth` of any larger window.
//
// What `spt synth` would be given decides the generation: exemplar, structure, PPTBF parameters
// (a rebuild), threshold, χ, ε (host-only changes of the session's guidance) and seed.
#include <glm/vec4.hpp>

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/viewer/tile_cache.h"
#include "engine/synthesis/session.h"
#include "engine/vk/sequence.h"
#include "engine/vk/timestamp_backlog.h"
#include "engine/vk/timestamps.h"

namespace spt::viewer {

struct TextureInputs {
  std::string exemplar, structure;       // absolute paths
  std::string paramsSource, paramsName;  // "preset" + name | "file" + path (an edited set: a saved file)
  std::optional<double> threshold;       // a foreground fraction overriding the file's
  double chi = 1.0, epsilon = 0.02;
  uint32_t seed = 1;
  int exemplarWidth = 0;                 // gives the scale before the session is built
  std::optional<double> scale;           // world units per output pixel (an estimate's); default 400 / width
  bool operator==(const TextureInputs&) const = default;
};

class TextureTiles {
 public:
  TextureTiles(vk::Context& ctx, TileCache& cache);
  ~TextureTiles();

  // New inputs: a new generation; exemplar, structure or parameters → the session is rebuilt in
  // the background (the previous one keeps serving nothing: its tiles stay on screen).
  void setInputs(const TextureInputs& in);
  const TextureInputs& inputs() const { return inputs_; }
  bool configured() const { return !inputs_.exemplar.empty() && !inputs_.structure.empty(); }
  uint64_t generation() const { return generation_; }
  // The session of the current generation is built.
  bool ready() const { return session_ != nullptr && sessionGeneration_ == buildGeneration_; }
  bool building() const { return build_.valid() || rebuildPending_; }
  // World units per texture output pixel (spt synth's scale; 400 / exemplar width by default).
  double scale() const { return scale_; }
  int channels() const { return channels_; }
  glm::vec4 previewForeground() const { return fg_; }
  glm::vec4 previewBackground() const { return bg_; }
  const synthesis::Session* session() const { return session_.get(); }

  // Adopts a finished build (its error, if any, is returned once) and applies finished tiles.
  std::optional<std::string> poll();
  // A job is one synthesized window: one tile, or a rectangle of adjacent tiles (windows are
  // seamless, so each tile cut from it equals that tile synthesized alone, and a larger window
  // pays the levels' margins once: a 2×2 job costs ≈ 0.7× four single ones, a 3×2 less again). It is recorded at
  // once, in parts (Synthesizer::record's split: the guidance of each level, each level's passes),
  // and the parts are submitted over the following frames.
  bool busy() const { return !parts_.empty(); }
  std::vector<TileKey> jobTiles() const { return busy() ? jobKeys_ : std::vector<TileKey>{}; }
  // Records the synthesis of `tiles` (when no job is running): one tile, or the tiles of a
  // rectangle, each needing work; false if it cannot start. `interactive`: the user drags or
  // zooms, so the job is cut into shorter parts.
  bool startJob(const std::vector<Tile*>& tiles, uint64_t frame, bool interactive = false);
  // Submits the running job's next parts within `budgetMs` (at least one); returns their estimate.
  double continueJob(double budgetMs);
  // Drops the running job's parts not submitted yet (its tile left the view or is outdated).
  void dropJob();
  bool needsWork(const Tile& t) const { return ready() && t.key.generation == generation_ && !t.textureSubmitted; }
  int inFlight() const { return int(inFlight_.size()); }
  void drain();

 private:
  struct Built {
    std::unique_ptr<synthesis::Session> session;
    glm::vec4 fg{0.5f}, bg{0.5f};
    int channels = 3;
    uint64_t generation = 0;
  };
  struct InFlight {
    vk::Sequence seq;
    std::unique_ptr<vk::Timestamps> timestamps;
    std::function<void()> done;
    int shape = 0, index = 0;  // the job's shape (jobShape_) and this part's index in it
    int tiles = 0;
    bool last = false;
  };
  void applySettings();
  void startBuild();

  vk::Context& ctx_;
  TileCache& cache_;
  TextureInputs inputs_;
  uint64_t generation_ = 1, buildGeneration_ = 0, sessionGeneration_ = 0;
  std::future<Built> build_;
  bool rebuildPending_ = false;  // inputs changed while a build ran: build again when it is done
  std::unique_ptr<synthesis::Session> session_;
  std::unique_ptr<synthesis::Synthesizer::Workspace> workspace_;
  double scale_ = 1.0;
  int channels_ = 3;
  glm::vec4 fg_{0.5f}, bg_{0.5f};
  std::deque<InFlight> inFlight_;
  // The job being submitted: its recorded parts, front first, each timed alone (parts wait for
  // frames in between, so only per-part timestamps give the device time).
  struct Part {
    std::unique_ptr<vk::Sequence> seq;
    std::unique_ptr<vk::Timestamps> timestamps;
  };
  Part& newPart();
  void endPart(Part& p);
  std::deque<Part> parts_;
  // The device ms of a finished part, read when free (TimestampBacklog) for the estimates.
  struct Measured {
    int shape = 0, index = 0, tiles = 0;
    bool last = false;
  };
  void learn(const vk::Timestamps& ts, const Measured& m);
  double jobDeviceMs_ = 0;  // of the parts read so far of the job being read
  int jobPartsRead_ = 0;    // how many (in order from part 0; a part dropped unread spoils the sum)
  std::vector<TileKey> jobKeys_;
  std::vector<uint64_t> jobSerials_;
  int jobParts_ = 1;
  vk::TimestampBacklog<Measured> timestamps_;
  // Device ms of a job by its tile count (measured, a running mean; until then the costliest
  // per tile of the jobs timed, or 150 ms a tile).
  std::map<int, double> jobMs_;
  double jobMs(int tiles) const;
  // Device ms of each part of a job, by the job's shape (tile count and cut: 2·tiles +
  // interactive) and the part's index (a job of a given shape is cut the same way each time; the
  // parts differ 5× in cost): the budget's guide.
  std::map<int, std::vector<double>> partMs_;
  double partEstimate(int index) const;
  int jobShape_ = 0, jobPartsSubmitted_ = 0;
  std::vector<VkBufferCopy> copyRegions_;
};

}  // namespace spt::viewer
