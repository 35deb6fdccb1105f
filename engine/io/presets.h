#pragma once
// The published PPTBF parameter library (Guehl et al. 2020, 147 files, see presets/README.md),
// compiled into the binaries. A preset is named "<class>/<name>", e.g. "cells/stones_seg_scrop".
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace spt::io {

struct PresetEntry {
  const char* name;
  const char* text;  // the file's content, byte for byte
};

// All presets, sorted by name.
std::span<const PresetEntry> presets();
// The preset called `name`, or nullptr. Also accepts "<class>/<name>_pptbf_params.txt".
const PresetEntry* findPreset(std::string_view name);
// Up to `max` preset names closest to `name` (for "did you mean" messages).
std::vector<std::string> similarPresets(std::string_view name, size_t max = 3);

}  // namespace spt::io
