// Transition maps t(X, Y) (transition.h).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "engine/io/image_io.h"
#include "engine/pptbf/transition.h"

namespace spt::pptbf {
namespace {

std::vector<double> numbers(const std::string& text, size_t count, const std::string& option, const std::string& form) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size())
      throw TransitionError(option + ": '" + tok + "' is not a number (expected " + form + ")");
    if (!std::isfinite(x)) throw TransitionError(option + ": " + tok + " is not finite (expected " + form + ")");
    v.push_back(x);
  }
  if (v.size() != count)
    throw TransitionError(option + ": " + std::to_string(v.size()) + " numbers given, " + std::to_string(count) +
                          " expected (" + form + ")");
  return v;
}

double clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

}  // namespace

TransitionMap constantTransition(double t, const std::string& option) {
  if (!std::isfinite(t) || t < 0.0 || t > 1.0) {
    std::ostringstream os;
    os << option << ": " << t << " is outside the allowed range [0, 1]";
    throw TransitionError(os.str());
  }
  TransitionMap m;
  m.kind = TransitionMap::Kind::Constant;
  m.t = t;
  std::ostringstream os;
  os.precision(17);
  os << t;
  m.spec = os.str();
  return m;
}

TransitionMap parseTransition(const std::string& spec, const std::string& option) {
  TransitionMap m;
  m.spec = spec;
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "linear") {
    const auto v = numbers(rest, 4, option, "linear:X0,Y0,X1,Y1");
    m.kind = TransitionMap::Kind::Linear;
    m.x0 = v[0], m.y0 = v[1], m.x1 = v[2], m.y1 = v[3];
    if (m.x0 == m.x1 && m.y0 == m.y1)
      throw TransitionError(option + ": linear band of width 0 (X0,Y0 = X1,Y1); give two different points");
  } else if (kind == "radial") {
    const auto v = numbers(rest, 4, option, "radial:CX,CY,R0,R1");
    m.kind = TransitionMap::Kind::Radial;
    m.x0 = v[0], m.y0 = v[1], m.x1 = v[2], m.y1 = v[3];
    if (m.x1 < 0.0) throw TransitionError(option + ": radial R0 = " + std::to_string(m.x1) + " is negative (allowed: 0 ≤ R0 < R1)");
    if (!(m.y1 > m.x1))
      throw TransitionError(option + ": radial band of width " + std::to_string(m.y1 - m.x1) +
                            " (R1 must be greater than R0)");
  } else if (kind == "image") {
    const size_t c2 = rest.rfind(':');
    if (c2 == std::string::npos || c2 == 0)
      throw TransitionError(option + ": expected image:FILE:X0,Y0,W,H");
    m.kind = TransitionMap::Kind::Image;
    m.imageFile = rest.substr(0, c2);
    const auto v = numbers(rest.substr(c2 + 1), 4, option, "image:FILE:X0,Y0,W,H");
    m.x0 = v[0], m.y0 = v[1], m.x1 = v[2], m.y1 = v[3];
    if (!(m.x1 > 0.0) || !(m.y1 > 0.0))
      throw TransitionError(option + ": image rectangle of size " + std::to_string(m.x1) + "x" + std::to_string(m.y1) +
                            " (W and H must be > 0)");
    io::Image img;
    try {
      img = io::readImage(m.imageFile, size_t(1) << 26);
    } catch (const std::exception& e) {
      throw TransitionError(option + ": map image cannot be read: " + e.what());
    }
    m.imageWidth = img.width;
    m.imageHeight = img.height;
    m.image.resize(size_t(img.width) * img.height);
    // Grey = the mean of the colour channels (alpha ignored), rows bottom-up.
    const int cc = img.channels >= 3 ? 3 : 1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        double s = 0;
        for (int c = 0; c < cc; ++c) s += img.at(x, img.height - 1 - y, c);
        m.image[size_t(y) * img.width + x] = float(clamp01(s / cc));
      }
  } else {
    throw TransitionError(option + ": '" + spec + "' is not a transition (expected linear:X0,Y0,X1,Y1, radial:CX,CY,R0,R1 or image:FILE:X0,Y0,W,H)");
  }
  return m;
}

TransitionMap transitionFromText(const std::string& text) {
  char* end = nullptr;
  const double t = std::strtod(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size()) return constantTransition(t, "transition");
  return parseTransition(text, "transition");
}

double TransitionMap::at(double X, double Y) const {
  switch (kind) {
    case Kind::Constant: return t;
    case Kind::Linear: {
      const double dx = x1 - x0, dy = y1 - y0;
      return clamp01(((X - x0) * dx + (Y - y0) * dy) / (dx * dx + dy * dy));
    }
    case Kind::Radial: {
      const double r = std::hypot(X - x0, Y - y0);
      return clamp01((r - x1) / (y1 - x1));
    }
    case Kind::Image: {
      // Bilinear over pixel centres; the rectangle maps onto [0, w) × [0, h) image pixels.
      const double u = (X - x0) / x1 * imageWidth, v = (Y - y0) / y1 * imageHeight;
      if (u < 0.0 || v < 0.0 || u >= imageWidth || v >= imageHeight) return 0.0;
      const double fx = std::clamp(u - 0.5, 0.0, double(imageWidth - 1));
      const double fy = std::clamp(v - 0.5, 0.0, double(imageHeight - 1));
      const int ix = std::min(int(fx), imageWidth - 1), iy = std::min(int(fy), imageHeight - 1);
      const int ix1 = std::min(ix + 1, imageWidth - 1), iy1 = std::min(iy + 1, imageHeight - 1);
      const double ax = fx - ix, ay = fy - iy;
      auto px = [&](int x, int y) { return double(image[size_t(y) * imageWidth + x]); };
      const double a = px(ix, iy) * (1 - ax) + px(ix1, iy) * ax;
      const double b = px(ix, iy1) * (1 - ax) + px(ix1, iy1) * ax;
      return clamp01(a * (1 - ay) + b * ay);
    }
  }
  return 0.0;
}

namespace {
float margin(float v, const BlendSide& s) {
  const float d = v - s.threshold;
  return d >= 0.0f ? d / s.above : d / s.below;
}
}  // namespace

float transitionBlend(float a, float b, float t, const BlendSide& sa, const BlendSide& sb) {
  if (t == 0.0f) return a;
  if (t == 1.0f) return b;
  if (a == b && sa == sb) return a;
  const float m = ((1.0f - t) * margin(a, sa)) + (t * margin(b, sb));
  const float T = (sa.threshold * (1.0f - t)) + (sb.threshold * t);
  const float u = m >= 0.0f ? (sa.above * (1.0f - t)) + (sb.above * t) : (sa.below * (1.0f - t)) + (sb.below * t);
  return T + u * m;
}

BlendSide blendSide(std::span<const float> statsField, float threshold) {
  std::vector<float> lo, hi;
  for (float v : statsField) {
    if (!std::isfinite(v)) continue;
    if (v >= threshold) hi.push_back(v - threshold);
    else lo.push_back(threshold - v);
  }
  auto median = [](std::vector<float>& d) {
    if (d.empty()) return 0.0f;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  float below = median(lo), above = median(hi);
  if (!(below > 0.0f)) below = above > 0.0f ? above : 1.0f;
  if (!(above > 0.0f)) above = below;
  return {threshold, below, above};
}

std::vector<float> transitionField(const TransitionMap& map, const Window& window) {
  std::vector<float> t(size_t(window.width) * window.height);
  for (int j = 0; j < window.height; ++j) {
    const double Y = window.oy + double(j) * window.scale;
    for (int i = 0; i < window.width; ++i)
      t[size_t(j) * window.width + i] = float(map.at(window.ox + double(i) * window.scale, Y));
  }
  return t;
}

}  // namespace spt::pptbf
