#pragma once
// The default structure database (README, "Structure database"): a prebuilt database shipped in
// the repository (estimator/data/default.sptdb, kDefaultDbCount samples, rebuilt bit for bit by
// kDefaultDbCommand on the device it records), so that estimation needs no long step on a fresh
// clone. Its FLANN index is built in memory when loaded (no index file is shipped).
#include <cstdint>
#include <filesystem>
#include <string>

namespace spt::estimator {

inline constexpr uint64_t kDefaultDbCount = 10000;
inline constexpr const char* kDefaultDbCommand = "spt db build --count 10000 --out estimator/data/default.sptdb";

// Where the default database is: $SPT_DB if set, else the repository's estimator/data/default.sptdb
// (the source tree spt was built from), else <executable dir>/../share/spt/default.sptdb. The first
// candidate that exists; the repository path when none does (errors then name it).
std::filesystem::path defaultDatabasePath();

}  // namespace spt::estimator
