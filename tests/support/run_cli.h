#pragma once
// Runs the built `spt` binary as a child process and captures its exit code and output.
#include <string>
#include <vector>

namespace spt::test {

struct CliResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

CliResult runSpt(const std::vector<std::string>& args);

// Number of non-empty lines in s.
int lineCount(const std::string& s);

// Asserts the run failed as bad input: exit 2, exactly one line on stderr mentioning `needle`.
void expectInputError(const std::vector<std::string>& args, const std::string& needle);

}  // namespace spt::test
