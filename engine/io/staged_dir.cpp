#include "engine/io/staged_dir.h"

#include <unistd.h>

#include "engine/io/atomic_file.h"

namespace spt::io {
namespace fs = std::filesystem;

fs::path absolutePath(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  a = ec ? p : a.lexically_normal();
  if (!a.has_filename() && a.has_parent_path()) a = a.parent_path();  // "dir/" → "dir"
  return a;
}

StagedDirectory::StagedDirectory(const fs::path& target, const std::vector<std::string>& names,
                                 const std::vector<fs::path>& inputs, const std::string& option)
    : target_(absolutePath(target)) {
  const std::string what = option + " " + target.string();
  if (target.empty()) throw IoError(option + ": empty directory name");
  std::error_code ec;
  if (fs::exists(target_, ec) && !fs::is_directory(target_, ec)) throw IoError(what + ": exists and is not a directory");
  const fs::path parent = target_.parent_path();
  if (!fs::is_directory(parent, ec)) throw IoError(what + ": its parent directory " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK) != 0) throw IoError(what + ": " + parent.string() + " is not writable");
  if (fs::exists(target_, ec) && ::access(target_.c_str(), W_OK) != 0) throw IoError(what + ": not writable");
  for (const std::string& n : names)
    for (const fs::path& in : inputs)
      if (target_ / n == absolutePath(in)) throw IoError(what + ": would overwrite the input " + in.string());
  tmp_ = parent / ("." + target_.filename().string() + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(tmp_, ec);
  if (!fs::create_directory(tmp_, ec)) throw IoError(tmp_.string() + ": cannot create the temporary output directory");
}

StagedDirectory::~StagedDirectory() {
  std::error_code ec;
  if (!tmp_.empty()) fs::remove_all(tmp_, ec);
}

void StagedDirectory::commit() {
  std::error_code ec;
  if (!fs::exists(target_, ec)) {
    fs::rename(tmp_, target_, ec);
    if (!ec) {
      tmp_.clear();
      return;
    }
    fs::create_directories(target_, ec);
  }
  for (const auto& e : fs::directory_iterator(tmp_)) {
    fs::rename(e.path(), target_ / e.path().filename(), ec);
    if (ec) throw IoError((target_ / e.path().filename()).string() + ": cannot move into place");
  }
}

}  // namespace spt::io
