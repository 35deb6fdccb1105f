#pragma once
// A W×H grid of values in the project's buffer convention: row-major, index i + j·W, j = 0 is the
// bottom row (PNG row r is buffer row H−1−r, spec §7.3). Used by every C++ structure reference.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace spt::structure {

template <class T>
struct Grid {
  int width = 0;
  int height = 0;
  std::vector<T> data;

  Grid() = default;
  Grid(int w, int h, T fill = T{}) : width(w), height(h), data(checkedSize(w, h), fill) {}

  std::size_t size() const { return data.size(); }
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::size_t index(int i, int j) const { return std::size_t(i) + std::size_t(j) * std::size_t(width); }
  T& operator()(int i, int j) { return data[index(i, j)]; }
  const T& operator()(int i, int j) const { return data[index(i, j)]; }

  // The sub-grid [x0, x0+w) × [y0, y0+h); it must lie inside this grid.
  Grid crop(int x0, int y0, int w, int h) const {
    if (x0 < 0 || y0 < 0 || w < 0 || h < 0 || x0 + w > width || y0 + h > height)
      throw std::out_of_range("Grid::crop: rectangle outside the grid");
    Grid out(w, h);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) out(i, j) = (*this)(x0 + i, y0 + j);
    return out;
  }

 private:
  static std::size_t checkedSize(int w, int h) {
    if (w < 0 || h < 0) throw std::invalid_argument("Grid: negative size");
    return std::size_t(w) * std::size_t(h);
  }
};

// A binary structure: 1 = foreground (white in the PNGs), 0 = background.
using Binary = Grid<uint8_t>;

}  // namespace spt::structure
