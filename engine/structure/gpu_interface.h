#pragma once
// The C++ side of the structure shaders: shaders/include/structure_interface.h (the same file the
// shaders include) gives the bindings, constants and push-constant field lists.
#include <cstdint>

namespace spt::structure::gpu {

using uint = uint32_t;
#include "shaders/include/structure_interface.h"

struct ThresholdPush { THRESHOLD_PUSH_FIELDS(SPT_FIELD) };
struct JfaInitPush { JFA_INIT_PUSH_FIELDS(SPT_FIELD) };
struct JfaStepPush { JFA_STEP_PUSH_FIELDS(SPT_FIELD) };
struct JfaResolvePush { JFA_RESOLVE_PUSH_FIELDS(SPT_FIELD) };
struct GuidancePush { GUIDANCE_PUSH_FIELDS(SPT_FIELD) };
static_assert(sizeof(ThresholdPush) == 36 && sizeof(JfaInitPush) == 8 && sizeof(JfaStepPush) == 16 &&
              sizeof(JfaResolvePush) == 12 && sizeof(GuidancePush) == 84);

}  // namespace spt::structure::gpu
