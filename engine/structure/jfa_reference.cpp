#include "engine/structure/jfa_reference.h"

#include <cmath>
#include <stdexcept>

namespace spt::structure {

std::vector<int> jfaSteps(const JfaConfig& config) {
  if (config.clamp < 1 || config.clamp > kJfaMaxSize)
    throw std::invalid_argument("jfaSteps: clamp must be in [1, 32768]");
  int first = 1;
  while (first * 2 <= config.clamp) first *= 2;
  std::vector<int> steps;
  if (config.variant == JfaVariant::OnePlusJfa) steps.push_back(1);
  for (int s = first; s >= 1; s /= 2) steps.push_back(s);
  if (config.variant == JfaVariant::JfaPlusOne) steps.push_back(1);
  if (config.variant == JfaVariant::JfaPlusTwo) steps.insert(steps.end(), {2, 1});
  if (config.variant == JfaVariant::JfaPlusFour) steps.insert(steps.end(), {4, 2, 1});
  return steps;
}

int jfaPadding(const JfaConfig& config) {
  int sum = 0;
  for (int s : jfaSteps(config)) sum += s;
  return sum;
}

uint32_t jfaSquaredDistance(uint32_t seed, int i, int j) {
  const int dx = jfaSeedX(seed) - i, dy = jfaSeedY(seed) - j;
  return uint32_t(dx * dx) + uint32_t(dy * dy);
}

uint32_t jfaInit() { return kJfaNoSeed; }

uint32_t jfaStep(const Binary& binary, const Grid<uint32_t>& seeds, int i, int j, int step) {
  const bool c = binary(i, j) != 0;
  uint32_t best = seeds(i, j);
  uint32_t bestD2 = best == kJfaNoSeed ? 0xFFFFFFFFu : jfaSquaredDistance(best, i, j);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int x = i + step * dx, y = j + step * dy;
      if (!binary.inside(x, y)) continue;
      const uint32_t candidate = (binary(x, y) != 0) != c ? jfaPack(x, y) : seeds(x, y);
      if (candidate == kJfaNoSeed) continue;
      const uint32_t d2 = jfaSquaredDistance(candidate, i, j);
      if (d2 < bestD2) {
        best = candidate;
        bestD2 = d2;
      }
    }
  return best;
}

float jfaResolve(bool foreground, uint32_t seed, int i, int j, int clamp) {
  float d = float(clamp);
  if (seed != kJfaNoSeed) {
    const uint32_t d2 = jfaSquaredDistance(seed, i, j);
    if (d2 < uint32_t(clamp) * uint32_t(clamp)) d = std::sqrt(float(d2));
  }
  return foreground ? d : -d;
}

Grid<uint32_t> jfaInitGrid(int width, int height) {
  if (width > kJfaMaxSize || height > kJfaMaxSize)
    throw std::invalid_argument("jump flood: grid larger than 32768 on a side");
  return Grid<uint32_t>(width, height, jfaInit());
}

Grid<uint32_t> jfaStepGrid(const Binary& binary, const Grid<uint32_t>& seeds, int step) {
  Grid<uint32_t> out(binary.width, binary.height);
  for (int j = 0; j < binary.height; ++j)
    for (int i = 0; i < binary.width; ++i) out(i, j) = jfaStep(binary, seeds, i, j, step);
  return out;
}

Grid<uint32_t> jfaSeeds(const Binary& binary, const JfaConfig& config) {
  Grid<uint32_t> seeds = jfaInitGrid(binary.width, binary.height);
  for (int s : jfaSteps(config)) seeds = jfaStepGrid(binary, seeds, s);
  return seeds;
}

Grid<float> jfaResolveGrid(const Binary& binary, const Grid<uint32_t>& seeds, int clamp) {
  Grid<float> out(binary.width, binary.height);
  for (int j = 0; j < binary.height; ++j)
    for (int i = 0; i < binary.width; ++i)
      out(i, j) = jfaResolve(binary(i, j) != 0, seeds(i, j), i, j, clamp);
  return out;
}

Grid<float> jfaSignedDistance(const Binary& binary, const JfaConfig& config) {
  return jfaResolveGrid(binary, jfaSeeds(binary, config), config.clamp);
}

}  // namespace spt::structure
