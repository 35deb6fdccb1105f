// The shipped default database (estimator/data/default.sptdb): a whole, current database of
// kDefaultDbCount samples, found by defaultDatabasePath(), and rebuilt bit for bit by its
// documented command — checked on slices (`spt db build --count N --shard I/K`, whose records
// must equal the shipped file's records of those samples) on the device it was rendered on.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "engine/vk/context.h"
#include "estimator/database.h"
#include "estimator/default_db.h"
#include "estimator/sampler.h"
#include "support/gpu_env.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

using namespace spt;
namespace fs = std::filesystem;

namespace {

fs::path shippedPath() { return fs::path(SPT_SOURCE_DIR) / "estimator" / "data" / "default.sptdb"; }

}  // namespace

TEST(DbDefault, ShippedDatabaseIsWholeCurrentAndFound) {
  ASSERT_TRUE(fs::exists(shippedPath())) << shippedPath() << " is missing: " << estimator::kDefaultDbCommand;
  unsetenv("SPT_DB");
  EXPECT_EQ(fs::canonical(estimator::defaultDatabasePath()), fs::canonical(shippedPath()));
  const estimator::Database db = estimator::Database::load(shippedPath());  // size, CRC, versions, order
  const estimator::DbHeader& h = db.header;
  EXPECT_TRUE(h.whole());
  EXPECT_EQ(h.sampleCount, estimator::kDefaultDbCount);
  EXPECT_EQ(h.seed, estimator::kDefaultSeed);
  EXPECT_EQ(h.samplerVersion, estimator::kSamplerVersion);
  EXPECT_EQ(h.descriptorId, uint32_t(estimator::kDefaultDescriptor));
  EXPECT_EQ(h.imageSize, uint32_t(estimator::kImageSize));
  EXPECT_EQ(db.size(), 3 * estimator::kDefaultDbCount);
  // Small enough for a git repository (the issue allows 32 MB; we keep it to a few MB).
  EXPECT_LE(fs::file_size(shippedPath()), 4u << 20);
  // Degenerate records (empty or full binaries) are a small minority.
  size_t degenerate = 0;
  for (size_t i = 0; i < db.size(); ++i) degenerate += (db.flags(i) & estimator::kFlagDegenerate) ? 1 : 0;
  EXPECT_LT(degenerate, db.size() / 10);
  // `spt db info` without a path describes it.
  const test::CliResult info = test::runSpt({"db", "info", "--json"});
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("\"sample_count\": " + std::to_string(estimator::kDefaultDbCount)), std::string::npos) << info.out;
}

TEST(DbDefault, SlicesRebuildToTheShippedBytes) {
  const estimator::Database db = estimator::Database::load(shippedPath());
  const std::string device = test::gpu().driverDescription();
  if (device.substr(0, estimator::kDeviceChars - 1) != db.header.device.substr(0, estimator::kDeviceChars - 1))
    GTEST_SKIP() << "the default database was rendered on '" << db.header.device << "', this device is '" << device
                 << "': its records are reproducible bit for bit only there";
  const fs::path dir = test::freshTempDir("spt-db-default");
  // Two slices of 5 samples: the first and one deep inside (K = N / 5 shards).
  const uint64_t k = estimator::kDefaultDbCount / 5;
  for (uint64_t shard : {uint64_t(0), k * 7 / 10 + 3}) {
    const fs::path out = dir / ("slice" + std::to_string(shard) + ".sptdb");
    const std::string count = std::to_string(estimator::kDefaultDbCount);
    const test::CliResult r = test::runSpt({"-q", "db", "build", "--count", count, "--shard",
                                            std::to_string(shard) + "/" + std::to_string(k), "--out", out.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const estimator::Database slice = estimator::Database::load(out);
    ASSERT_TRUE(slice.header.compatible(db.header));
    ASSERT_EQ(slice.header.firstSample, shard * 5);
    ASSERT_EQ(slice.size(), 15u);
    const size_t rb = db.header.recordBytes();
    const size_t first = size_t(slice.header.firstSample) * 3;
    ASSERT_EQ(db.sample(first), slice.header.firstSample);
    EXPECT_EQ(std::memcmp(slice.records.data(), &db.records[first * rb], slice.records.size()), 0)
        << "samples " << slice.header.firstSample << ".." << slice.header.endSample
        << " rebuild to other records than the shipped database's: rebuild it with " << estimator::kDefaultDbCommand;
  }
}
