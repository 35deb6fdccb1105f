#pragma once
// Session: a semi-procedural texture job in the engine — `spt synth`, `spt bench synth` and the
// viewer are thin layers over it. Built like Embark's texture-synthesis session: say what the
// exemplar(s), the structure, the PPTBF parameters and the guidance settings are (Builder, or a
// Recipe read back from a recipe.json), then build() loads and checks the inputs, analyses the
// exemplar while the procedural guidance is set up on the device (overlapped; only the set-up
// uses the Vulkan context), and run(window) / runTiled() synthesize any window of the infinite
// texture.
//
// runTiled keeps `inFlight` tiles in flight (each with its own Synthesizer::Workspace and
// sequence; the procedural guidance caches each level's rect separately), so the host records
// and consumes one tile while the device computes the next; tiles reach the sink in order. Every
// tile is a window of the infinite texture, so tiles agree with each other and with any larger
// window, at any offset.
#include <glm/vec4.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/io/image_io.h"
#include "engine/structure/grid.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/procedural_guidance.h"
#include "engine/synthesis/recipe.h"
#include "engine/synthesis/synthesizer.h"
#include "engine/vk/context.h"

namespace spt::synthesis {

// The files of a recipe, loaded and checked (one-line RecipeError / io::IoError naming the file).
struct SessionInputs {
  io::Image exemplar;
  std::vector<io::Image> maps;
  structure::Binary structure;  // bottom-up
  std::string exemplarHash, structureHash;
  std::vector<std::string> mapHashes;
};
// verifyHashes: refuse files whose content differs from the recipe's hashes (a replayed recipe).
SessionInputs loadInputs(const Recipe& recipe, bool verifyHashes);
ExemplarInput exemplarInput(const Recipe& recipe, const SessionInputs& in);
ProceduralGuidanceSettings guidanceSettings(const Recipe& recipe);

// One synthesized window.
struct SessionTile {
  Rect rect;                  // finest-level output pixels, y up
  SynthesisResult result;     // coordinates (and maps), bottom-up rows
  std::vector<glm::vec4> guidance;  // the target guidance of rect (code, label, χ), bottom-up
};

class Session {
 public:
  // Fills a Recipe; build() resolves it (absolute paths, the default scale, the hashes).
  class Builder {
   public:
    Builder& exemplar(const std::filesystem::path& file);
    Builder& map(const std::string& name, const std::filesystem::path& file);
    Builder& structure(const std::filesystem::path& file);
    Builder& preset(const std::string& name);                 // a published parameter file
    Builder& params(const std::filesystem::path& file);       // a parameter file
    // Estimated parameters (`spt synth --estimate`): their text, the estimate.json text and where
    // that file will be.
    Builder& estimated(const std::string& paramsText, const std::string& estimateJson, const std::filesystem::path& jsonFile);
    Builder& size(int width, int height);
    Builder& origin(int x, int y);
    Builder& scale(double worldUnitsPerPixel);                // default 400 / exemplar width
    Builder& threshold(double foregroundFraction);            // default: the file's
    Builder& chi(double chi);
    Builder& epsilon(double epsilon);
    Builder& seed(uint32_t seed);
    Builder& tile(int tile);
    Builder& synthesis(const Params& p);
    // A transition (docs/transitions.md): the map (a constant t as text, or a SPEC), structure B
    // (a preset or a parameter file), a second material (exemplar B and its binary structure).
    Builder& transition(const std::string& mapText);
    Builder& toPreset(const std::string& name);
    Builder& toParams(const std::filesystem::path& file);
    Builder& toExemplar(const std::filesystem::path& exemplar, const std::filesystem::path& structure);
    const Recipe& recipe() const { return r_; }
    std::unique_ptr<Session> build(vk::Context& ctx) const;

   private:
    Recipe r_;
  };

  // Loads nothing: `in` are the recipe's files (loadInputs). The recipe's scale must be resolved.
  Session(vk::Context& ctx, Recipe recipe, SessionInputs in);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const Recipe& recipe() const { return recipe_; }
  const SessionInputs& inputs() const { return in_; }
  const ExemplarAnalysis& exemplar() const { return *exemplar_; }
  std::shared_ptr<const ExemplarAnalysis> exemplarPtr() const { return exemplar_; }
  ProceduralGuidance& guidance() { return *guidance_; }
  Synthesizer& synthesizer() { return *synth_; }
  // The recipe's window: [originX, originX + width) × [originY, originY + height).
  Rect window() const;
  // Foreground shares of the exemplar's structure and of the target (the PPTBF thresholded, on
  // the statistics window). When they differ grossly the synthesis fills each class of the target
  // from the other class of the exemplar (spt synth warns: mismatchWarning()).
  double exemplarForegroundShare() const;
  double targetForegroundShare() const;
  // One line naming both shares and the options that fix them, or "" when they roughly agree
  // (within kForegroundMismatch).
  static constexpr double kForegroundMismatch = 0.25;
  std::string mismatchWarning() const;

  // One window, synchronously (on the session's first workspace).
  SessionTile run(const Rect& window, bool withMaps = true);
  // `window` in tiles of at most tile×tile, in rows of tiles from the top (topRowsFirst, the
  // order of image files) or the bottom, left to right; `sink` gets each tile in that order.
  void runTiled(const Rect& window, int tile, const std::function<void(const SessionTile&)>& sink,
                bool topRowsFirst = true, bool withMaps = true, int inFlight = 2);

  // Seconds: the exemplar analysis, the guidance set-up (its own), and both together (wall).
  double analysisSeconds() const { return analysisS_; }
  double guidanceSeconds() const { return guidanceS_; }
  double prepareSeconds() const { return prepareS_; }

 private:
  vk::Context& ctx_;
  Recipe recipe_;
  SessionInputs in_;
  std::shared_ptr<const ExemplarAnalysis> exemplar_;
  std::unique_ptr<ProceduralGuidance> guidance_;
  std::unique_ptr<Synthesizer> synth_;
  std::vector<std::unique_ptr<Synthesizer::Workspace>> workspaces_;
  double analysisS_ = 0, guidanceS_ = 0, prepareS_ = 0;
};

}  // namespace spt::synthesis
