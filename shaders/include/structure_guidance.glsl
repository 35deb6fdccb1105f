// Guidance helpers, mirrored by engine/structure/guidance_reference.{h,cpp} (same names; the
// definitions of the threshold, the χ band, the distance code and the labels are documented there).
#ifndef STRUCTURE_GUIDANCE_GLSL
#define STRUCTURE_GUIDANCE_GLSL
#include "structure_interface.h"

uint thresholdBinary(float field, float threshold) { return field > threshold ? 1u : 0u; }

#include "transition_blend.glsl"

// 1 + min(trunc(N·ℓ), N − 1); ℓ < 0 or NaN counts as 0. Label 0 is the background.
uint labelFromValue(float ell, int nLabels) {
  float l = ell > 0.0 ? ell : 0.0;
  float scaled = float(nLabels) * l;
  uint k = scaled < float(nLabels) ? uint(scaled) : uint(nLabels - 1);
  return 1u + k;
}

uint guidanceLabel(bool foreground, float ell, int nLabels) {
  return foreground ? labelFromValue(ell, nLabels) : 0u;
}

// 0.5 + 0.5·sign(d)·min(|d|/range, 1)^power (guidance_reference.h unitDistanceCode).
float unitDistanceCode(float signedDistance, float range, float power) {
  float a = min(abs(signedDistance) / range, 1.0);
  float s = pow(a, power);
  return signedDistance > 0.0 ? 0.5 + 0.5 * s : (signedDistance < 0.0 ? 0.5 - 0.5 * s : 0.5);
}

// χ is 0 inside the band (bandLo, bandHi] of raw field values, the user's χ elsewhere.
float guidanceChi(float field, float bandLo, float bandHi, float chi) {
  return (bandLo < field && field <= bandHi) ? 0.0 : chi;
}

#endif
