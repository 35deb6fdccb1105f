#pragma once
// Shared pieces of `spt db ...` (cmd_db.cpp: build, merge, info; cmd_db_query.cpp: index, query,
// eval).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "app/spt/cli_common.h"

namespace spt::cli {

// Runs `body`, turning the estimator's DbError into a one-line input error (exit 2).
void dbGuard(const std::function<void()>& body);
// `path`, or the default database (estimator/default_db.h) when empty; a missing default database
// is reported with the command that builds it.
std::string databaseOrDefault(const std::string& path);

// Progress with rate and ETA on stderr: a redrawn bar on a terminal, else a line every
// `lineSeconds` (batch logs, e.g. Slurm's), nothing when quiet.
class RateProgress {
 public:
  RateProgress(std::string label, std::string unit, bool quiet, double lineSeconds = 30.0);
  ~RateProgress();
  // `done` of `total`; the rate counts from the first call's `done` (resumed work is not timed).
  void update(uint64_t done, uint64_t total);
  void finish();

 private:
  std::string label_, unit_;
  bool quiet_, tty_, started_ = false, drawn_ = false;
  double lineSeconds_;
  uint64_t startDone_ = 0, lastDone_ = 0, lastTotal_ = 0;
  std::chrono::steady_clock::time_point t0_, lastDraw_;
  void draw(bool force);
};

void addDbQueryCommands(CLI::App& db, Globals& g);
void addDbBenchCommand(CLI::App& db, Globals& g);
void addDbSheetCommand(CLI::App& db, Globals& g);

}  // namespace spt::cli
