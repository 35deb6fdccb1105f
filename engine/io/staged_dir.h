#pragma once
// StagedDirectory: an output directory written all at once. Files go into a temporary directory
// beside the target; commit() moves them into place (renames the whole directory when the target
// does not exist yet). A run that fails before commit() leaves nothing behind: the temporary
// directory is removed by the destructor.
#include <filesystem>
#include <string>
#include <vector>

namespace spt::io {

// p made absolute and normal, without a trailing separator ("dir/" → "dir"); p itself if that fails.
std::filesystem::path absolutePath(const std::filesystem::path& p);

class StagedDirectory {
 public:
  // Checks the target first (IoError, one line naming it and `option`, e.g. "--out"): it is a
  // directory or does not exist, its parent exists and is writable, and none of `names` inside
  // it is one of `inputs` (never overwrite an input).
  StagedDirectory(const std::filesystem::path& target, const std::vector<std::string>& names,
                  const std::vector<std::filesystem::path>& inputs, const std::string& option = "--out");
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  // Where to write `name` now (inside the temporary directory).
  std::filesystem::path file(const std::string& name) const { return tmp_ / name; }
  const std::filesystem::path& tempPath() const { return tmp_; }
  const std::filesystem::path& target() const { return target_; }
  // Moves every file into the target.
  void commit();

 private:
  std::filesystem::path target_, tmp_;
};

}  // namespace spt::io
