#pragma once
// --params FILE | --preset NAME, accepted by every command that needs PPTBF parameters.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"

namespace spt::cli {

struct ParamsSource {
  std::string paramsFile;
  std::string preset;

  void addOptions(CLI::App& cmd);
  // Loads and validates; InputError / ParamsError with one line naming the file or preset.
  pptbf::Params load() const;
  // Files that must never be overwritten by this command's outputs.
  std::vector<std::filesystem::path> inputFiles() const;
  std::string describe() const;  // "preset cells/stones_seg_scrop" or the file path
};

}  // namespace spt::cli
