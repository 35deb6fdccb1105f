#pragma once
// Atomic output: every file spt writes goes to a temporary file beside the target and is
// renamed over it only when complete, so a failed run never leaves a half-written file.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace spt::io {

// One-line, user-facing I/O error (names the file).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws IoError unless `path` can be created or replaced: its directory exists and is
// writable, it is not a directory, and it is not one of `inputs` (never overwrite an input).
void checkWritable(const std::filesystem::path& path,
                   const std::vector<std::filesystem::path>& inputs = {});

// Calls write(tmpPath) and renames tmpPath to `path` if it returns; removes tmpPath on error.
// The temporary keeps the target's extension (image writers pick the format from it).
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

// Writes text/bytes atomically.
void writeTextFile(const std::filesystem::path& path, const std::string& content);

// Reads a whole text file; IoError with a clear message for missing files, directories,
// unreadable files.
std::string readTextFile(const std::filesystem::path& path);

}  // namespace spt::io
