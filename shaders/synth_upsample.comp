#version 450
// Upsample + jitter (Lefebvre–Hoppe 2005 §3.1–3.2). Child p of parent ⌊p/2⌋ gets
// S[⌊p/2⌋] + spacing·(p mod 2); then the jitter ⌊spacing·r·H(p) + ½⌋, H ∈ [−1, 1]² hashed from
// (seed, level, p). upsample = 0: jitter only, src = dst allowed.
// Strict (the valid region, synth_interface.h): a parent in its level's valid region (margin
// 2·2^(k+1)) gives children inside this level's (margin 2·2^k) with their coherent offsets kept,
// and an axis whose jitter would leave the region is not jittered; nothing is clamped. Else
// (recipes from before) the result is clamped to the exemplar.
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = kSynthGroup2D, local_size_y = kSynthGroup2D) in;
layout(std430, set = 0, binding = kUpsampleBindingSrc) readonly buffer Src { ivec2 src[]; };
layout(std430, set = 0, binding = kUpsampleBindingDst) writeonly buffer Dst { ivec2 dst[]; };
layout(push_constant) uniform Push { SYNTH_UPSAMPLE_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  ivec2 g = ivec2(gl_GlobalInvocationID.xy);
  if (g.x >= pc.size.x || g.y >= pc.size.y) return;
  ivec2 p = pc.origin + g;
  ivec2 u;
  if (pc.upsample != 0) {
    ivec2 parent = p >> 1;
    u = src[synthRectIndex(parent, pc.srcOrigin, pc.srcSize)] + pc.spacing * (p - 2 * parent);
  } else {
    u = src[synthRectIndex(p, pc.srcOrigin, pc.srcSize)];
  }
  if (pc.jitterQ > 0) {
    uint h = synthHash(pc.seed, kSaltJitter, pc.level, p);
    ivec2 hq = ivec2(int(h % 2001u) - 1000, int(synthMix(h) % 2001u) - 1000);
    ivec2 j = u + ivec2(synthFloorDiv(pc.spacing * pc.jitterQ * hq.x + 500000, 1000000),
                        synthFloorDiv(pc.spacing * pc.jitterQ * hq.y + 500000, 1000000));
    if (pc.strict != 0) {
      if (j.x >= pc.validLo.x && j.x <= pc.validHi.x) u.x = j.x;
      if (j.y >= pc.validLo.y && j.y <= pc.validHi.y) u.y = j.y;
    } else {
      u = j;
    }
  }
  dst[g.y * pc.size.x + g.x] = pc.strict != 0 ? clamp(u, pc.validLo, pc.validHi) : clamp(u, ivec2(0), pc.exSize - 1);
}
