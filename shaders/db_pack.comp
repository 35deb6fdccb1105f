#version 460
// Structure database: field slices → bit-packed binary images (binary = field > T, the raw
// threshold pptbf_stats.comp found for the slice, as threshold_batch.comp), one word per
// invocation. Layouts: shaders/include/db_interface.h.
#extension GL_GOOGLE_include_directive : require

#include "db_interface.h"
#include "pptbf_interface.h"

layout(local_size_x = kDbGroupSize) in;

struct Stats { PPTBF_STATS_FIELDS(SPT_FIELD) };
struct PackJob { DB_PACK_JOB_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kPackBindingField) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = kPackBindingStats) readonly buffer StatsIn { Stats stats[]; };
layout(std430, set = 0, binding = kPackBindingJobs) readonly buffer Jobs { PackJob jobs[]; };
layout(std430, set = 0, binding = kPackBindingBits) writeonly buffer Bits { uint bits[]; };
layout(push_constant) uniform Push { DB_PACK_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
    uint gid = gl_GlobalInvocationID.x;
    uint j = gid / uint(pc.wordsPerJob), w = gid % uint(pc.wordsPerJob);
    if (j >= uint(pc.jobs)) return;
    PackJob job = jobs[j];
    if (w >= uint(job.stride * job.height)) return;
    int y = int(w) / job.stride, x0 = (int(w) % job.stride) * 32;
    float T = stats[job.statsIndex].raw;
    uint word = 0u;
    int n = min(32, job.width - x0);
    for (int b = 0; b < n; ++b)
        if (field[job.fieldOffset + uint(y * job.width + x0 + b)] > T) word |= 1u << uint(b);
    bits[job.bitsOffset + w] = word;
}
