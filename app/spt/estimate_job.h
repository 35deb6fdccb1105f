#pragma once
// The job of `spt estimate`, shared with `spt synth --estimate`: read a structure (binarizing a
// photo the way `spt structure make` does), load the database and its index, estimate
// (estimator/estimate.h), render the final structure and write DIR/params.txt, estimate.json,
// structure.png and comparison.png.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "app/spt/cli_common.h"
#include "estimator/descriptor.h"
#include "estimator/estimate.h"

namespace spt::cli {

struct EstimateArgs {
  std::string structure, db, out, referenceParams, referenceScale;
  std::string k = "16", iterations = "40", timeBudget = "55", seed = "1", queryCoverage = "morph";
};

// Registers --db, --k, --iterations, --time-budget, [--seed,] --query-coverage, --reference-params on `cmd`.
void addEstimateOptions(CLI::App& cmd, EstimateArgs& a, bool withSeed = true);
// The options, checked (InputError, one line naming the option).
estimator::EstimateOptions estimateOptionsFrom(const EstimateArgs& a);

// A structure image as a bit-packed binary: a binary image as it is, anything else (a photo, a
// 16-bit file) binarized as `spt structure make` does by default, with one line on stderr saying
// so. InputError for unreadable, too small (< 32 px a side), too large (> 4096) or one-colour images.
estimator::PackedImage loadEstimateStructure(const std::filesystem::path& file, bool quiet);

struct EstimateOutcome {
  estimator::EstimateResult result;
  estimator::FinalStructure final;
  std::vector<uint8_t> matchBinary;  // the best database match at the exemplar's size (its own threshold)
  nlohmann::json json;  // estimate.json
};

// Everything after the inputs were checked: database, estimate, final render, the JSON.
EstimateOutcome runEstimateJob(vk::Context& ctx, const estimator::PackedImage& structure, const std::string& structureName,
                               const std::string& dbPath, const estimator::EstimateOptions& options, bool quiet,
                               const estimator::EstimateProgress& progress = {});

struct EstimateFileNames {
  std::string params = "params.txt", json = "estimate.json", structure = "structure.png", comparison = "comparison.png";
};
// The four files into `dir` (a staging directory).
void writeEstimateFiles(const std::filesystem::path& dir, const estimator::PackedImage& structure,
                        const EstimateOutcome& e, const EstimateFileNames& names = {});

void addEstimateCommand(CLI::App& app, Globals& g);

}  // namespace spt::cli
