#include "engine/synthesis/reference.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

namespace spt::synthesis::reference {
namespace {

using glm::ivec2;

int rectIndex(ivec2 q, const Rect& r) {
  const int x = std::clamp(q.x - r.x0, 0, r.w - 1), y = std::clamp(q.y - r.y0, 0, r.h - 1);
  return y * r.w + x;
}
ivec2 clampEx(const ExemplarAnalysis& ex, ivec2 u) {
  return {std::clamp(u.x, 0, ex.width - 1), std::clamp(u.y, 0, ex.height - 1)};
}
int code(float v) { return int(std::floor(std::clamp(v, -1.0f, 1.0f) * 1024.0f + 0.5f)); }
int labelQ(float v) { return int(std::floor(std::clamp(v, 0.0f, 1.0f) * 1024.0f + 0.5f)); }
int chiQ(float v) { return int(std::floor(std::clamp(v, 0.0f, 1.0f) * 256.0f + 0.5f)); }
uint32_t guideTerm(int tCode, int tLabel, int weight, int eCode, int eLabel, int lambdaQ) {
  const int dd = tCode - eCode;
  const uint32_t t = uint32_t(dd * dd) + (tLabel != eLabel ? uint32_t(lambdaQ) : 0u);
  return ((t >> 8) * uint32_t(weight)) >> 4;
}
uint32_t coherenceMul(int coherenceQ, int a) { return uint32_t((coherenceQ * (25 - a) * 41) >> 10); }
uint32_t sq(int d) {
  const int c = std::clamp(d, -kDiffClamp, kDiffClamp);
  return uint32_t(c * c);
}
const ivec2 kCross[5] = {{0, 0}, {2, 0}, {-2, 0}, {0, 2}, {0, -2}};

}  // namespace

void initialize(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan,
                const std::vector<glm::vec4>& tg, LevelState& out) {
  const Rect& r = plan.rect;
  const int B = p.initBlock, sp = plan.spacing;
  out.rect = r;
  out.s.assign(size_t(r.area()), ivec2(0));
  const ExemplarLevel& L = ex.level[plan.level];
  const ValidRange v = validRange(plan.level, ex.width, ex.height);
  const ivec2 lo = p.validRegion ? ivec2(v.x0, v.y0) : ivec2(0);
  const ivec2 hi = p.validRegion ? ivec2(v.x1, v.y1) : ivec2(ex.width - 1, ex.height - 1);
  const ivec2 range = glm::max(hi - lo + 1 - sp * (B - 1), ivec2(1));
  for (int by = 0; by < r.h / B; ++by)
    for (int bx = 0; bx < r.w / B; ++bx) {
      const ivec2 b0 = ivec2(r.x0, r.y0) + B * ivec2(bx, by);
      const ivec2 bi(floorDiv(b0.x, B), floorDiv(b0.y, B));
      ivec2 best(0);
      uint32_t bestCost = 0xffffffffu;
      for (int c = 0; c < p.initCandidates; ++c) {
        const uint32_t h = synthHash(p.seed, (kSaltInit << 16) | uint32_t(c), plan.level, bi.x, bi.y);
        const ivec2 u = lo + ivec2(int(h % uint32_t(range.x)), int(synthMix(h) % uint32_t(range.y)));
        uint32_t cost = 0;
        for (int y = 0; y < B; ++y)
          for (int x = 0; x < B; ++x) {
            const glm::vec4& g = tg[rectIndex(b0 + ivec2(x, y), r)];
            const int w = chiQ(g.z) * p.guidanceQ();
            if (w == 0) continue;
            const ivec2 e = clampEx(ex, u + sp * ivec2(x, y));
            const int32_t* eg = &L.guide[2 * (size_t(e.y) * ex.width + e.x)];
            cost += guideTerm(code(g.x), labelQ(g.y), w, eg[0], eg[1], p.lambdaQ());
          }
        if (cost < bestCost) { bestCost = cost; best = u; }
      }
      for (int y = 0; y < B; ++y)
        for (int x = 0; x < B; ++x)
          out.s[rectIndex(b0 + ivec2(x, y), r)] = glm::clamp(best + sp * ivec2(x, y), lo, hi);
    }
}

ivec2 jitterOffset(const Params& p, int level, int spacing, ivec2 pos) {  // (synth_upsample.comp)
  const int jq = p.jitterQ(level);
  if (jq <= 0) return ivec2(0);
  const uint32_t h = synthHash(p.seed, kSaltJitter, level, pos.x, pos.y);
  const ivec2 hq(int(h % 2001u) - 1000, int(synthMix(h) % 2001u) - 1000);
  return {floorDiv(spacing * jq * hq.x + 500000, 1000000), floorDiv(spacing * jq * hq.y + 500000, 1000000)};
}

void upsampleJitter(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan,
                    const LevelState* parent, LevelState& out) {
  const Rect& r = plan.rect;
  const ValidRange v = validRange(plan.level, ex.width, ex.height);
  std::vector<ivec2> dst(size_t(r.area()));
  for (int y = 0; y < r.h; ++y)
    for (int x = 0; x < r.w; ++x) {
      const ivec2 pos(r.x0 + x, r.y0 + y);
      ivec2 u;
      if (parent) {
        const ivec2 par(pos.x >> 1, pos.y >> 1);
        u = parent->s[rectIndex(par, parent->rect)] + plan.spacing * (pos - 2 * par);
      } else {
        u = out.s[rectIndex(pos, out.rect)];
      }
      const ivec2 j = u + jitterOffset(p, plan.level, plan.spacing, pos);
      if (p.validRegion) {  // an axis whose jitter would leave the valid region keeps its value
        if (j.x >= v.x0 && j.x <= v.x1) u.x = j.x;
        if (j.y >= v.y0 && j.y <= v.y1) u.y = j.y;
        dst[size_t(y) * r.w + x] = glm::clamp(u, ivec2(v.x0, v.y0), ivec2(v.x1, v.y1));
      } else {
        dst[size_t(y) * r.w + x] = clampEx(ex, j);
      }
    }
  out.rect = r;
  out.s = std::move(dst);
}

void correctionSubPass(const ExemplarAnalysis& ex, const Params& p, const LevelPlan& plan, int pass,
                       ivec2 parity, const std::vector<glm::vec4>& tg, LevelState& st) {
  const Rect& r = plan.rect;
  const ExemplarLevel& L = ex.level[plan.level];
  const int sp = plan.spacing;
  const int gq = p.guidanceQ(plan.level, ex.levels), lq = p.lambdaQ(), cq = p.coherenceQ(), sq0 = p.signQ(plan.level);
  const int kCount = std::clamp(p.kCoherence, 0, ex.kCoherence);
  const ValidRange valid = validRange(plan.level, ex.width, ex.height);
  auto allowed = [&](ivec2 u) { return !p.validRegion || valid.contains(u.x, u.y); };
  ivec2 neighbours[4];
  // Strict: refused candidates are outside the valid region or equal to a 4-neighbour's coordinate.
  auto refused = [&](ivec2 u) {
    return p.validRegion && (!valid.contains(u.x, u.y) || u == neighbours[0] || u == neighbours[1] ||
                             u == neighbours[2] || u == neighbours[3]);
  };
  auto S = [&](ivec2 q) { return st.s[rectIndex(q, r)]; };
  auto exIndex = [&](ivec2 u) { return size_t(u.y) * ex.width + u.x; };
  const ivec2 origin(r.x0, r.y0);
  const ivec2 off = (parity - origin) & 1;
  std::vector<std::pair<int, ivec2>> updates;
  for (int y = r.y0 + off.y; y < r.y1(); y += 2)
    for (int x = r.x0 + off.x; x < r.x1(); x += 2) {
      const ivec2 pos(x, y);
      int32_t acc[kNbhDims] = {};
      for (int t = 0; t < kNbhTaps; ++t) {
        const int32_t* a = &L.app[exIndex(S(pos + ivec2(t % 5 - 2, t / 5 - 2))) * kAppDims];
        for (int k = 0; k < kNbhDims; ++k) {
          const int32_t* pr = &L.proj[(size_t(k) * kNbhTaps + t) * kAppDims];
          acc[k] += pr[0] * a[0] + pr[1] * a[1] + pr[2] * a[2] + pr[3] * a[3];
        }
      }
      int nS[kNbhDims];
      for (int k = 0; k < kNbhDims; ++k) nS[k] = acc[k] >> kProjShift;
      int tCode[5], tLabel[5], tWeight[5], tSign = 0;
      for (int s = 0; s < 5; ++s) {
        const glm::vec4& g = tg[rectIndex(pos + kCross[s], r)];
        tCode[s] = code(g.x);
        tLabel[s] = labelQ(g.y);
        tWeight[s] = chiQ(g.z) * gq;
        if (s == 0) tSign = chiQ(g.z) * sq0;
      }
      ivec2 s5[kNbhTaps];
      for (int t = 0; t < kNbhTaps; ++t) s5[t] = S(pos + ivec2(t % 5 - 2, t / 5 - 2));
      auto cost = [&](ivec2 u) {
        const int32_t* e = &L.nbh[exIndex(u) * kNbhDims];
        uint32_t c = 0;
        for (int k = 0; k < kNbhDims; ++k) c += sq(nS[k] - e[k]);
        for (int s = 0; s < 5; ++s) {
          const int32_t* eg = &L.guide[2 * exIndex(clampEx(ex, u + sp * kCross[s]))];
          if (tWeight[s] != 0) c += guideTerm(tCode[s], tLabel[s], tWeight[s], eg[0], eg[1], lq);
          if (s == 0 && tSign != 0 && (eg[0] > 0) != (tCode[0] > 0)) c += uint32_t(tSign);
        }
        c = std::min(c, kCostCap);
        int a = 0;  // taps whose coordinate continues u
        for (int t = 0; t < kNbhTaps; ++t) a += s5[t] == u + sp * ivec2(t % 5 - 2, t / 5 - 2) ? 1 : 0;
        return c + (c >> 4) * coherenceMul(cq, a);
      };
      neighbours[0] = S(pos + ivec2(0, -1));
      neighbours[1] = S(pos + ivec2(-1, 0));
      neighbours[2] = S(pos + ivec2(1, 0));
      neighbours[3] = S(pos + ivec2(0, 1));
      ivec2 best = S(pos);
      uint32_t bestCost = refused(best) ? 0xffffffffu : cost(best);
      auto consider = [&](ivec2 u) {
        const uint32_t c = cost(u);
        if (c < bestCost) { bestCost = c; best = u; }
      };
      auto considerK = [&](ivec2 u) {
        if (refused(u)) return;
        uint32_t c = cost(u);
        c += (c >> 4) * uint32_t(p.kPenaltyQ());
        if (c < bestCost) { bestCost = c; best = u; }
      };
      ivec2 src[9];
      int nSrc = 0;
      for (int t = 0; t < 9; ++t) {
        const int n = t == 0 ? 4 : (t <= 4 ? t - 1 : t);  // d = 0 first, then row order
        const ivec2 d(n % 3 - 1, n / 3 - 1);
        const ivec2 raw = S(pos + d) - sp * d;
        if (t != 0 ? refused(raw) : !allowed(raw)) continue;
        const ivec2 u = clampEx(ex, raw);
        if (std::find(src, src + nSrc, u) != src + nSrc) continue;
        src[nSrc++] = u;
        if (t != 0) consider(u);
        for (int j = 0; j < kCount; ++j) {
          const uint32_t v = L.kcoh[exIndex(u) * size_t(ex.kCoherence) + j];
          considerK(ivec2(int(v & 0xffffu), int(v >> 16)));
        }
      }
      for (int i = 0; i < p.randomSamples; ++i) {
        const int rad = std::max((p.randomRadius * sp) >> i, 1);
        const uint32_t m = uint32_t(2 * rad + 1);
        const uint32_t h = synthHash(p.seed, kSaltRandom + uint32_t(pass * 8 + i), plan.level, x, y);
        ivec2 u;
        if (p.validRegion) {  // uniform in the part of the square inside the valid region
          const ivec2 lo = glm::max(best - rad, ivec2(valid.x0, valid.y0)), hi = glm::min(best + rad, ivec2(valid.x1, valid.y1));
          const glm::uvec2 n(hi - lo + 1);
          u = lo + ivec2(int(h % n.x), int(synthMix(h) % n.y));
          if (refused(u)) continue;
        } else {
          u = clampEx(ex, best + ivec2(int(h % m) - rad, int(synthMix(h) % m) - rad));
        }
        uint32_t c = cost(u);
        c += (c >> 4) * uint32_t(p.penaltyQ());
        if (c < bestCost) { bestCost = c; best = u; }
      }
      updates.push_back({rectIndex(pos, r), best});
    }
  for (const auto& [i, u] : updates) st.s[i] = u;  // commit
}

std::vector<glm::ivec2> synthesize(const ExemplarAnalysis& ex, const Params& p, const Rect& window,
                                   const HostGuidanceFn& guidance) {
  const auto plan = planLevels(window, p, ex.levels);
  LevelState parent, cur;
  std::vector<glm::vec4> tg;
  for (int k = ex.levels - 1; k >= 0; --k) {
    guidance(k, plan[k].rect, tg);
    if (k == ex.levels - 1) {
      initialize(ex, p, plan[k], tg, cur);
      upsampleJitter(ex, p, plan[k], nullptr, cur);
    } else {
      upsampleJitter(ex, p, plan[k], &parent, cur);
    }
    for (int pass = 0; pass < plan[k].passes; ++pass)
      for (const auto par : kParityOrder) correctionSubPass(ex, p, plan[k], pass, ivec2(par.x, par.y), tg, cur);
    parent = std::move(cur);
    cur = {};
  }
  std::vector<ivec2> out(size_t(window.area()));
  for (int y = 0; y < window.h; ++y)
    for (int x = 0; x < window.w; ++x)
      out[size_t(y) * window.w + x] = parent.s[rectIndex(ivec2(window.x0 + x, window.y0 + y), parent.rect)];
  return out;
}

}  // namespace spt::synthesis::reference
