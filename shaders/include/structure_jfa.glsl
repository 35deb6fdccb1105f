// Jump flood helpers, mirrored by engine/structure/jfa_reference.{h,cpp} (same names).
// A seed is a pixel packed as x | y << 16 (grids up to 32768²); kJfaNoSeed = none found yet.
#ifndef STRUCTURE_JFA_GLSL
#define STRUCTURE_JFA_GLSL

const uint kJfaNoSeed = 0xFFFFFFFFu;

uint jfaPack(int i, int j) { return uint(i) | (uint(j) << 16); }
int jfaSeedX(uint seed) { return int(seed & 0xFFFFu); }
int jfaSeedY(uint seed) { return int(seed >> 16); }

uint jfaSquaredDistance(uint seed, int i, int j) {
  int dx = jfaSeedX(seed) - i, dy = jfaSeedY(seed) - j;
  return uint(dx * dx) + uint(dy * dy);
}

uint jfaInit() { return kJfaNoSeed; }

// Signed distance of pixel (i, j) from its seed: exactly ±clamp when d² ≥ clamp² or no seed.
float jfaResolve(bool foreground, uint seed, int i, int j, int clamp) {
  float d = float(clamp);
  if (seed != kJfaNoSeed) {
    uint d2 = jfaSquaredDistance(seed, i, j);
    if (d2 < uint(clamp) * uint(clamp)) d = sqrt(float(d2));
  }
  return foreground ? d : -d;
}

#endif
