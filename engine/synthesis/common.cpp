#include "engine/synthesis/common.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace spt::synthesis {

Rect parentRect(const Rect& r) {
  const int x0 = floorDiv(r.x0, 2), y0 = floorDiv(r.y0, 2);
  const int x1 = floorDiv(r.x1() - 1, 2) + 1, y1 = floorDiv(r.y1() - 1, 2) + 1;
  return {x0, y0, x1 - x0, y1 - y0};
}

Rect alignedRect(const Rect& r, int b) {
  const int x0 = floorDiv(r.x0, b) * b, y0 = floorDiv(r.y0, b) * b;
  const int x1 = (floorDiv(r.x1() - 1, b) + 1) * b, y1 = (floorDiv(r.y1() - 1, b) + 1) * b;
  return {x0, y0, x1 - x0, y1 - y0};
}

int Params::jitterQ(int level) const {
  const float r = level == 0 ? jitterFinest : jitter;
  return int(std::lround(std::clamp(r, 0.0f, 1.0f) * 1000.0f));
}
int Params::guidanceQ() const {
  return int(std::lround(std::clamp(guidanceWeight, 0.0f, 16.0f) * 16.0f));
}
int Params::lambdaQ() const {
  return int(std::lround(std::clamp(labelWeight, 0.0f, 4.0f) * double(1 << 20)));
}

int Params::kPenaltyQ() const {
  return int(std::lround(std::clamp(kCoherencePenalty, 0.0f, 2.0f) * 16.0f));
}

int Params::coherenceQ() const {
  return int(std::lround(std::clamp(coherencePenalty, 0.0f, 8.0f) * 16.0f));
}
int Params::signQ(int level) const {
  const float s = level == 0 && signWeightFinest >= 0.0f ? signWeightFinest : signWeight;
  return int(std::lround(std::clamp(s, 0.0f, 32.0f) * 4096.0f));
}

int Params::passes(int level) const {
  if (passSchedule.empty()) return 0;
  return passSchedule[size_t(std::clamp(level, 0, int(passSchedule.size()) - 1))];
}

void Params::setCoarsePasses(int n) {
  const int finest = passSchedule.empty() ? 1 : passSchedule[0];
  passSchedule = {finest, n};
}

int Params::guidanceQ(int level, int levels) const {
  if (guidanceWeightFinest < 0.0f || levels <= 1) return guidanceQ();
  const double w0 = std::clamp(guidanceWeight, 0.0f, 16.0f), w1 = std::clamp(guidanceWeightFinest, 0.0f, 16.0f);
  const double t = double(levels - 1 - std::clamp(level, 0, levels - 1)) / double(levels - 1);  // 0 coarsest, 1 finest
  const double w = (w0 > 0.0 && w1 > 0.0) ? w0 * std::pow(w1 / w0, t) : w0 + (w1 - w0) * t;
  return int(std::lround(w * 16.0));
}

int Params::penaltyQ() const {
  return int(std::lround(std::clamp(randomPenalty, 0.0f, 2.0f) * 16.0f));
}

ValidRange validRange(int level, int w, int h) {
  const int m = 2 << level;
  const int mx = std::min(m, (w - 1) / 2), my = std::min(m, (h - 1) / 2);
  return {mx, my, w - 1 - mx, h - 1 - my};
}

std::vector<LevelPlan> planLevels(const Rect& window, const Params& params, int levels) {
  if (window.w <= 0 || window.h <= 0) throw std::invalid_argument("synthesis: empty window");
  if (levels < 1) throw std::invalid_argument("synthesis: need at least one level");
  std::vector<LevelPlan> plan(levels);
  Rect need = window;
  for (int k = 0; k < levels; ++k) {
    plan[k].level = k;
    plan[k].spacing = 1 << k;
    plan[k].passes = params.passes(k);
    plan[k].core = need;
    const int subPasses = kSubPasses * plan[k].passes;
    plan[k].work.resize(size_t(subPasses));
    Rect r = need;
    for (int s = subPasses - 1; s >= 0; --s) {
      plan[k].work[size_t(s)] = r;
      r = subPassNeed(r, kParityOrder[s % kSubPasses].x, kParityOrder[s % kSubPasses].y);
    }
    if (k == levels - 1) r = alignedRect(r, params.initBlock);
    plan[k].rect = r;
    need = parentRect(r);
  }
  return plan;
}

Rect subPassNeed(const Rect& n, int parityX, int parityY) {
  if (n.w <= 0 || n.h <= 0) return n;
  // The first and last pixel of parity p in [lo, hi] (none when the interval is one pixel of the
  // other parity).
  struct Span { int lo, hi; bool any; };
  auto span = [](int lo, int hi, int p) {
    const int first = lo + ((p - lo) & 1), last = hi - ((hi - p) & 1);
    return Span{first, last, first <= last};
  };
  const Span x = span(n.x0, n.x1() - 1, parityX), y = span(n.y0, n.y1() - 1, parityY);
  if (!x.any || !y.any) return n;
  const int x0 = std::min(n.x0, x.lo - kSubPassRadius), x1 = std::max(n.x1() - 1, x.hi + kSubPassRadius);
  const int y0 = std::min(n.y0, y.lo - kSubPassRadius), y1 = std::max(n.y1() - 1, y.hi + kSubPassRadius);
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

}  // namespace spt::synthesis
