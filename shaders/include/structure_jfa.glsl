// Jump flood helpers, mirrored by engine/structure/jfa_reference.{h,cpp} (same names; the word
// format and the algorithm are documented there).
// A word is the pixel's class (bit 31, kJfaForeground) | its seed packed x | y << 16 (y < 2^15),
// or kJfaNoSeed = (32767, 32767) = none found yet: a far point, so it needs no test in a step.
#ifndef STRUCTURE_JFA_GLSL
#define STRUCTURE_JFA_GLSL
#include "structure_interface.h"

const uint kJfaForeground = 0x80000000u;
const uint kJfaNoSeed = 0x7FFF7FFFu;

uint jfaPack(int i, int j) { return uint(i) | (uint(j) << 16); }
uint jfaSeed(uint word) { return word & 0x7FFFFFFFu; }
bool jfaIsForeground(uint word) { return (word & kJfaForeground) != 0u; }
bool jfaHasSeed(uint word) { return jfaSeed(word) != kJfaNoSeed; }
int jfaSeedX(uint word) { return int(word & 0xFFFFu); }
int jfaSeedY(uint word) { return int((word >> 16) & 0x7FFFu); }

uint jfaSquaredDistance(uint word, int i, int j) {
  int dx = jfaSeedX(word) - i, dy = jfaSeedY(word) - j;
  return uint(dx * dx) + uint(dy * dy);
}

uint jfaInit(bool foreground) { return (foreground ? kJfaForeground : 0u) | kJfaNoSeed; }

// The neighbour at packed `position` itself if its class differs from own's, else its word.
uint jfaCandidate(uint own, uint neighbour, uint position) {
  return ((neighbour ^ own) & kJfaForeground) != 0u ? (own & kJfaForeground) | position : neighbour;
}

// Signed distance of pixel (i, j) from its seed: exactly ±clamp when d² ≥ clamp² or no seed.
float jfaResolve(uint word, int i, int j, int clamp) {
  uint d2 = jfaSquaredDistance(word, i, j);
  float d = jfaHasSeed(word) && d2 < uint(clamp) * uint(clamp) ? sqrt(float(d2)) : float(clamp);
  return jfaIsForeground(word) ? d : -d;
}

#endif
