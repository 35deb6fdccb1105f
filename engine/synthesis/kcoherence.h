#pragma once
// k-coherence sets (Tong et al. 2002, as used by Lefebvre–Hoppe 2005), computed once per exemplar
// at analysis time: per level and exemplar pixel u, K exemplar positions whose projected 5×5
// neighbourhoods Ñ_E (the PCA-8 vectors of ExemplarLevel::nbh) are close to Ñ_E(u), none within
// Chebyshev distance R of u nor of each other (so the set offers K different places, not K shifts
// of one). Approximate nearest neighbours: FLANN's single kd-tree (patch_index.h) over the query
// grid, searched depth first with a bounded number of distance evaluations; at coarse levels the
// queries run on a grid of stride max(1, spacing/2) and a pixel takes the set of its grid point,
// translated by its offset from it (clamped to the exemplar). Deterministic (integer distances,
// exact in double, fixed ties, each query independent of the thread that runs it).
#include <cstdint>
#include <vector>

namespace spt::synthesis {

struct KCoherenceOptions {
  int k = 4;              // positions per pixel (≤ kMaxKCoherence)
  int checks = 192;       // distance evaluations outside the exclusion zone per query (the approximation)
  int exclude = 4;        // R = exclude · spacing, capped to min(w, h) / 8 (at least 2)
  int threads = 2;
};

// Packed position: x | (y << 16). Result: w·h·k entries, pixel-major (entry u·k + j).
std::vector<uint32_t> buildKCoherence(const int32_t* nbh, int w, int h, int spacing, const KCoherenceOptions& o);

inline uint32_t packCoord(int x, int y) { return uint32_t(x) | (uint32_t(y) << 16); }

}  // namespace spt::synthesis
