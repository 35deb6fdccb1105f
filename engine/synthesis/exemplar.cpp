#include "engine/synthesis/exemplar.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "engine/synthesis/kcoherence.h"
#include "engine/synthesis/linalg.h"

namespace spt::synthesis {
namespace {

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

int32_t quantize(float v, float scale, int lim) {
  const long q = std::lround(double(v) * scale);
  return int32_t(std::clamp<long>(q, -lim, lim));
}

// One [1 2 1]/4 stack step at taps ±s, separable, clamp-to-edge; data is w·h×c floats.
std::vector<float> stackFilter(const std::vector<float>& in, int w, int h, int c, int s) {
  std::vector<float> tmp(in.size()), out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* a = &in[(size_t(y) * w + std::max(x - s, 0)) * c];
      const float* b = &in[(size_t(y) * w + x) * c];
      const float* d = &in[(size_t(y) * w + std::min(x + s, w - 1)) * c];
      float* o = &tmp[(size_t(y) * w + x) * c];
      for (int k = 0; k < c; ++k) o[k] = 0.25f * a[k] + 0.5f * b[k] + 0.25f * d[k];
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float* a = &tmp[(size_t(std::max(y - s, 0)) * w + x) * c];
      const float* b = &tmp[(size_t(y) * w + x) * c];
      const float* d = &tmp[(size_t(std::min(y + s, h - 1)) * w + x) * c];
      float* o = &out[(size_t(y) * w + x) * c];
      for (int k = 0; k < c; ++k) o[k] = 0.25f * a[k] + 0.5f * b[k] + 0.25f * d[k];
    }
  return out;
}

template <class F>
void parallelRows(int h, int threads, F&& f) {
  threads = std::max(1, std::min(threads, h));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int y = t; y < h; y += threads) f(y);
    });
  for (auto& th : pool) th.join();
}

void validate(const ExemplarInput& in) {
  if (in.maps.empty()) throw std::invalid_argument("synthesis: no exemplar map given");
  const auto& first = in.maps[0];
  for (const auto& m : in.maps) {
    if (m.image.width <= 0 || m.image.height <= 0 || m.image.channels <= 0 ||
        m.image.pixels.size() != size_t(m.image.width) * m.image.height * m.image.channels)
      throw std::invalid_argument("synthesis: exemplar map '" + m.name + "' is empty or malformed");
    if (m.image.width != first.image.width || m.image.height != first.image.height)
      throw std::invalid_argument("synthesis: exemplar map '" + m.name + "' is " +
                                  sizeText(m.image.width, m.image.height) + " but '" + first.name +
                                  "' is " + sizeText(first.image.width, first.image.height) +
                                  "; all maps must have the same size");
  }
  const int w = first.image.width, h = first.image.height;
  if (std::min(w, h) < 8)
    throw std::invalid_argument("synthesis: exemplar '" + first.name + "' is " + sizeText(w, h) +
                                ", smaller than the synthesis neighbourhood (at least 8x8)");
  if (!in.guidance.empty() && in.guidance.size() != size_t(w) * h)
    throw std::invalid_argument("synthesis: " + in.guidanceName + " has " +
                                std::to_string(in.guidance.size()) + " pixels but exemplar '" +
                                first.name + "' is " + sizeText(w, h));
  if (in.initBlock < 1 || in.initBlock > 64)
    throw std::invalid_argument("synthesis: init block size must be in [1, 64]");
  if (in.kCoherence < 0 || in.kCoherence > 8 || in.kCoherenceChecks < 1)
    throw std::invalid_argument("synthesis: k-coherence must be in [0, 8] with at least one check");
  if (in.levels < 0 || in.levels > 12)
    throw std::invalid_argument("synthesis: levels must be in [0, 12]");
  if (in.levels > 0) {
    const int sp = 1 << (in.levels - 1);
    if (sp * (in.initBlock - 1) + 1 > std::min(w, h) || std::min(w, h) < 2 * sp)
      throw std::invalid_argument("synthesis: exemplar '" + first.name + "' (" + sizeText(w, h) +
                                  ") is too small for " + std::to_string(in.levels) + " levels");
  }
}

}  // namespace

int automaticLevels(int width, int height) {
  int levels = 1;
  while ((std::min(width, height) >> levels) >= 16) ++levels;
  return levels;
}

void projectNeighbourhood(const int16_t* proj, const int16_t* a, int32_t out[kNbhDims]) {
  constexpr int D = kNbhTaps * kAppDims;
  for (int k = 0; k < kNbhDims; ++k) {
    const int16_t* p = proj + size_t(k) * D;
    int32_t acc = 0;
    for (int i = 0; i < D; ++i) acc += int32_t(p[i]) * int32_t(a[i]);  // 16 × 16 → 32 (pmaddwd)
    out[k] = acc >> kProjShift;
  }
}

std::shared_ptr<const ExemplarAnalysis> analyzeExemplar(const ExemplarInput& in, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(in);
  auto ex = std::make_shared<ExemplarAnalysis>();
  const int w = in.maps[0].image.width, h = in.maps[0].image.height;
  const size_t n = size_t(w) * h;
  ex->width = w;
  ex->height = h;
  ex->initBlock = in.initBlock;
  ex->levels = in.levels > 0 ? in.levels : automaticLevels(w, h);
  while (ex->levels > 1 && ((1 << (ex->levels - 1)) * (in.initBlock - 1) + 1 > std::min(w, h)))
    --ex->levels;
  ex->hasGuidance = !in.guidance.empty();
  ex->guidance = in.guidance;

  // Maps, bottom-up RGBA; the colour channels of the appearance vector.
  std::vector<float> colour;  // n × C
  int C = 0;
  for (const auto& m : in.maps) C += (m.image.channels == 2 || m.image.channels == 4) ? m.image.channels - 1 : std::min(m.image.channels, 3);
  colour.assign(n * C, 0.0f);
  int c0 = 0;
  for (const auto& m : in.maps) {
    ExemplarMapData md;
    md.name = m.name;
    md.channels = m.image.channels;
    md.rgba.assign(n * 4, 0.0f);
    const int ch = m.image.channels;
    const int colourCh = (ch == 2 || ch == 4) ? ch - 1 : std::min(ch, 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t dst = size_t(y) * w + x;  // bottom-up row y = file row h−1−y
        const float* src = &m.image.pixels[(size_t(h - 1 - y) * w + x) * ch];
        float* o = &md.rgba[dst * 4];
        o[3] = 1.0f;
        for (int k = 0; k < std::min(ch, 4); ++k) o[k] = src[k];
        if (ch == 2) { o[3] = src[1]; o[1] = 0.0f; }
        for (int k = 0; k < colourCh; ++k) colour[dst * C + c0 + k] = m.weight * src[k];
      }
    c0 += colourCh;
    ex->maps.push_back(std::move(md));
  }

  // Per-pixel PCA of the colour channels to 3 dims; 4th dim = distance code.
  std::vector<float> app0(n * kAppDims, 0.0f);
  {
    Covariance cov(C);
    for (size_t i = 0; i < n; i += 3) cov.add(&colour[i * C]);
    const auto mean = cov.mean();
    const int keep = std::min(C, 3);
    const auto ev = leadingEigenvectors(cov.matrix(), C, keep);
    for (size_t i = 0; i < n; ++i)
      for (int e = 0; e < keep; ++e) {
        double s = 0.0;
        for (int c = 0; c < C; ++c) s += ev[size_t(e) * C + c] * (colour[i * C + c] - mean[c]);
        app0[i * kAppDims + e] = float(s);
      }
  }
  std::vector<float> code(n, 0.0f), label(n, 0.0f);
  ex->foreground.assign(n, 0);
  if (ex->hasGuidance)
    for (size_t i = 0; i < n; ++i) {
      code[i] = std::clamp(in.guidance[i].x, -1.0f, 1.0f);
      label[i] = std::clamp(in.guidance[i].y, 0.0f, 1.0f);
      app0[i * kAppDims + 3] = in.distanceWeight * code[i];
      ex->foreground[i] = code[i] > 0.0f ? 1 : 0;
    }

  // Stack levels: the filter chain (sequential), then each level's neighbourhood PCA (levels in
  // parallel: independent of the thread count), then the projections and k-coherence sets.
  ex->level.resize(ex->levels);
  std::vector<float> app = app0, dist = code;
  for (int k = 0; k < ex->levels; ++k) {
    const int sp = 1 << k;
    if (k > 0) {
      app = stackFilter(app, w, h, kAppDims, sp / 2);
      dist = stackFilter(dist, w, h, 1, sp / 2);
    }
    ExemplarLevel& L = ex->level[k];
    L.app.resize(n * kAppDims);
    for (size_t i = 0; i < n * kAppDims; ++i) L.app[i] = quantize(app[i], kAppScale, kAppClamp);
    L.guide.resize(n * 2);
    for (size_t i = 0; i < n; ++i) {
      // Same quantization as the target side (synthCode in synth_common.glsl).
      L.guide[2 * i] = int32_t(std::floor(std::clamp(dist[i], -1.0f, 1.0f) * 1024.0f + 0.5f));
      L.guide[2 * i + 1] = int32_t(std::floor(label[i] * 1024.0f + 0.5f));
    }
  }
  auto tapOf = [&](const ExemplarLevel& L, int sp, int x, int y, int t) {
    const int dx = t % 5 - 2, dy = t / 5 - 2;
    const int xx = std::clamp(x + sp * dx, 0, w - 1), yy = std::clamp(y + sp * dy, 0, h - 1);
    return &L.app[(size_t(yy) * w + xx) * kAppDims];
  };
  parallelRows(ex->levels, threads, [&](int k) {
    // Neighbourhood PCA on a regular subsample (~16k neighbourhoods).
    ExemplarLevel& L = ex->level[k];
    const int sp = 1 << k;
    const int D = kNbhTaps * kAppDims;
    Covariance cov(D);
    const int stride = std::max(1, int(std::sqrt(double(n) / 16384.0)));
    std::vector<float> v(D);
    for (int y = 0; y < h; y += stride)
      for (int x = 0; x < w; x += stride) {
        for (int t = 0; t < kNbhTaps; ++t)
          for (int c = 0; c < kAppDims; ++c) v[t * kAppDims + c] = float(tapOf(L, sp, x, y, t)[c]) / kAppScale;
        cov.add(v.data());
      }
    const auto ev = leadingEigenvectors(cov.matrix(), D, kNbhDims);
    L.proj.resize(size_t(kNbhDims) * D);
    for (size_t i = 0; i < L.proj.size(); ++i)
      L.proj[i] = int32_t(std::lround(std::clamp(ev[i], -1.0, 1.0) * kProjScale));
  });
  for (int k = 0; k < ex->levels; ++k) {
    ExemplarLevel& L = ex->level[k];
    const int sp = 1 << k;
    L.nbh.resize(n * kNbhDims);
    // |proj| ≤ kProjScale and |app| ≤ kAppClamp fit 16 bits; the sums are the same integers.
    std::vector<int16_t> proj16(L.proj.begin(), L.proj.end());
    parallelRows(h, threads, [&](int y) {
      int16_t a[kNbhTaps * kAppDims];
      for (int x = 0; x < w; ++x) {
        for (int t = 0; t < kNbhTaps; ++t) {
          const int32_t* v = tapOf(L, sp, x, y, t);
          for (int c = 0; c < kAppDims; ++c) a[t * kAppDims + c] = int16_t(v[c]);
        }
        projectNeighbourhood(proj16.data(), a, &L.nbh[(size_t(y) * w + x) * kNbhDims]);
      }
    });
    const auto tk = std::chrono::steady_clock::now();
    KCoherenceOptions ko;
    ko.k = in.kCoherence;
    ko.checks = in.kCoherenceChecks;
    ko.threads = threads;
    L.kcoh = buildKCoherence(L.nbh.data(), w, h, sp, ko);
    ex->kCoherenceSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - tk).count();
  }
  ex->kCoherence = in.kCoherence;
  ex->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ex;
}

}  // namespace spt::synthesis
