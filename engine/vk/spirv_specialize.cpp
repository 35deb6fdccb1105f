#include "engine/vk/spirv_specialize.h"

#include <spirv-tools/libspirv.h>
#include <spirv-tools/optimizer.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <unordered_map>

#include "engine/vk/cache_file.h"

namespace spt::vk {
namespace {
constexpr uint32_t kSpirvMagic = 0x07230203u;

// FNV-1a 64 over the optimizer's version, the values and the SPIR-V: the cache file's name.
uint64_t cacheHash(std::span<const uint32_t> words, const std::vector<uint32_t>& values) {
  uint64_t h = 0xcbf29ce484222325ull;
  auto byte = [&h](uint32_t b) { h = (h ^ (b & 0xFF)) * 0x100000001b3ull; };
  auto word = [&byte](uint32_t w) {
    for (int b = 0; b < 4; ++b) byte(w >> (8 * b));
  };
  for (const char* c = spvSoftwareVersionDetailsString(); *c; ++c) byte(uint32_t(uint8_t(*c)));
  word(uint32_t(values.size()));
  for (uint32_t v : values) word(v);
  for (uint32_t w : words) word(w);
  return h;
}

bool readSpirv(const std::string& path, std::vector<uint32_t>& out) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamsize n = in.tellg();
  if (n < 20 || n % 4 != 0) return false;
  out.resize(size_t(n) / 4);
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(out.data()), n)) return false;
  return out[0] == kSpirvMagic;
}

}  // namespace

std::vector<uint32_t> specializeSpirv(std::span<const uint32_t> words, const std::vector<uint32_t>& values) {
  spvtools::Optimizer opt(SPV_ENV_VULKAN_1_2);
  std::string messages;
  opt.SetMessageConsumer([&messages](spv_message_level_t level, const char*, const spv_position_t&, const char* m) {
    if (level <= SPV_MSG_ERROR) messages += std::string(m) + "; ";
  });
  std::unordered_map<uint32_t, std::vector<uint32_t>> byId;
  for (size_t i = 0; i < values.size(); ++i) byId[uint32_t(i)] = {values[i]};
  opt.RegisterPass(spvtools::CreateSetSpecConstantDefaultValuePass(byId));
  opt.RegisterPass(spvtools::CreateFreezeSpecConstantValuePass());
  opt.RegisterPerformancePasses();
  spvtools::OptimizerOptions options;
  options.set_run_validator(false);  // glslang's output, validated at build time by glslang
  std::vector<uint32_t> out;
  if (!opt.Run(words.data(), words.size(), &out, options) || out.empty())
    throw std::runtime_error("SPIRV-Tools could not specialize the shader: " + messages);
  return out;
}

std::string specializedSpirvPath(const std::string& cacheDir, const std::string& name,
                                 std::span<const uint32_t> words, const std::vector<uint32_t>& values) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)cacheHash(words, values));
  return cacheDir + "/spirv/" + name + "-" + hash + ".spv";
}

SpecializedSpirv specializedSpirv(const std::string& cacheDir, const std::string& name,
                                  std::span<const uint32_t> words, const std::vector<uint32_t>& values) {
  SpecializedSpirv r;
  const std::string path = cacheDir.empty() ? "" : specializedSpirvPath(cacheDir, name, words, values);
  if (!path.empty() && readSpirv(path, r.words)) {
    r.fromDisk = true;
    return r;
  }
  r.words = specializeSpirv(words, values);
  if (!path.empty()) writeCacheFile(path, r.words.data(), r.words.size() * sizeof(uint32_t));
  return r;
}

bool spirvSpecializationEnabled() {
  static const bool enabled = [] {
    const char* v = std::getenv("SPT_SPIRV_OPT");
    return !(v && std::string(v) == "0");
  }();
  return enabled;
}

}  // namespace spt::vk
