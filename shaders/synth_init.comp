#version 450
// Structure-guided block initialization at the coarsest level: each block of B×B pixels (aligned
// on absolute multiples of B) takes the exemplar position, among `candidates` hashed from
// (seed, level, block index), whose exemplar guidance best matches the target guidance
// (Σ χ·w·((Δcode)² + λ·[labels differ]) over the block); ties: the first. One thread per block.
#extension GL_GOOGLE_include_directive : require
#include "synth_common.glsl"

layout(local_size_x = kSynthInitGroup) in;
layout(std430, set = 0, binding = kInitBindingState) writeonly buffer State { ivec2 state[]; };
// Read-only inputs as uniform texel buffers (R32_UINT; see synth_correct.comp):
// eguide: code | label << 16 (int16 each); tguide: vec4 per pixel (float bits; x, y, z used).
layout(set = 0, binding = kInitBindingEGuide) uniform usamplerBuffer eguide;
layout(set = 0, binding = kInitBindingTGuide) uniform usamplerBuffer tguide;
layout(push_constant) uniform Push { SYNTH_INIT_PUSH_FIELDS(SPT_FIELD) } pc;

void main() {
  int nbx = pc.size.x / pc.block, nby = pc.size.y / pc.block;
  int id = int(gl_GlobalInvocationID.x);
  if (id >= nbx * nby) return;
  ivec2 b0 = pc.origin + pc.block * ivec2(id % nbx, id / nbx);
  ivec2 bi = ivec2(synthFloorDiv(b0.x, pc.block), synthFloorDiv(b0.y, pc.block));
  // Candidates whose whole block lies in the valid region (strict), else in the exemplar.
  ivec2 lo = pc.strict != 0 ? pc.validLo : ivec2(0), hi = pc.strict != 0 ? pc.validHi : pc.exSize - 1;
  ivec2 range = max(hi - lo + 1 - pc.spacing * (pc.block - 1), ivec2(1));
  int base = pc.level * pc.exSize.x * pc.exSize.y;
  ivec2 best = ivec2(0);
  uint bestCost = 0xffffffffu;
  for (int c = 0; c < pc.candidates; ++c) {
    uint h = synthHash(pc.seed, (kSaltInit << 16) | uint(c), pc.level, bi);
    ivec2 u = lo + ivec2(int(h % uint(range.x)), int(synthMix(h) % uint(range.y)));
    uint cost = 0u;
    for (int y = 0; y < pc.block; ++y)
      for (int x = 0; x < pc.block; ++x) {
        int ti = 4 * synthRectIndex(b0 + ivec2(x, y), pc.origin, pc.size);
        int w = synthChi(uintBitsToFloat(texelFetch(tguide, ti + 2).r)) * pc.guidanceQ;
        if (w == 0) continue;
        vec2 tg = uintBitsToFloat(uvec2(texelFetch(tguide, ti).r, texelFetch(tguide, ti + 1).r));
        ivec2 e = clamp(u + pc.spacing * ivec2(x, y), ivec2(0), pc.exSize - 1);
        int ew = int(texelFetch(eguide, base + e.y * pc.exSize.x + e.x).r);
        ivec2 eg = ivec2(bitfieldExtract(ew, 0, 16), bitfieldExtract(ew, 16, 16));
        cost += synthGuideTerm(synthCode(tg.x), synthLabel(tg.y), w, eg.x, eg.y, pc.lambdaQ);
      }
    if (cost < bestCost) { bestCost = cost; best = u; }
  }
  for (int y = 0; y < pc.block; ++y)
    for (int x = 0; x < pc.block; ++x)
      state[synthRectIndex(b0 + ivec2(x, y), pc.origin, pc.size)] =
          clamp(best + pc.spacing * ivec2(x, y), lo, hi);
}
