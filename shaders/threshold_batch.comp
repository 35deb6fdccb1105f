#version 460
// Binary slices of a batch: binary = field > T, with T the raw threshold pptbf_stats.comp found
// for the slice (one dispatch per (request, threshold); engine/pptbf/threshold_stats_pass.h).
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = 64) in;

struct Stats { PPTBF_STATS_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kThresholdBatchBindingField) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = kThresholdBatchBindingStats) readonly buffer StatsIn { Stats stats[]; };
layout(std430, set = 0, binding = kThresholdBatchBindingBinary) writeonly buffer BinaryOut { uint binary[]; };
layout(push_constant) uniform Push { PPTBF_THRESHOLD_BATCH_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
    uint k = gl_GlobalInvocationID.x;
    if (k >= pc.count) return;
    binary[pc.binaryOffset + k] = field[pc.fieldOffset + k] > stats[pc.statsIndex].raw ? 1u : 0u;
}
