#include "engine/structure/structure_make.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "engine/structure/edt_reference.h"

namespace spt::structure {

Grid<float> luminance(const float* px, int W, int H, int channels, bool topRowFirst) {
  if (channels < 1) throw std::invalid_argument("luminance: no channel");
  Grid<float> out(W, H);
  for (int r = 0; r < H; ++r) {
    const int j = topRowFirst ? H - 1 - r : r;
    for (int i = 0; i < W; ++i) {
      const float* p = px + (std::size_t(r) * W + i) * channels;
      out(i, j) = channels >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    }
  }
  return out;
}

Binary binaryFromLuminance(const Grid<float>& lum, float threshold) {
  Binary out(lum.width, lum.height);
  for (std::size_t k = 0; k < out.size(); ++k) out.data[k] = lum.data[k] > threshold ? 1 : 0;
  return out;
}

float otsuThreshold(const Grid<float>& lum) {
  std::array<double, 256> h{};
  for (float v : lum.data) {
    const float c = std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f);
    h[std::min(int(256.0f * c), 255)] += 1.0;
  }
  double total = 0, sumAll = 0;
  for (int b = 0; b < 256; ++b) total += h[b], sumAll += b * h[b];
  std::array<double, 256> between{};
  double w0 = 0, s0 = 0;
  for (int k = 0; k < 256; ++k) {  // dark = bins ≤ k
    w0 += h[k], s0 += k * h[k];
    const double w1 = total - w0;
    if (w0 <= 0 || w1 <= 0) continue;
    const double m0 = s0 / w0, m1 = (sumAll - s0) / w1;
    between[k] = w0 * w1 * (m0 - m1) * (m0 - m1);
  }
  int first = int(std::max_element(between.begin(), between.end()) - between.begin());
  int last = first;
  while (last + 1 < 256 && between[last + 1] == between[first]) ++last;
  const int k = (first + last) / 2;
  return float(k + 1) / 256.0f;
}

float twoMeansThreshold(const Grid<float>& lum) {
  double lo = INFINITY, hi = -INFINITY;
  for (float v : lum.data)
    if (std::isfinite(v)) lo = std::min(lo, double(v)), hi = std::max(hi, double(v));
  if (!(lo < hi)) return std::isfinite(hi) ? float(std::nextafter(hi, INFINITY)) : 0.5f;
  float t = float(0.5 * (lo + hi));
  for (int round = 0; round < 100; ++round) {
    double s[2] = {0, 0}, n[2] = {0, 0};
    for (float v : lum.data) {
      if (!std::isfinite(v)) continue;
      const int c = v >= t ? 1 : 0;
      s[c] += v, n[c] += 1;
    }
    if (n[0] == 0 || n[1] == 0) break;
    const float next = float(0.5 * (s[0] / n[0] + s[1] / n[1]));
    if (next == t) break;
    t = next;
  }
  return t;
}

Binary erodeDisk(const Binary& b, int radius) {
  if (radius <= 0) return b;
  const Grid<int64_t> toBackground = squaredEdt(complement(b));
  Binary out(b.width, b.height);
  const int64_t r2 = int64_t(radius) * radius;
  for (std::size_t k = 0; k < out.size(); ++k) out.data[k] = (b.data[k] && toBackground.data[k] > r2) ? 1 : 0;
  return out;
}

Binary dilateDisk(const Binary& b, int radius) {
  if (radius <= 0) return b;
  const Grid<int64_t> toForeground = squaredEdt(b);
  Binary out(b.width, b.height);
  const int64_t r2 = int64_t(radius) * radius;
  for (std::size_t k = 0; k < out.size(); ++k) out.data[k] = toForeground.data[k] <= r2 ? 1 : 0;
  return out;
}

Binary openDisk(const Binary& b, int radius) { return dilateDisk(erodeDisk(b, radius), radius); }
Binary closeDisk(const Binary& b, int radius) { return erodeDisk(dilateDisk(b, radius), radius); }
Binary cleanStructure(const Binary& b, int radius) { return closeDisk(openDisk(b, radius), radius); }

Binary majority3x3(const Binary& b) {
  Binary out(b.width, b.height);
  for (int j = 0; j < b.height; ++j)
    for (int i = 0; i < b.width; ++i) {
      int n = 0, fg = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (b.inside(i + dx, j + dy)) ++n, fg += b(i + dx, j + dy) ? 1 : 0;
      out(i, j) = 2 * fg >= n ? 1 : 0;
    }
  return out;
}

MadeStructure makeStructure(const Grid<float>& lum, const MakeOptions& o) {
  if (o.cleanRadius < 0) throw std::invalid_argument("structure make: negative clean radius");
  MadeStructure out;
  out.threshold = o.method == ThresholdMethod::Otsu ? otsuThreshold(lum) : twoMeansThreshold(lum);
  Binary bright(lum.width, lum.height);
  std::size_t nBright = 0;
  for (std::size_t k = 0; k < bright.size(); ++k)
    nBright += (bright.data[k] = lum.data[k] >= out.threshold ? 1 : 0);
  switch (o.foreground) {
    case ForegroundClass::Bright: out.brightIsForeground = true; break;
    case ForegroundClass::Dark: out.brightIsForeground = false; break;
    case ForegroundClass::Minority: out.brightIsForeground = 2 * nBright <= bright.size(); break;
  }
  const bool flip = out.brightIsForeground == o.invert;
  Binary s = flip ? complement(bright) : bright;
  out.structure = cleanStructure(s, o.cleanRadius);
  std::size_t nFg = 0;
  for (uint8_t v : out.structure.data) nFg += v;
  out.foregroundFraction = out.structure.size() ? double(nFg) / double(out.structure.size()) : 0.0;
  return out;
}

}  // namespace spt::structure
