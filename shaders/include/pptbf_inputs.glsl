// Per-file inputs shared by pptbf.comp, pptbf_cells.comp and pptbf_borders.comp: the uniform
// block of host → uniform constants (§1.2; fields in pptbf_interface.h, C++ gpu::Uniforms), and
// the PRNG/noise/APAVEMENT tables (gpu::Tables).
#ifndef PPTBF_INPUTS_GLSL
#define PPTBF_INPUTS_GLSL

#include "pptbf_interface.h"

#ifdef PPTBF_BATCH
// Many windows, each with its own parameter set (pptbf_batch.comp): the sets in a storage
// buffer, the invocation's own copied to `u` by main() before anything reads it.
struct PptbfUniformsT { PPTBF_UNIFORM_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kPptbfBindingUniforms) readonly buffer PptbfBatchUniforms {
    PptbfUniformsT pptbfBatchUniforms[];
};
PptbfUniformsT u;
#else
layout(std140, set = 0, binding = kPptbfBindingUniforms) uniform PptbfUniforms { PPTBF_UNIFORM_FIELDS(SPT_FIELD) } u;
#endif

// The tables as 32-bit words (gpu::Tables): P[1024] i32 at 0, RND[1024] f32 at 1024, then the
// APAVEMENT SX, SY, DX0, DY0 [81] f32 at 2048 + 81·t. A uniform texel buffer, not a storage
// buffer: on lavapipe a texel fetch is one vector gather, a storage-buffer load a per-lane loop.
layout(set = 0, binding = kPptbfBindingTables) uniform usamplerBuffer pptbfTables;

int pptbfPerm(int i) { return int(texelFetch(pptbfTables, i).x); }
float pptbfNoise(int i) { return uintBitsToFloat(texelFetch(pptbfTables, 1024 + i).x); }
// t: 0 SX, 1 SY, 2 DX0, 3 DY0.
float pptbfApav(int t, int i) { return uintBitsToFloat(texelFetch(pptbfTables, 2048 + 81 * t + i).x); }

// Per-file switches of the evaluation. A shader may define them first as specialization
// constants (pptbf.comp) so that a variant compiles only the branches its file takes: on
// lavapipe every branch runs both of its sides, masked. By default they read the uniforms.
#ifndef PPTBF_CELLULAR
#define PPTBF_CELLULAR true            // the cellular window may be on (u.wblend decides)
#endif
#ifndef PPTBF_MIXTURE
#define PPTBF_MIXTURE u.mixture
#endif
#ifndef PPTBF_SHAPE
#define PPTBF_SHAPE u.shape
#endif
#ifndef PPTBF_WNORM
#define PPTBF_WNORM u.wnorm
#endif
#ifndef PPTBF_FNORM
#define PPTBF_FNORM u.fnorm
#endif
#ifndef PPTBF_FREQ_NONZERO
#define PPTBF_FREQ_NONZERO (u.freq != 0)
#endif

#endif
