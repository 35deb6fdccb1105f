#version 460
// PPTBF field of one window (pptbf-spec.md §2–§7.1), one invocation per pixel, 8×8 work groups.
// The math lives in shaders/include/pptbf_*.glsl, mirroring engine/pptbf/reference.cpp; the C++
// structs matching these blocks are in engine/pptbf/gpu_layout.h.
//
// Bindings (set 0):
//   0  uniform  PptbfUniforms (std140)   per-file constants (host → uniform conversions, §1.2)
//   1  storage  PptbfTables   (std430)   P[1024] i32, RND[1024] f32, APAVEMENT SX, SY, DX0, DY0 [81] f32
//   2  storage  PptbfBlocks   (std430)   vec4 blocks[]: plane.h block table, 2 vec4 per entry,
//                                        column entries first, row entries from pc.rowBase
//   3  storage  FieldOut      (std430)   float value[] (vv), index i + j·width, j = 0 bottom row
//   4  storage  LabelOut      (std430)   float label[] (ℓ in [0, 1], §7.1), same indexing
// Push constants: window size, tile offset (the dispatch covers pixels tileOffset + gid), plane
// constants (oxl, oyl, scale, rowBase, periodX, periodY).
#extension GL_GOOGLE_include_directive : require

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(std140, set = 0, binding = 0) uniform PptbfUniforms {
    int tiling; int base; float psub; int D;
    int Nx; int nrelax; float randx; float randy;
    float jitter; float zoom; float cosA; float sinA;
    float rescalex; float A0; float Gt; float Ft;
    int shape; float footprint; float expFoot; float dalpha;
    float larp; float wnorm; float wsmooth; float wblend;
    float sigwcell; float expSig; int mixture; float fnorm;
    float correl; float pow2aniso; int jmin; int jmax;
    float sigcos; float sigcosvar; int freq; float cosPhase;
    float sinPhase; float thickExp; float curvature; float orientation;
    int negativeKeys; int pad0; int pad1; int pad2;
} u;

layout(std430, set = 0, binding = 1) readonly buffer PptbfTables {
    int pptbfPerm[1024];
    float pptbfNoise[1024];
    float pptbfApavSX[81];
    float pptbfApavSY[81];
    float pptbfApavDX0[81];
    float pptbfApavDY0[81];
};

layout(std430, set = 0, binding = 2) readonly buffer PptbfBlocks { vec4 pptbfBlocks[]; };
layout(std430, set = 0, binding = 3) writeonly buffer FieldOut { float fieldOut[]; };
layout(std430, set = 0, binding = 4) writeonly buffer LabelOut { float labelOut[]; };

layout(push_constant) uniform PptbfPush {
    int width; int height;    // whole window, output pixels
    int tileX; int tileY;     // pixel offset of this dispatch inside the window
    int tileW; int tileH;     // size of this dispatch (pixels outside are skipped)
    float oxl; float oyl;     // plane.h: f32(ox − bx0·B), f32(oy − by0·B)
    float scale;              // f32(window scale)
    int rowBase;              // index of the first row entry in pptbfBlocks (= number of columns)
    float periodX; float periodY;
} pc;

#include "pptbf_prng.glsl"
#include "pptbf_point_process.glsl"
#include "pptbf_window.glsl"
#include "pptbf_feature.glsl"
#include "pptbf_eval.glsl"

void main() {
    ivec2 g = ivec2(gl_GlobalInvocationID.xy);
    if (g.x >= pc.tileW || g.y >= pc.tileH) return;
    int i = pc.tileX + g.x, j = pc.tileY + g.y;
    if (i >= pc.width || j >= pc.height) return;
    vec2 q = modelCoordinates(i, j);
    vec2 r = pptbf(q.x, q.y);
    uint idx = uint(i) + uint(j) * uint(pc.width);
    fieldOut[idx] = r.x;
    labelOut[idx] = r.y;
}
