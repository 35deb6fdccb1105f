#pragma once
// REF's percentile threshold (engine/pptbf/normalize.h: f/fmax·255 → piecewise remap → v' >
// rangea) as ONE raw threshold value, so that the GPU threshold pass only compares
// (thresholdBinary: field > T) and stays bit-exact with pptbf::binaryAt.
//
// binaryAt is a non-decreasing function of the raw value (every f32 op in it is monotone, and the
// remap's two branches meet at 0.5), so binaryAt(v) == (v > T) for every float v, with T the
// largest float for which binaryAt is false (found by bisection on the ordered float bits;
// −inf if binaryAt is true everywhere, FLT_MAX if false for every finite value). NaN is
// background on both sides, +inf foreground. Degenerate stats (max == avg: a constant field)
// break the monotonicity at the top value; rawThreshold then still returns a valid T and
// tests/structure_reference_test.cpp checks the equivalence on real fields.
#include "engine/pptbf/normalize.h"

namespace spt::structure {

float rawThreshold(const pptbf::ThresholdStats& stats);

}  // namespace spt::structure
