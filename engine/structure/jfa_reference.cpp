#include "engine/structure/jfa_reference.h"

#include <cmath>
#include <stdexcept>

namespace spt::structure {

std::vector<int> jfaSteps(const JfaConfig& config) {
  if (config.clamp < 1 || config.clamp > kJfaMaxSize)
    throw std::invalid_argument("jfaSteps: clamp must be in [1, 16384]");
  int first = 1;
  while (2 * first < config.clamp) first *= 2;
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

uint32_t jfaSquaredDistance(uint32_t word, int i, int j) {
  const int dx = jfaSeedX(word) - i, dy = jfaSeedY(word) - j;
  return uint32_t(dx * dx) + uint32_t(dy * dy);
}

uint32_t jfaInit(bool foreground) { return (foreground ? kJfaForeground : 0u) | kJfaNoSeed; }

uint32_t jfaCandidate(uint32_t own, uint32_t neighbour, uint32_t position) {
  return ((neighbour ^ own) & kJfaForeground) != 0 ? (own & kJfaForeground) | position : neighbour;
}

uint32_t jfaStep(const Grid<uint32_t>& words, int i, int j, int step) {
  const uint32_t own = words(i, j);
  uint32_t best = own;
  uint32_t bestD2 = jfaSquaredDistance(own, i, j);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int x = i + step * dx, y = j + step * dy;
      if (!words.inside(x, y)) continue;
      const uint32_t candidate = jfaCandidate(own, words(x, y), jfaPack(x, y));
      const uint32_t d2 = jfaSquaredDistance(candidate, i, j);
      if (d2 < bestD2) {
        best = candidate;
        bestD2 = d2;
      }
    }
  return best;
}

float jfaResolve(uint32_t word, int i, int j, int clamp) {
  const uint32_t d2 = jfaSquaredDistance(word, i, j);
  const float d = jfaHasSeed(word) && d2 < uint32_t(clamp) * uint32_t(clamp) ? std::sqrt(float(d2)) : float(clamp);
  return jfaIsForeground(word) ? d : -d;
}

Grid<uint32_t> jfaInitGrid(const Binary& binary) {
  if (binary.width > kJfaMaxSize || binary.height > kJfaMaxSize)
    throw std::invalid_argument("jump flood: grid larger than 16384 on a side");
  Grid<uint32_t> out(binary.width, binary.height);
  for (std::size_t k = 0; k < binary.size(); ++k) out.data[k] = jfaInit(binary.data[k] != 0);
  return out;
}

Grid<uint32_t> jfaStepGrid(const Grid<uint32_t>& words, int step) {
  Grid<uint32_t> out(words.width, words.height);
  for (int j = 0; j < words.height; ++j)
    for (int i = 0; i < words.width; ++i) out(i, j) = jfaStep(words, i, j, step);
  return out;
}

Grid<uint32_t> jfaSeeds(const Binary& binary, const JfaConfig& config) {
  Grid<uint32_t> words = jfaInitGrid(binary);
  for (int s : jfaSteps(config)) words = jfaStepGrid(words, s);
  return words;
}

Grid<float> jfaResolveGrid(const Grid<uint32_t>& words, int clamp) {
  Grid<float> out(words.width, words.height);
  for (int j = 0; j < words.height; ++j)
    for (int i = 0; i < words.width; ++i) out(i, j) = jfaResolve(words(i, j), i, j, clamp);
  return out;
}

Grid<float> jfaSignedDistance(const Binary& binary, const JfaConfig& config) {
  return jfaResolveGrid(jfaSeeds(binary, config), config.clamp);
}

}  // namespace spt::structure
