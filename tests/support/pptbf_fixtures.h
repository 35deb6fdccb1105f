#pragma once
// Fixtures shared by the PPTBF tests: the 147 published files with their reference images
// (tests/data/reference), 8-bit PNGs in REF's buffer orientation, field shape statistics.
#include <filesystem>
#include <string>
#include <vector>

namespace spt::test {

struct PresetFile {
  std::string name;  // <class>/<name>
  std::filesystem::path params, field, binary;
};

// All published files, sorted by name. SPT_PPTBF_FILES=<substring> keeps only matching names.
std::vector<PresetFile> presetFiles();

// 8-bit grey PNG as a buffer in REF's orientation: buffer row j = PNG row H−1−j (spec §7.3).
bool loadGrey(const std::filesystem::path& path, int& W, int& H, std::vector<uint8_t>& buf);

// Statistics of a field as a structure: variance and 1-pixel autocorrelation (x and y).
struct FieldShape {
  double mean, variance, autocorr;
};
FieldShape fieldShape(const std::vector<float>& f, int W, int H);

}  // namespace spt::test
