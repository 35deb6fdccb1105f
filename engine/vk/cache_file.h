#pragma once
// Files of spt's caches (pipeline cache, warm list, specialized SPIR-V): best effort, never an
// error. A cache folder that cannot be written only means no persistence. Writes are atomic
// (a temp file beside the target, unique per process and thread, renamed over it) so that a
// reader never sees half a file. engine/io/atomic_file.h is the user-facing counterpart (it
// throws, naming the file); cache writes must not fail a run.
#include <cstddef>
#include <string>

namespace spt::vk {

// Writes `bytes` bytes at `data` to `path` atomically, making its folder if needed. False (and
// nothing left behind) if it could not.
bool writeCacheFile(const std::string& path, const void* data, size_t bytes);

// An exclusive flock(2) on `path` (created if missing) for the object's lifetime; none if the
// file cannot be opened (a read-only cache folder has nothing to protect).
class CacheFileLock {
 public:
  explicit CacheFileLock(const std::string& path);
  ~CacheFileLock();
  CacheFileLock(const CacheFileLock&) = delete;
  CacheFileLock& operator=(const CacheFileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace spt::vk
