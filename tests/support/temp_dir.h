#pragma once
// A per-process scratch directory for tests that write files.
#include <filesystem>
#include <string>

namespace spt::test {

// <system temp>/<prefix>-<pid>, emptied and created on the first call of the process with this
// prefix; later calls return the same path.
std::filesystem::path freshTempDir(const std::string& prefix);

}  // namespace spt::test
