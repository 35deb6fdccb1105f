// PPTBF PRNG and value noise (docs/pptbf-spec.md §3), mirroring engine/pptbf/reference.cpp.
// Needs: the table accessors pptbfPerm, pptbfNoise (pptbf_inputs.glsl).
#ifndef PPTBF_PRNG_GLSL
#define PPTBF_PRNG_GLSL

const float kPiF = 3.14159274;  // π_f (§0)

// §3.2 phi(n) = P[n mod 1024] (equals REF for n >= -10240, defined everywhere).
int phi(int n) { return pptbfPerm(int(uint(n) & 1023u)); }

uint gPrngState;

// §3.3 seed(x, y, z): S = h1 + 32768·h2.
void prngSeed(uint x, uint y, uint z) {
    uint pz = uint(phi(int(z)));
    uint h1 = uint(phi(int(x + uint(phi(int(y + pz))))));
    uint h2 = uint(phi(int(3u * x + uint(phi(int(4u * y + pz))))));
    gPrngState = (h1 % 32768u) + (h2 % 32768u) * 32768u;
}

// §3.4 next(): multiplicative LCG, f32 result in [-1, 1].
float prngNext() {
    gPrngState = gPrngState * 3039177861u;
    precise float r = float(gPrngState);
    precise float v = (r / 4294967296.0) * 2.0 - 1.0;
    return v;
}

// §3.6 u32(v) of a float seed key; negative values: NegativeKeys (0 = Periodic, 1 = Reference).
uint seedKey(float v, int mode) {
    if (v >= 0.0) return v < 4294967040.0 ? uint(v) : 0xFFFFFFFFu;
    if (mode == 1 || !(v > -2147483520.0)) return v > -1.0 ? 0u : 0xFFFFFFFFu;
    return uint(int(floor(v)));
}

// §4.6 u32(trunc(floor(v))): through a signed integer (wraps).
uint cellKey(float v) {
    precise float f = floor(v);
    if (!(abs(f) < 2147483520.0)) return 0u;
    return uint(int(f));
}

// GLSL mix written out (§0): a·(1−t) + b·t.
float mixf(float a, float b, float t) {
    precise float r = (a * (1.0 - t)) + (b * t);
    return r;
}

// §3.5 inoise: RND[(phi(ix) + 3·phi(iy) + 5·phi(0)) mod 1024].
float inoise(int ix, int iy) { return pptbfNoise(int(uint(phi(ix) + 3 * phi(iy) + 5 * phi(0)) & 1023u)); }

// §3.5 cnoise2D: y interpolation first, then x.
float cnoise2D(float x, float y) {
    precise float flx = floor(x);
    precise float fly = floor(y);
    if (!(abs(flx) < 2147483520.0) || !(abs(fly) < 2147483520.0)) return 0.0;
    int ix = int(flx), iy = int(fly);
    precise float fx = x - float(ix);
    precise float fy = y - float(iy);
    precise float sx = (fx * fx) * (3.0 - 2.0 * fx);
    precise float sy = (fy * fy) * (3.0 - 2.0 * fy);
    precise float v0 = mixf(inoise(ix, iy), inoise(ix, iy + 1), sy);
    precise float v1 = mixf(inoise(ix + 1, iy), inoise(ix + 1, iy + 1), sy);
    return mixf(v0, v1, sx);
}

// Euclidean length sqrt((x·x) + (y·y)).
float len2(float x, float y) {
    precise float r = sqrt((x * x) + (y * y));
    return r;
}

// pow(pow(|a|, n) + pow(|b|, n), 1/n) with the exact n = 1, 2 shortcuts of the C++ reference.
float pnorm(float a, float b, float n) {
    precise float aa = abs(a);
    precise float bb = abs(b);
    if (n == 2.0) return len2(aa, bb);
    if (n == 1.0) {
        precise float s = aa + bb;
        return s;
    }
    precise float r = pow(pow(aa, n) + pow(bb, n), 1.0 / n);
    return r;
}

#endif
