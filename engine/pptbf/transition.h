#pragma once
// Transitions between two PPTBFs A and B (paper §5.2; docs/transitions.md):
//   TransitionMap  t(X, Y) over the plane in world units, from `--transition SPEC` or `--t T`;
//   transitionField  t of every pixel of a window (host, f64 positions: windows stay seamless);
//   the C++ reference of the interpolated PPTBF (shaders/include/pptbf_transition.glsl mirrors it;
//   TransitionPass, transition_pass.h, is the device side).
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/pptbf/params.h"
#include "engine/pptbf/plane.h"
#include "engine/pptbf/reference.h"

namespace spt::pptbf {

// One line naming the option, the field and the allowed range.
class TransitionError : public std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct TransitionMap {
  enum class Kind { Constant, Linear, Radial, Image };
  Kind kind = Kind::Constant;
  double t = 0.0;                      // Constant
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // Linear: the two points; Radial: centre (x0, y0), r0 = x1, r1 = y1
  // Image: grey values in [0, 1], bottom-up rows, stretched over the world rectangle
  // [x0, x0 + x1) × [y0, y0 + y1) (x1, y1 = width, height); t = 0 outside.
  int imageWidth = 0, imageHeight = 0;
  std::vector<float> image;
  std::string imageFile;
  std::string spec;  // the text it was parsed from ("0.5" for a constant)

  // t at world position (X, Y), in [0, 1].
  double at(double X, double Y) const;
  bool isConstant() const { return kind == Kind::Constant; }
};

// `--t T`: T in [0, 1].
TransitionMap constantTransition(double t, const std::string& option = "--t");
// `--transition SPEC`: linear:X0,Y0,X1,Y1 | radial:CX,CY,R0,R1 | image:FILE:X0,Y0,W,H.
// Throws TransitionError (one line) for a malformed spec, a band of width 0 (equal points,
// R1 ≤ R0, W or H ≤ 0), non-finite numbers, or an image that cannot be read.
TransitionMap parseTransition(const std::string& spec, const std::string& option = "--transition");
// A constant t (as its text) or a SPEC: what the recipe stores.
TransitionMap transitionFromText(const std::string& text);

// A side of a blend: its raw threshold and the median distances to it of its statistics field's
// values below and above it (blendSide). The default side makes transitionBlend a plain mix.
struct BlendSide {
  float threshold = 0.0f, below = 1.0f, above = 1.0f;
  bool operator==(const BlendSide& o) const { return threshold == o.threshold && below == o.below && above == o.above; }
};
// `statsField`: the side's statistics window; `threshold`: its raw threshold. A side with no value
// below (above) the threshold takes the other median (1 if neither).
BlendSide blendSide(std::span<const float> statsField, float threshold);
// The blend of the two sides' values a, b at t (field, threshold, band edges, display maximum):
// each side's margin to its threshold in its own units (the medians), the margins mixed and mapped
// back (shaders/include/transition_blend.glsl says how, and is the same function). Exactly a at
// t = 0 and b at t = 1; the binary of the blend weighs both structures alike whatever their
// fields' ranges (a plain mix lets a flat-topped field such as bricks swamp a peaked one).
float transitionBlend(float a, float b, float t, const BlendSide& sa, const BlendSide& sb);

// t of every pixel (i + j·W, j = 0 bottom) of `window`: X = ox + i·scale, Y = oy + j·scale.
std::vector<float> transitionField(const TransitionMap& map, const Window& window);

// The interpolated PPTBF of (A, B) at t of one pixel of a window (A's and B's plane blocks of
// that window, makePlaneBlocks), always through the interpolation (no plain shortcut at t = 0 or
// 1: it reduces to A, B exactly there, which tests check).
// sideA, sideB: the sides of transitionBlend (default: a plain mix of the two values).
PixelValue evaluateTransitionPixel(const Params& a, const PlaneBlocks& blocksA, const Params& b,
                                   const PlaneBlocks& blocksB, int i, int j, float t, const BlendSide& sideA = {},
                                   const BlendSide& sideB = {}, const ReferenceOptions& options = {});
// Whole window; `t` = transitionField(map, window). `labels` (optional) receives ℓ.
std::vector<float> renderTransitionField(const Params& a, const Params& b, const Window& window,
                                         const std::vector<float>& t, std::vector<float>* labels = nullptr,
                                         const BlendSide& sideA = {}, const BlendSide& sideB = {},
                                         const RenderOptions& options = {});

}  // namespace spt::pptbf
