#include "engine/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace spt::io {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> g_counter{0};

bool samePath(const fs::path& a, const fs::path& b) {
  std::error_code ec1, ec2;
  if (fs::exists(a, ec1) && fs::exists(b, ec2)) return fs::equivalent(a, b, ec1);
  return fs::weakly_canonical(a, ec1) == fs::weakly_canonical(b, ec2);
}
}  // namespace

void checkWritable(const fs::path& path, const std::vector<fs::path>& inputs) {
  std::error_code ec;
  if (path.empty()) throw IoError("output path is empty");
  if (fs::is_directory(path, ec))
    throw IoError(path.string() + ": is a directory, expected a file path to write");
  for (const fs::path& in : inputs)
    if (!in.empty() && samePath(path, in))
      throw IoError(path.string() + ": refusing to overwrite an input file");
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec))
    throw IoError(path.string() + ": directory '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw IoError(path.string() + ": directory '" + dir.string() + "' is not writable");
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0)
    throw IoError(path.string() + ": file exists and is not writable");
}

void writeAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = path.parent_path() /
                       ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                        std::to_string(g_counter++) + path.extension().string());
  try {
    write(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw IoError(path.string() + ": cannot write (" + ec.message() + ")");
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void writeTextFile(const fs::path& path, const std::string& content) {
  writeAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path.string() + ": cannot open for writing (" + std::strerror(errno) + ")");
    out << content;
    out.flush();
    if (!out) throw IoError(path.string() + ": write failed");
  });
}

std::string readTextFile(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot be read (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path.string() + ": read failed");
  return ss.str();
}

}  // namespace spt::io
