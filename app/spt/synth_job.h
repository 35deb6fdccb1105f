#pragma once
// The resolved inputs of one `spt synth` run (also its recipe.json), shared with `spt bench synth`.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "engine/io/image_io.h"
#include "engine/pptbf/params.h"
#include "engine/structure/grid.h"
#include "engine/synthesis/common.h"
#include "engine/synthesis/exemplar.h"
#include "engine/synthesis/guidance.h"
#include "engine/synthesis/procedural_guidance.h"

namespace spt::cli {

extern const char* const kSptVersion;

struct SynthMap {
  std::string name;
  std::filesystem::path path;
  std::string hash;  // FNV-1a 64 of the file's bytes, 16 hex digits
};

struct SynthJob {
  std::filesystem::path exemplar, structure;  // absolute
  std::string exemplarHash, structureHash;
  std::vector<SynthMap> maps;
  std::string paramsSource, paramsName, paramsText;  // "preset" + name | "file" + absolute path
  pptbf::Params params;
  int width = 0, height = 0, originX = 0, originY = 0;
  double scale = 1.0;
  bool scaleIsDefault = true;
  double threshold = 0.5;
  bool thresholdOverride = false;
  double chi = 1.0, epsilon = 0.02;
  int nLabels = 1;
  synthesis::CodeParams code{};
  int tile = 1024;
  synthesis::Params synth{};

  nlohmann::json toJson() const;
  static SynthJob fromRecipe(const std::filesystem::path& file);
};

struct LoadedInputs {
  io::Image exemplar;
  std::vector<io::Image> maps;
  structure::Binary structure;  // bottom-up
  std::string exemplarHash, structureHash;
  std::vector<std::string> mapHashes;
};

struct OutputKind {
  std::string ext;
  io::PixelType type;
};

std::string fileHash(const std::filesystem::path& p);
std::string textHash(const std::string& s);
double defaultScale(int exemplarWidth);  // 400 / width, quantized
OutputKind outputKindOf(const std::filesystem::path& input, const io::Image& im);
LoadedInputs loadInputs(const SynthJob& job, bool verifyHashes);
synthesis::ExemplarInput exemplarInput(const SynthJob& job, const LoadedInputs& in);
synthesis::ProceduralGuidanceSettings guidanceSettings(const SynthJob& job);
double nowSeconds();

// The exemplar analysis (host threads) and the guidance set-up (the PPTBF pipelines and the
// statistics window: driver work on `ctx`) run at the same time; only the set-up uses ctx, and
// neither touches the other's data. Seconds: each part's own, and the wall time of both.
struct PreparedSynthesis {
  std::shared_ptr<const synthesis::ExemplarAnalysis> exemplar;
  std::unique_ptr<synthesis::ProceduralGuidance> guidance;
  double analysisSeconds = 0, guidanceSeconds = 0, wallSeconds = 0;
};
PreparedSynthesis prepareSynthesis(vk::Context& ctx, const SynthJob& job, const LoadedInputs& in);

}  // namespace spt::cli
