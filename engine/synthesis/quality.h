#pragma once
// Quality metrics of a synthesized window (CPU; DESIGN §5 "quality is measured"):
//   structureAdherence  share of the pixels outside the ε band (target χ > 0) where the exemplar's
//                       structure at the synthesized coordinate equals the target structure
//                       (distance code > 0 on both sides);
//   patchEnergyRatio    mean RMS distance of sampled 5×5 output patches to their nearest exemplar
//                       patch (exact search), divided by the same for exemplar patches to their
//                       nearest OTHER exemplar patch (positions within Chebyshev distance 4,
//                       i.e. overlapping patches, excluded): < 1 means the output is made of
//                       exemplar-like neighbourhoods, seams included;
//   largestVerbatim     the largest 4-connected region where horizontal neighbours' coordinates
//                       differ by exactly (1, 0) and vertical ones by (0, 1), as a fraction of
//                       the window;
//   colourEmd           mean over channels of the 1-D earth mover's distance between the output
//                       and exemplar histograms (256 bins on [0, 1]), in units of the value range;
//   borderShare         share of the output pixels whose source lies within 1 pixel of the
//                       exemplar's edge (its outermost two rows or columns), where no 5×5
//                       neighbourhood exists: coordinates pinned there repeat border colours;
//   duplicateShare      share of the adjacent output pixel pairs (horizontal and vertical
//                       together) whose sources are the same exemplar pixel (streaks, bars).
// Images here are bottom-up RGBA (vec4), as the synthesizer returns them.
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace spt::synthesis {

struct ExemplarAnalysis;

struct QualityReport {
  double structureAdherence = 0.0;
  double patchEnergyRatio = 0.0;
  double patchEnergy = 0.0;          // mean RMS output → nearest exemplar patch
  double exemplarPatchEnergy = 0.0;  // mean RMS exemplar → nearest other exemplar patch
  double largestVerbatim = 0.0;
  double colourEmd = 0.0;
  double borderShare = 0.0;
  double duplicateShare = 0.0;
};

double structureAdherence(const std::vector<glm::ivec2>& coords, const std::vector<glm::vec4>& targetGuidance,
                          const ExemplarAnalysis& ex);
double largestVerbatim(const std::vector<glm::ivec2>& coords, int width, int height);
double borderShare(const std::vector<glm::ivec2>& coords, int exWidth, int exHeight);
double duplicateShare(const std::vector<glm::ivec2>& coords, int width, int height);
double colourEmd(const std::vector<glm::vec4>& output, const std::vector<glm::vec4>& exemplar, int channels = 3);
// samples: output patches on a regular grid (about that many); exemplar self-energy uses as many.
void patchEnergy(const std::vector<glm::vec4>& output, int width, int height,
                 const std::vector<glm::vec4>& exemplar, int exWidth, int exHeight, int samples,
                 double& outputEnergy, double& exemplarEnergy, int threads = 2);

// All of the above for the albedo (map 0) of one window.
QualityReport measureQuality(const std::vector<glm::ivec2>& coords, const std::vector<glm::vec4>& albedo,
                             int width, int height, const std::vector<glm::vec4>& targetGuidance,
                             const ExemplarAnalysis& ex, int patchSamples = 4096);

}  // namespace spt::synthesis
