// Per-file inputs shared by pptbf.comp and pptbf_cells.comp: binding 0, the uniform block of
// host → uniform constants (§1.2; C++ mirror gpu::Uniforms in engine/pptbf/gpu_layout.h), and
// binding 1, the PRNG/noise/APAVEMENT tables (gpu::Tables).
#ifndef PPTBF_INPUTS_GLSL
#define PPTBF_INPUTS_GLSL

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

#endif
