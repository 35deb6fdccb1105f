#pragma once
// Recipe: every input and option of one synthesis run, resolved — what `spt synth` writes to
// DIR/recipe.json and `spt synth --recipe` replays exactly. toJson() is the one writer and
// fromJson() the one reader of every field (the synthesis parameters through one table, so a
// parameter cannot be written without being read back); a field a recipe does not have takes the
// value every run had before the field was recorded (never today's default), so an old recipe
// reproduces its old run.
#include <nlohmann/json_fwd.hpp>  // the full header costs ~5 s per translation unit

#include <filesystem>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/synthesis/common.h"
#include "engine/synthesis/guidance.h"

namespace spt::synthesis {

// Bad recipe or input: one line naming the file and field (exit code 2 at the CLI).
class RecipeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct RecipeMap {
  std::string name;
  std::filesystem::path path;
  std::string hash;  // FNV-1a 64 of the file's bytes, 16 hex digits
};

struct Recipe {
  std::filesystem::path exemplar, structure;  // absolute
  std::string exemplarHash, structureHash;
  std::vector<RecipeMap> maps;
  // "preset" + name | "file" + absolute path | "estimate" + the absolute path of the estimate.json
  // `spt synth --estimate` wrote beside its outputs (estimateJson: its text, kept in the recipe so
  // that --recipe re-runs the synthesis without estimating again).
  std::string paramsSource, paramsName, paramsText, estimateJson;
  pptbf::Params params;
  int width = 0, height = 0, originX = 0, originY = 0;
  double scale = 1.0;
  bool scaleIsDefault = true;
  double threshold = 0.5;
  bool thresholdOverride = false;
  double chi = 1.0, epsilon = 0.02;
  int nLabels = 1;
  CodeParams code{};
  int tile = 1024;
  Params synth{};
  // The exemplar analysis (ExemplarInput): weight of the distance code in the appearance vector,
  // k-coherence positions stored per pixel and their search budget.
  float distanceWeight = 0.5f;
  int analysisKCoherence = 0, analysisKChecks = 64;
  // A transition (docs/transitions.md; empty `transition`: none). `transition` is the map: a
  // constant t ("0.5") or a SPEC (pptbf::transitionFromText). Structure B (toSource "preset" or
  // "file", empty: the structure stays A's) and a second material (exemplarB with its structure,
  // empty: one material) change across it.
  std::string transition;
  std::string toSource, toName, toText;
  pptbf::Params to;
  std::filesystem::path exemplarB, structureB;
  std::string exemplarBHash, structureBHash;
  bool hasTransition() const { return !transition.empty(); }
  // The recipe of the second material's synthesis: exemplar B and its structure, no maps, the
  // same structure, guidance, window and scale.
  Recipe materialB() const;

  nlohmann::json toJson() const;
  // `file` names the recipe in errors.
  static Recipe fromJson(const nlohmann::json& j, const std::string& file);
  static Recipe load(const std::filesystem::path& file);
};

std::string fileHash(const std::filesystem::path& p);  // FNV-1a 64, 16 hex digits
std::string textHash(const std::string& s);
// The default scale: the published files were fitted to structures 400 px across.
double defaultScale(int exemplarWidth);  // 400 / width, quantized

}  // namespace spt::synthesis
