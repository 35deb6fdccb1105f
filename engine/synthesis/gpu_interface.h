#pragma once
// The C++ side of the synthesis shaders: shaders/include/synth_interface.h (the same file the
// shaders include) gives the bindings, constants and push-constant field lists.
#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>

namespace spt::synthesis::gpu {

using uint = uint32_t;
using ivec2 = glm::ivec2;
#include "shaders/include/synth_interface.h"

struct InitPush { SYNTH_INIT_PUSH_FIELDS(SPT_FIELD) };
struct UpsamplePush { SYNTH_UPSAMPLE_PUSH_FIELDS(SPT_FIELD) };
struct CorrectPush { SYNTH_CORRECT_PUSH_FIELDS(SPT_FIELD) };
struct CommitPush { SYNTH_COMMIT_PUSH_FIELDS(SPT_FIELD) };
struct LookupPush { SYNTH_LOOKUP_PUSH_FIELDS(SPT_FIELD) };
struct PackPush { SYNTH_PACK_PUSH_FIELDS(SPT_FIELD) };
// std430 offsets: the ivec2 members come first, so glm's 4-byte alignment gives the same layout.
static_assert(offsetof(InitPush, level) == 40 && sizeof(InitPush) == 72);
static_assert(offsetof(UpsamplePush, level) == 56 && sizeof(UpsamplePush) == 80);
static_assert(offsetof(CorrectPush, level) == 64 && sizeof(CorrectPush) == 120);
static_assert(sizeof(CommitPush) == 40 && sizeof(LookupPush) == 44 && sizeof(PackPush) == 32);

}  // namespace spt::synthesis::gpu
