#pragma once
// Embedded SPIR-V of every shaders/*.comp, compiled by glslang at build time.
#include <cstdint>
#include <span>
#include <string_view>

namespace spt::shaders {
// Words of the compiled shader `name` (file name without .comp); throws if there is none.
std::span<const uint32_t> spirv(std::string_view name);
}  // namespace spt::shaders
