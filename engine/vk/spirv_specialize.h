#pragma once
// Specialized SPIR-V: a shader's specialization constants frozen to one variant's values and
// the module optimized by SPIRV-Tools (dead branches, functions and code removed, constants
// folded) before the driver sees it. Why: lavapipe translates and optimizes the whole module at
// every vkCreateComputePipelines, cache hit or not; the specialized module of a pptbf variant is
// a third of the size and its pipeline is made 2–10× faster (docs/performance.md, "Pipeline
// creation"). The same pixels: the passes keep IEEE semantics and the NoContraction decorations.
//
// Results are kept on disk (cacheDir/spirv/, one file per shader, SPIR-V, values and optimizer
// version), written atomically; a missing, unreadable or corrupt file is made again.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace spt::vk {

// `words` with the spec constants of IDs 0..n−1 set to `values` (32-bit patterns, as
// VkSpecializationInfo gives them; a bool is 0 or 1) and frozen, then optimized for performance.
// Throws std::runtime_error if SPIRV-Tools refuses the module.
std::vector<uint32_t> specializeSpirv(std::span<const uint32_t> words, const std::vector<uint32_t>& values);

struct SpecializedSpirv {
  std::vector<uint32_t> words;
  bool fromDisk = false;  // read from the cache folder, not optimized now
};
// specializeSpirv through the disk cache under `cacheDir` ("" = no disk cache). `name` only
// names the file.
SpecializedSpirv specializedSpirv(const std::string& cacheDir, const std::string& name,
                                  std::span<const uint32_t> words, const std::vector<uint32_t>& values);

// The cache file's path for (name, words, values) under cacheDir (tests).
std::string specializedSpirvPath(const std::string& cacheDir, const std::string& name,
                                 std::span<const uint32_t> words, const std::vector<uint32_t>& values);

// Whether pipelines are made from specialized SPIR-V: yes unless SPT_SPIRV_OPT=0 (A/B checks).
bool spirvSpecializationEnabled();

}  // namespace spt::vk
