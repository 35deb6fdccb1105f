// spt db build | merge | info on small databases: determinism, shards merged = the single build
// byte for byte, resume after a real SIGKILL of a child build, torn checkpoints, corrupt and
// wrong-version files (one line, exit 2).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "estimator/builder.h"
#include "estimator/database.h"
#include "estimator/sampler.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"

using namespace spt;
namespace fs = std::filesystem;

namespace {

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeBytes(const fs::path& p, const std::string& b) {
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o.write(b.data(), std::streamsize(b.size()));
}

fs::path dir() { return test::freshTempDir("spt-db-cli"); }

// One uninterrupted build of 18 samples shared by the tests (built on first use).
const fs::path& referenceDb() {
  static const fs::path p = [] {
    const fs::path out = dir() / "ref.sptdb";
    const test::CliResult r = test::runSpt({"-q", "db", "build", "--count", "18", "--batch", "8", "--out", out.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return out;
  }();
  return p;
}

// A 6-sample build (another database than referenceDb()'s, and what `db head` must reproduce).
const fs::path& smallDb() {
  static const fs::path p = [] {
    const fs::path out = dir() / "small.sptdb";
    const test::CliResult r = test::runSpt({"-q", "db", "build", "--count", "6", "--out", out.string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return out;
  }();
  return p;
}

// One run: exit code 2, one line on stderr, containing `needle` and naming `file`.
void expectDbError(const std::vector<std::string>& args, const std::string& needle, const std::string& file) {
  const test::CliResult r = test::runSpt(args);
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(test::lineCount(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << "the message names the file: " << r.err;
}

pid_t spawnSpt(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = SPT_CLI_PATH;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stderr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

TEST(DbCli, BuildIsDeterministicAndInfoDescribesIt) {
  const fs::path again = dir() / "again.sptdb";
  const test::CliResult r = test::runSpt({"-q", "db", "build", "--count", "18", "--batch", "5", "--out", again.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // Another batch size, the same bytes: a record depends only on its sample.
  EXPECT_EQ(bytesOf(again), bytesOf(referenceDb()));
  EXPECT_FALSE(fs::exists(estimator::partialPath(again)));
  const estimator::Database db = estimator::Database::load(referenceDb());
  EXPECT_EQ(db.size(), 54u);
  EXPECT_TRUE(db.header.whole());
  EXPECT_EQ(db.header.samplerVersion, estimator::kSamplerVersion);
  for (size_t i = 0; i < db.size(); ++i) {
    EXPECT_EQ(db.sample(i), i / 3);
    EXPECT_EQ(db.level(i), int(i % 3));
  }
  const test::CliResult info = test::runSpt({"db", "info", referenceDb().string(), "--json"});
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_NE(info.out.find("\"records\": 54"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"sampler_version\": 1"), std::string::npos);
  // Running the same build again finds it complete.
  const test::CliResult up = test::runSpt({"db", "build", "--count", "18", "--out", again.string()});
  EXPECT_EQ(up.exitCode, 0);
  EXPECT_NE(up.err.find("up to date"), std::string::npos) << up.err;
}

TEST(DbCli, MergedShardsEqualTheSingleBuildForAnyK) {
  for (int k : {2, 3}) {
    std::vector<std::string> merge = {"-q", "db", "merge", "--out", (dir() / ("merged" + std::to_string(k))).string()};
    for (int i = k - 1; i >= 0; --i) {  // any order on the command line
      const fs::path shard = dir() / ("s" + std::to_string(i) + "of" + std::to_string(k));
      const test::CliResult r = test::runSpt({"-q", "db", "build", "--count", "18", "--batch", "4", "--shard",
                                              std::to_string(i) + "/" + std::to_string(k), "--out", shard.string()});
      ASSERT_EQ(r.exitCode, 0) << r.err;
      merge.push_back(shard.string());
    }
    const test::CliResult m = test::runSpt(merge);
    ASSERT_EQ(m.exitCode, 0) << m.err;
    EXPECT_EQ(bytesOf(merge[4]), bytesOf(referenceDb())) << "K = " << k;
  }
  // A missing shard, a duplicated one, a shard of another database: one line, exit 2.
  test::expectInputError({"db", "merge", "--out", (dir() / "bad").string(), (dir() / "s0of3").string(),
                          (dir() / "s2of3").string()},
                         "uncovered");
  test::expectInputError({"db", "merge", "--out", (dir() / "bad").string(), (dir() / "s0of2").string(),
                          (dir() / "s0of3").string(), (dir() / "s1of2").string()},
                         "overlaps");
  test::expectInputError({"db", "merge", "--out", (dir() / "bad").string(), (dir() / "s0of2").string(),
                          (dir() / "s1of2").string(), referenceDb().string()},
                         "overlaps");
}

TEST(DbCli, ResumesAfterSigkillWithTheSameBytes) {
  const fs::path out = dir() / "killed.sptdb";
  const fs::path partial = estimator::partialPath(out);
  const std::vector<std::string> args = {"-q", "db", "build", "--count", "18", "--batch", "2", "--out", out.string()};
  const pid_t pid = spawnSpt(args);
  // Kill it once at least two batches are checkpointed (a chunk: 20 bytes and 2 samples of 3
  // records), well before the end (6 batches).
  const size_t chunk = 20 + 6 * size_t(6 + estimator::descriptorDesign(estimator::kDefaultDescriptor).bytes());
  const auto t0 = std::chrono::steady_clock::now();
  bool killed = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    std::error_code ec;
    if (fs::exists(partial, ec) && fs::file_size(partial, ec) >= estimator::kHeaderBytes + 2 * chunk) {
      ASSERT_EQ(kill(pid, SIGKILL), 0);
      killed = true;
      break;
    }
    int status;
    if (waitpid(pid, &status, WNOHANG) == pid) break;  // finished too early
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(killed) << "the build ended before it could be killed";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  ASSERT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(partial));
  // Tear the tail as a kill inside a write would: half a chunk of garbage.
  {
    std::ofstream o(partial, std::ios::binary | std::ios::app);
    o << std::string(500, '\x55');
  }
  const test::CliResult r = test::runSpt({"db", "build", "--count", "18", "--batch", "2", "--out", out.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("resumed after"), std::string::npos) << r.err;
  EXPECT_EQ(bytesOf(out), bytesOf(referenceDb()));
  EXPECT_FALSE(fs::exists(partial));
}

TEST(DbCli, CheckpointOfAnotherBuildIsRefused) {
  const fs::path out = dir() / "other.sptdb";
  const fs::path partial = estimator::partialPath(out);
  estimator::DbHeader h;
  h.samplerVersion = estimator::kSamplerVersion;
  h.descriptorId = 1;
  h.descriptorBytes = 10;
  h.imageSize = 128;
  h.levels = 3;
  h.sampleCount = h.endSample = 99;
  const auto bytes = h.encode();
  writeBytes(partial, std::string(bytes.begin(), bytes.end()));
  test::expectInputError({"-q", "db", "build", "--count", "18", "--out", out.string()}, "checkpoint of another build");
  fs::remove(partial);
}

TEST(DbCli, CorruptTruncatedAndWrongVersionFiles) {
  const std::string good = bytesOf(referenceDb());
  const fs::path bad = dir() / "bad.sptdb";
  auto check = [&](const std::string& content, const std::string& needle) {
    writeBytes(bad, content);
    expectDbError({"db", "info", bad.string()}, needle, bad.string());
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  check(flipped, "checksum mismatch");
  check(good.substr(0, good.size() - 100), "truncated");
  check(good + "x", "too long");
  check(good.substr(0, 50), "truncated");
  check("hello, not a database at all, but long enough to hold a header ..." + std::string(200, 'x'), "bad magic");
  std::string version = good;
  version[8] = 7;  // format version 7
  check(version, "rebuild it with `spt db build");
  // Another sampler version: the message gives the exact rebuild command (CRC made valid).
  std::string sampler = good;
  sampler[16] = 9;
  const uint32_t crc = estimator::crc32Of(std::span(reinterpret_cast<const uint8_t*>(sampler.data()), sampler.size() - 12));
  std::memcpy(&sampler[sampler.size() - 4], &crc, 4);
  check(sampler, "sampler version 9");
  check(sampler, "spt db build --count 18 --seed 1 --descriptor");
  expectDbError({"db", "info", (dir() / "missing.sptdb").string()}, "no such database", "missing.sptdb");
  test::expectInputError({"db", "build", "--count", "10", "--shard", "3/3", "--out", bad.string()}, "--shard");
  test::expectInputError({"db", "build", "--count", "10", "--descriptor", "vgg", "--out", bad.string()}, "--descriptor");
}

TEST(DbCli, HeadOfALargerDatabaseEqualsTheSmallerBuild) {
  const fs::path head = dir() / "head6.sptdb";
  const test::CliResult r = test::runSpt({"-q", "db", "head", referenceDb().string(), "--count", "6", "--out", head.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(bytesOf(head), bytesOf(smallDb()));
  ASSERT_EQ(estimator::Database::load(head).size(), 18u);
  // The whole database is its own head; a count beyond it and a shard are refused.
  ASSERT_EQ(test::runSpt({"-q", "db", "head", referenceDb().string(), "--count", "18", "--out", head.string()}).exitCode, 0);
  EXPECT_EQ(bytesOf(head), bytesOf(referenceDb()));
  expectDbError({"db", "head", referenceDb().string(), "--count", "19", "--out", head.string()}, "1..18",
                referenceDb().string());
  const fs::path shard = dir() / "s1of2";  // built by MergedShardsEqualTheSingleBuildForAnyK when it ran
  if (!fs::exists(shard)) {
    ASSERT_EQ(test::runSpt({"-q", "db", "build", "--count", "18", "--shard", "1/2", "--out", shard.string()}).exitCode, 0);
  }
  expectDbError({"db", "head", shard.string(), "--count", "3", "--out", head.string()}, "is a shard", shard.string());
}

TEST(DbCli, QueryWithADatabaseImageFindsItsRecord) {
  const fs::path db = dir() / "q.sptdb";
  fs::copy_file(referenceDb(), db, fs::copy_options::overwrite_existing);
  const test::CliResult ix = test::runSpt({"-q", "db", "index", db.string()});
  ASSERT_EQ(ix.exitCode, 0) << ix.err;
  ASSERT_TRUE(fs::exists(db.string() + ".flann"));
  // Sample 7 at 80 %, rendered by `spt render` in its database window with that window as the
  // statistics window: the very binary the database described.
  const test::CliResult p = test::runSpt({"db", "sample", "7", "--threshold", "0.8"});
  ASSERT_EQ(p.exitCode, 0) << p.err;
  const fs::path params = dir() / "s7.txt", png = dir() / "s7.png";
  writeBytes(params, p.out);
  const estimator::Sample s = estimator::sampleAt(estimator::kDefaultSeed, 7);
  const std::string origin = std::to_string(int64_t(s.window.ox)) + "," + std::to_string(int64_t(s.window.oy));
  const std::string size = std::to_string(estimator::kImageSize) + "x" + std::to_string(estimator::kImageSize);
  const test::CliResult r = test::runSpt({"render", "--params", params.string(), "--origin", origin, "--size", size,
                                          "--stats-origin", origin, "--stats-size", size, "--binary", png.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const test::CliResult q = test::runSpt({"db", "query", "--db", db.string(), "--structure", png.string(), "--k", "3",
                                          "--downsample", "1", "--json"});
  ASSERT_EQ(q.exitCode, 0) << q.err;
  const nlohmann::json j = nlohmann::json::parse(q.out);
  ASSERT_GE(j["matches"].size(), 1u) << q.out;
  const auto& top = j["matches"][0];
  EXPECT_EQ(top["sample"], 7) << q.out;
  EXPECT_EQ(top["level"], 2);
  EXPECT_EQ(top["distance"], 0.0);
  EXPECT_EQ(top["scale"], 1.0);
  EXPECT_EQ(top["params"], p.out);  // the parameter file, threshold 0.8 on line 1
  // An index made for another database is refused, with the command that rebuilds it.
  const fs::path other = dir() / "other_index.sptdb";
  fs::copy_file(smallDb(), other, fs::copy_options::overwrite_existing);
  fs::copy_file(db.string() + ".flann", other.string() + ".flann", fs::copy_options::overwrite_existing);
  test::expectInputError({"db", "query", "--db", other.string(), "--structure", png.string()}, "spt db index");
  writeBytes(other.string() + ".flann", "garbage");
  test::expectInputError({"db", "query", "--db", other.string(), "--structure", png.string()}, "not an spt database index");
}

TEST(DbCli, IndexBuiltOnLoadIsKeptInTheUserCache) {
  // No index beside the database: the first query builds one and keeps it in $XDG_CACHE_HOME/spt,
  // the next one loads it; a damaged cache entry is rebuilt.
  const fs::path db = dir() / "cached.sptdb", cache = dir() / "xdg-cache";
  fs::copy_file(smallDb(), db, fs::copy_options::overwrite_existing);
  fs::remove_all(cache);
  // Mesa keeps its compiled shaders in $XDG_CACHE_HOME/mesa_shader_cache too: keep them where they
  // are (MESA_SHADER_CACHE_DIR names the folder that holds mesa_shader_cache/).
  const bool setMesa = !std::getenv("MESA_SHADER_CACHE_DIR");
  if (setMesa) {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    const char* home = std::getenv("HOME");
    const fs::path base = xdg && *xdg ? fs::path(xdg) : fs::path(home ? home : "/tmp") / ".cache";
    setenv("MESA_SHADER_CACHE_DIR", base.c_str(), 1);
  }
  const char* oldXdg = std::getenv("XDG_CACHE_HOME");
  const std::string savedXdg = oldXdg ? oldXdg : "";
  const bool hadXdg = oldXdg != nullptr;
  struct Restore {
    bool setMesa, hadXdg;
    std::string xdg;
    ~Restore() {
      if (setMesa) unsetenv("MESA_SHADER_CACHE_DIR");
      if (hadXdg) setenv("XDG_CACHE_HOME", xdg.c_str(), 1);
      else unsetenv("XDG_CACHE_HOME");
    }
  } restore{setMesa, hadXdg, savedXdg};
  setenv("XDG_CACHE_HOME", cache.c_str(), 1);
  const fs::path png = dir() / "cached_query.png";
  ASSERT_EQ(test::runSpt({"render", "--preset", "cells/stones_seg_scrop", "--size", "96x96", "--binary", png.string()}).exitCode, 0);
  const std::vector<std::string> query = {"db", "query", "--db", db.string(), "--structure", png.string(), "--k", "2"};
  const test::CliResult first = test::runSpt(query);
  ASSERT_EQ(first.exitCode, 0) << first.err;
  EXPECT_NE(first.err.find("kept in " + (cache / "spt" / "db").string()), std::string::npos) << first.err;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache / "spt" / "db")) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 1u);
  const test::CliResult second = test::runSpt(query);
  ASSERT_EQ(second.exitCode, 0) << second.err;
  EXPECT_EQ(second.err.find("built one"), std::string::npos) << second.err;
  // The same matches (the first line has timings).
  auto matches = [](const std::string& out) { return out.substr(out.find('\n')); };
  EXPECT_EQ(matches(second.out), matches(first.out));
  writeBytes(entries[0], "garbage");
  const test::CliResult third = test::runSpt(query);
  ASSERT_EQ(third.exitCode, 0) << third.err;
  EXPECT_NE(third.err.find("built one"), std::string::npos) << third.err;
  EXPECT_EQ(matches(third.out), matches(first.out));
}

TEST(DbCli, EvalReportsHitRates) {
  const fs::path json = dir() / "eval.json";
  const test::CliResult r = test::runSpt({"-q", "db", "eval", "--db", referenceDb().string(), "--queries", "4", "--k", "5",
                                          "--json", json.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("top-1 hit rate"), std::string::npos) << r.out;
  const std::string j = bytesOf(json);
  for (const char* key : {"\"top1\"", "\"top10\"", "\"tau\"", "\"mean_random\"", "\"per_query\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
}
