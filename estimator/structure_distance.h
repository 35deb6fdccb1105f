#pragma once
// The structure distance of `spt db eval` (docs/estimator.md, "Retrieval accuracy"): how close
// two binary structures are as structures (not pixel by pixel: they come from different places
// of the plane), from statistics none of the descriptor designs stores as such:
//   D = RMS over d of |ρ_A(d) − ρ_B(d)|            (dense two-point correlation, every integer
//                                                    displacement with |d| ≤ 24 px, half plane:
//                                                    ρ = (P11(d) − c²) / (c(1 − c)))
//     + |c_A − c_B|                                  (coverage)
//     + ½ (G_fg + G_bg)                              (granulometry: earth mover's distance between
//                                                    the area-weighted distributions of log2
//                                                    connected-component areas, 4-connected, of
//                                                    each phase, divided by its 14-octave range)
// Two renders of the same parameters at different places are typically ≲ 0.1 apart; `spt db
// eval` calibrates its hit threshold on exactly those pairs.
#include <array>
#include <vector>

#include "estimator/descriptor.h"

namespace spt::estimator {

inline constexpr int kDistanceRadius = 24;
inline constexpr int kAreaOctaves = 15;  // log2 area bins 0..14 (areas up to 2^15 − 1 pixels)

struct StructureStats {
  double coverage = 0;
  std::vector<float> rho;                          // per displacement of the half disc
  std::array<std::array<double, kAreaOctaves>, 2> areas = {};  // [phase][bin], each sums to 1 (or all 0)
};

StructureStats structureStats(const PackedImage& image);
// The granulometry part alone: [phase][bin] area-weighted log2-area distributions, and the
// earth mover's distance of one phase's (divided by the 14-octave range).
using AreaDistribution = std::array<std::array<double, kAreaOctaves>, 2>;
AreaDistribution componentAreas(const PackedImage& image);
double granulometryDistance(const std::array<double, kAreaOctaves>& a, const std::array<double, kAreaOctaves>& b);
double structureDistance(const StructureStats& a, const StructureStats& b);
// Its three terms (D = rho + coverage + ½ (G_bg + G_fg)).
struct StructureDistanceParts {
  double rho = 0, coverage = 0, granulometryBg = 0, granulometryFg = 0;
  double total() const { return rho + coverage + 0.5 * (granulometryBg + granulometryFg); }
};
StructureDistanceParts structureDistanceParts(const StructureStats& a, const StructureStats& b);

}  // namespace spt::estimator
