#include "app/viewer/param_ui.h"

#include <array>
#include <cstddef>

namespace spt::viewer {

const ParamUi& paramUi(int index) {
  static const std::array<ParamUi, 28> kUi = {{
      {"point process", "Point process variant: base tessellation, subdivision probability, row shift, relaxation",
       {"regular", "regular, subdivided", "regular, relaxed", "regular, subdivided, relaxed", "rows shifted by 1/2",
        "rows shifted by 1/3", "irregular", "irregular, subdivided", "irregular X", "irregular X, subdivided",
        "cross 2", "cross 2, subdivided", "cross 3", "cross 3, subdivided", "bisquare", "bisquare, subdivided",
        "A-pavement", "A-pavement, subdivided"},
       0, 17},
      {"point process", "Jittering: blend of the feature point between its cell centre (0) and random (1)", {}, 0, 1},
      {"point process", "Resolution: world units per unit cell (cells are this many REF pixels wide)", {}, 1, 600},
      {"point process", "Rotation of the point process, in units of pi", {}, -2, 2},
      {"point process", "Aspect ratio: divides the rotated x", {}, 0.01f, 10},
      {"distortion", "Distortion base amplitude (turbulence A0)", {}, 0, 1},
      {"distortion", "Distortion amplitude gain per octave", {}, 0, 4},
      {"distortion", "Distortion base frequency factor", {}, 0, 16},
      {"window", "Window shape: the overlapping window's profile",
       {"tapered exponential, normalized", "tapered exponential", "triangle", "rectangle"}, 0, 3},
      {"window", "Window arity: the cell polygon has 2^round(arity) vertices", {}, 2, 10},
      {"window", "Window larp: Voronoi (0) to rectangle (1) distance", {}, 0, 1},
      {"window", "Window norm: p-norm of the windows and of the neighbour ranking", {}, 0.1f, 3},
      {"window", "Window smoothness: polygon, chamfer, Bezier", {}, 0, 3},
      {"window", "Window blend: cellular (1) versus overlapping (0) window weight", {}, 0, 1},
      {"window", "Window sigwcell: the cellular window's exponential decay (> 0)", {}, 0.01f, 4},
      {"feature", "Feature bombing: how the kernels of a cell mix",
       {"constant", "random Gabor (signed)", "Gabor sum", "bombing (priority)", "Voronoise (max)"}, 0, 4},
      {"feature", "Feature norm: p-norm in the kernel Gaussian", {}, 0.1f, 3},
      {"feature", "Winfeatcorrel: pulls the kernel centres to the feature point", {}, 0, 1},
      {"feature", "Feature anisotropy: the kernel's y is divided by 2^aniso", {}, 0, 10},
      {"feature", "Minimum number of kernels per cell", {}, 0, 20},
      {"feature", "Maximum number of kernels per cell", {}, 0, 20},
      {"feature", "Sigcos: kernel decay", {}, 0, 10},
      {"feature", "Sigcosvar: relative random increase of the kernel decay", {}, 0, 1},
      {"feature", "Frequency of the kernels' stripes (0: none)", {}, 0, 16},
      {"feature", "Phase shift of the stripes, in units of pi/2", {}, 0, 4},
      {"feature", "Thickness: stripe exponent 1/(thickness + 1e-4)", {}, 0, 2},
      {"feature", "Curvature of the stripes", {}, 0, 1},
      {"feature", "Orientation: the stripes' maximum angle, in units of pi", {}, 0, 2},
  }};
  return kUi.at(std::size_t(index));
}

}  // namespace spt::viewer
