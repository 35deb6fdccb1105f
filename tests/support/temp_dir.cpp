#include "support/temp_dir.h"

#include <unistd.h>

#include <map>

namespace spt::test {

std::filesystem::path freshTempDir(const std::string& prefix) {
  namespace fs = std::filesystem;
  static std::map<std::string, fs::path> dirs;
  auto it = dirs.find(prefix);
  if (it != dirs.end()) return it->second;
  const fs::path d = fs::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return dirs.emplace(prefix, d).first->second;
}

}  // namespace spt::test
