#pragma once
// TextureTiles: texture mode (filled in by the texture commit).
namespace spt::viewer {
class TextureTiles {
 public:
  bool ready() const { return false; }
};
}  // namespace spt::viewer
