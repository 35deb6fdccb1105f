#include "estimator/default_db.h"

#include <unistd.h>

#include <cstdlib>
#include <system_error>

namespace spt::estimator {

std::filesystem::path defaultDatabasePath() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("SPT_DB"); env && *env) return env;
  const fs::path repo = fs::path(SPT_DEFAULT_DB_DIR) / "default.sptdb";
  std::error_code ec;
  if (fs::exists(repo, ec)) return repo;
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = 0;
    const fs::path shared = fs::path(exe).parent_path().parent_path() / "share" / "spt" / "default.sptdb";
    if (fs::exists(shared, ec)) return shared;
  }
  return repo;
}

}  // namespace spt::estimator
