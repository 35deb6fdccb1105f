#version 460
// REF's normalization and percentile threshold (docs/pptbf-spec.md §7.2, docs/pptbf-spec.md) of field
// slices, equal to the host's computeThresholdStats + rawThreshold (engine/pptbf/normalize.cpp,
// engine/structure/threshold_reference.cpp) wherever f32 division is IEEE (lavapipe; tested):
// the maximum and the histogram counts are order-free (parallel), the ×255 sum is REF's
// sequential f32 sum in index order, and each bin's f32 accumulator, which only ever adds the
// same increment 1/(W·H), is rebuilt from its count by the same additions. The sequential parts
// run chunk by chunk over several dispatches (llvmpipe stops a loop nest after 65535
// iterations); phases and layouts: shaders/include/pptbf_interface.h.
#extension GL_GOOGLE_include_directive : require

#include "pptbf_interface.h"

layout(local_size_x = kStatsGroupSize) in;

struct Request { PPTBF_STATS_REQUEST_FIELDS(SPT_FIELD) };
struct State { PPTBF_STATS_STATE_FIELDS(SPT_FIELD) };
struct Stats { PPTBF_STATS_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kStatsBindingField) readonly buffer Field { float field[]; };
layout(std430, set = 0, binding = kStatsBindingRequests) readonly buffer Requests { Request requests[]; };
layout(std430, set = 0, binding = kStatsBindingOut) writeonly buffer Out { Stats stats[]; };
layout(std430, set = 0, binding = kStatsBindingState) buffer States { State states[]; };
layout(std430, set = 0, binding = kStatsBindingBins) buffer Bins { uint binCount[]; };  // then the accumulators
layout(push_constant) uniform StatsPush { PPTBF_STATS_PUSH_FIELDS(SPT_FIELD) } pc;

shared float sMax[kStatsGroupSize];
shared bool sHave[kStatsGroupSize];
shared uint sBins[kStatsBins];

bool valid(float v) { return !isnan(v) && !isinf(v); }
// §7.2 step 3: f / fmax, then ·255 (two f32 roundings, as REF).
float scaled(float v, float fmax) {
    precise float f = (v / fmax) * 255.0;
    return f;
}
// §7.2 step 6: piecewise-linear remap min → 0, avg → 0.5, max → 1.
float remap(float v, float mn, float avg, float mx) {
    precise float r;
    if (v < avg) r = ((v - mn) / (avg - mn)) * 0.5;
    else r = ((v - avg) / (mx - avg)) * 0.5 + 0.5;
    return r;
}
bool binaryAt(float v, State s, float rangea) {
    float f = scaled(v, s.fmax);
    if (!valid(f)) return f > rangea;  // step 9: invalid values compare raw (NaN → false)
    return remap(f, s.min, s.avg, s.max) > rangea;
}
// Order-preserving int keys of finite floats (−0 and +0 share +0's), as threshold_reference.cpp.
int floatKey(float f) {
    int b = floatBitsToInt(f);
    return b >= 0 ? b : -(b & 0x7FFFFFFF);
}
float keyFloat(int k) { return k >= 0 ? intBitsToFloat(k) : intBitsToFloat((-k) | int(0x80000000)); }
uint accWord(int r, int b) { return uint(pc.requests * kStatsBins + r * kStatsBins + b); }

// Step 2: the maximum of the valid values (work group = request).
void phaseMax(int r) {
    Request q = requests[r];
    uint lane = gl_LocalInvocationID.x;
    float m = 0.0;
    bool have = false;
    for (uint k = lane; k < q.count; k += uint(kStatsGroupSize)) {
        float v = field[q.offset + k];
        if (!valid(v)) continue;
        if (!have || v > m) m = v;
        have = true;
    }
    sMax[lane] = m;
    sHave[lane] = have;
    barrier();
    if (lane != 0u) return;
    float fmax = 1.0;
    bool any = false;
    for (int l = 0; l < kStatsGroupSize; ++l)
        if (sHave[l] && (!any || sMax[l] > fmax)) {
            fmax = sMax[l];
            any = true;
        }
    if (!any || !(fmax > 0.0)) fmax = 1.0;  // REF would divide by 0 (all NaN)
    State s;
    s.fmax = fmax;
    s.sum = 0.0;
    s.min = 0.0;
    s.max = 0.0;
    s.count = 0;
    s.avg = 0.0;
    s.pad0 = 0;
    s.pad1 = 0;
    states[r] = s;
}

// Step 5: statistics of the ×255 values, the sequential f32 sum in index order, one chunk.
void phaseSum(int r) {
    Request q = requests[r];
    State s = states[r];
    uint k0 = pc.chunk * kStatsChunk;
    if (k0 >= q.count) return;
    uint k1 = min(q.count, k0 + kStatsChunk);
    precise float sum = s.sum;
    for (uint k = k0; k < k1; ++k) {
        float f = scaled(field[q.offset + k], s.fmax);
        if (!valid(f)) continue;
        sum = sum + f;
        if (s.count == 0) {
            s.min = f;
            s.max = f;
        } else {
            if (f < s.min) s.min = f;
            if (f > s.max) s.max = f;
        }
        ++s.count;
    }
    s.sum = sum;
    states[r] = s;
}

// Step 7: the 100-bin histogram of v' (counts; work group = request).
void phaseHistogram(int r) {
    Request q = requests[r];
    State s = states[r];
    precise float avg = s.count > 0 ? s.sum / float(s.count) : 0.0;
    s.avg = avg;
    uint lane = gl_LocalInvocationID.x;
    if (lane < uint(kStatsBins)) sBins[lane] = 0u;
    barrier();
    for (uint k = lane; k < q.count; k += uint(kStatsGroupSize)) {
        float f = scaled(field[q.offset + k], s.fmax);
        if (!valid(f)) continue;
        float v = remap(f, s.min, s.avg, s.max);
        int b = isnan(v) ? 0 : int(float(kStatsBins) * v);  // NaN remap (min = avg) → bin 0
        b = clamp(b, 0, kStatsBins - 1);
        atomicAdd(sBins[b], 1u);
    }
    barrier();
    if (lane < uint(kStatsBins)) {
        binCount[r * kStatsBins + int(lane)] = sBins[lane];
        if (pc.chunk == 0u) binCount[accWord(r, int(lane))] = floatBitsToUint(0.0);
    }
    if (lane == 0u) states[r] = s;
}

// Each bin's f32 accumulator: the increment 1/(W·H) added count times, one chunk.
void phaseBins(int r, int b) {
    Request q = requests[r];
    uint n = binCount[r * kStatsBins + b];
    uint c0 = pc.chunk * kStatsChunk;
    if (c0 >= n) return;
    uint c1 = min(n, c0 + kStatsChunk);
    precise float inc = 1.0 / float(q.count);
    precise float acc = uintBitsToFloat(binCount[accWord(r, b)]);
    for (uint c = c0; c < c1; ++c) acc = acc + inc;
    binCount[accWord(r, b)] = floatBitsToUint(acc);
}

// Step 8: the percentile search for 1 − t, and the raw threshold.
void phasePercentile(int r, int t) {
    Request q = requests[r];
    if (t >= q.thresholds) return;
    State s = states[r];
    float threshold = t == 0 ? q.t0 : t == 1 ? q.t1 : t == 2 ? q.t2 : q.t3;
    precise float percent = 1.0 - threshold;
    precise float acc = 0.0;
    int i = 0;
    while (i < kStatsBins && acc < percent) {
        acc = acc + uintBitsToFloat(binCount[accWord(r, i)]);
        ++i;
    }
    precise float ratio = 0.0;
    precise float rangea;
    if (q.exact == 0) {
        // REF interpolates with the bin after the crossing one; h[100] is an empty bin.
        float hn = i < kStatsBins ? uintBitsToFloat(binCount[accWord(r, i)]) : 0.0;
        if (hn > 0.0) ratio = (percent - (acc - hn)) / hn;
        rangea = float(i - 1) / 100.0 + ratio / 100.0;
    } else {
        int j = i - 1;
        float hj = j >= 0 ? uintBitsToFloat(binCount[accWord(r, j)]) : 0.0;
        if (j >= 0 && hj > 0.0) ratio = (percent - (acc - hj)) / hj;
        rangea = float(j) / 100.0 + ratio / 100.0;
    }
    // The raw threshold: the largest float whose binary is background (bisection on the keys).
    const float lowest = -3.40282347e38, highest = 3.40282347e38;
    float raw;
    if (binaryAt(lowest, s, rangea)) {
        raw = uintBitsToFloat(0xFF800000u);  // −inf
    } else if (!binaryAt(highest, s, rangea)) {
        raw = highest;
    } else {
        int lo = floatKey(lowest), hi = floatKey(highest);
        while (uint(hi) - uint(lo) > 1u) {
            int mid = lo + int((uint(hi) - uint(lo)) / 2u);
            if (binaryAt(keyFloat(mid), s, rangea)) hi = mid;
            else lo = mid;
        }
        raw = keyFloat(lo);
    }
    Stats o;
    o.fmax = s.fmax;
    o.min = s.min;
    o.avg = s.avg;
    o.max = s.max;
    o.rangea = rangea;
    o.validCount = s.count;
    o.raw = raw;
    o.pad = 0.0;
    stats[r * kStatsThresholds + t] = o;
}

void main() {
    if (pc.phase == kStatsPhaseMax || pc.phase == kStatsPhaseHistogram) {
        int r = int(gl_WorkGroupID.x);
        if (pc.phase == kStatsPhaseMax) phaseMax(r);
        else phaseHistogram(r);
        return;
    }
    // One lane per item, the first kStatsLanes lanes of each group.
    if (gl_LocalInvocationID.x >= uint(kStatsLanes)) return;
    int n = int(gl_WorkGroupID.x) * kStatsLanes + int(gl_LocalInvocationID.x);
    if (pc.phase == kStatsPhaseSum) {
        if (n < pc.requests) phaseSum(n);
    } else if (pc.phase == kStatsPhaseBins) {
        if (n < pc.requests * kStatsBins) phaseBins(n / kStatsBins, n % kStatsBins);
    } else if (n < pc.requests * kStatsThresholds) {
        phasePercentile(n / kStatsThresholds, n % kStatsThresholds);
    }
}
