#pragma once
// Compositor: the view from the tile cache. Each slot keeps its tile's DISPLAY — the values
// colour-mapped by mode into packed 8-bit pixels (shaders/view_tile.comp) — made once per change
// of the tile or the mode. Every frame the view buffer is filled from the displays: tiles shown
// 1:1 (the view's scale is the tile's, on its pixel lattice: every power-of-two zoom) by buffer
// copies, the others (previews, in-between scales) by shaders/view_resample.comp, batched: the
// draws before the layer barrier in one dispatch, those after it in another. The view buffer
// is then copied into the swapchain image (Dear ImGui draws on top) and, for screenshots, into a
// host-visible buffer: a screenshot is the view alone, exactly as shown.
// The fine tiles shown 1:1 go straight from their displays into the swapchain image, one
// strided region each, over the view buffer's copy: on lavapipe every region of a copy costs
// ≈ 0.4 µs however small, and a view buffer of rows (buffers have no row pitch) took a region per
// tile row — 8.4 k regions, 3.5 ms of a 1280×720 frame. The view buffer then holds the background,
// the previews and the resampled tiles (kept across incremental frames); a frame with a view
// screenshot also copies the 1:1 tiles into it, row by row, so that the screenshot has them.
#include <glm/vec4.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "app/viewer/view_camera.h"
#include "engine/vk/buffer.h"
#include "engine/vk/pipeline.h"

namespace spt::viewer {

struct Slot;

namespace gpu {
using ivec4 = glm::ivec4;
#include "shaders/include/view_interface.h"
struct TilePush {
  VIEW_TILE_PUSH_FIELDS(SPT_FIELD)
};
struct ResamplePush {
  VIEW_RESAMPLE_PUSH_FIELDS(SPT_FIELD)
};
static_assert(sizeof(TilePush) == 5 * 4);
static_assert(sizeof(ResamplePush) == 4 * 4);
}  // namespace gpu

// The display constants every tile conversion reads.
struct ViewParams {
  std::array<float, 256> fieldThreshold{};  // see view_interface.h
  glm::vec4 previewForeground{0.8f, 0.8f, 0.8f, 1.0f};
  glm::vec4 previewBackground{0.2f, 0.2f, 0.2f, 1.0f};
  bool operator==(const ViewParams&) const = default;
};

// One tile to draw: its slot, geometry (pixel (0, 0) of the core at world (wx, wy), `scale` world
// units per tile pixel) and the screen rectangle it may write (x0, y0, x1, y1).
struct TileDraw {
  Slot* slot = nullptr;
  uint64_t contentVersion = 0;  // the tile's, to know when its display is stale
  double wx = 0, wy = 0, scale = 1;
  int size = 0;
  int mode = 0;        // view_interface.h kViewMode*
  int nLabels = 1;     // guidance: N; texture: the map's channels
  glm::ivec4 clip{0};
  int position = -1;   // the view position (fine tile place) it is drawn for (incremental frames)
  bool sameAs(const TileDraw& o) const {
    return slot == o.slot && contentVersion == o.contentVersion && wx == o.wx && wy == o.wy && scale == o.scale &&
           size == o.size && mode == o.mode && nLabels == o.nLabels && clip == o.clip;
  }
};

class Compositor {
 public:
  explicit Compositor(vk::Context& ctx);
  ~Compositor();

  // Starts a frame of width × height: the view buffer large enough, the params if they changed
  // (every display is then remade), the view cleared to the background.
  // `clear`: false keeps last frame's pixels (an incremental frame redraws only what changed).
  // `viewShot`: this frame's view buffer goes to the readback (copyToReadback): it gets the 1:1
  // fine tiles too.
  void begin(VkCommandBuffer cmd, int width, int height, bool bgra, const ViewParams& params, bool clear = true,
             bool viewShot = false);
  // After begin(clear = false): the view buffer's pixels shifted, new (x, y) = old (x + kx, y − ky),
  // the background where nothing was (a pan by whole pixels; the draws then redo only the edges).
  void scroll(VkCommandBuffer cmd, int kx, int ky);
  // Whether the view buffer still holds the last frame as drawn (same size, buffer, params).
  bool canKeep(int width, int height, bool bgra, const ViewParams& params) const;
  // Records the conversion of the draw's slot if its display is stale; returns whether it did.
  // Call for every draw of the frame, then displaysReady(), then draw().
  bool prepare(VkCommandBuffer cmd, const TileDraw& d);
  void displaysReady(VkCommandBuffer cmd);
  // `redraw`: whether the view buffer needs the draw again (false: an incremental frame kept it).
  // A fine tile shown 1:1 (after layerBarrier) is drawn into the swapchain image every frame
  // (copyToImage), whatever `redraw` says.
  void draw(VkCommandBuffer cmd, const ViewCamera& cam, const TileDraw& d, bool redraw = true);
  // Between the previews and the fine tiles: the fine tiles win where both write. Records the
  // previews' resample batch first.
  void layerBarrier(VkCommandBuffer cmd);
  // After the draws: the view buffer, then the 1:1 fine tiles, into `image` (left in
  // TRANSFER_DST_OPTIMAL for the render pass).
  void copyToImage(VkCommandBuffer cmd, VkImage image);
  // After the draws: the view into the readback buffer (readbackRgb() once the sequence finished).
  // Like copyToImage, records the resample batch still pending first.
  void copyToReadback(VkCommandBuffer cmd);
  // RGB8, top row first, of the last copyToReadback.
  std::vector<uint8_t> readbackRgb() const;
  // After the render pass: the presented image (view + panels) into the readback buffer, back in
  // PRESENT_SRC layout (window screenshots; readbackRgb() then gives it).
  void copyImageToReadback(VkCommandBuffer cmd, VkImage image);
  int width() const { return width_; }
  int height() const { return height_; }
  int conversions() const { return conversions_; }
  int copies() const { return copies_; }
  int resamples() const { return resamples_; }

 private:
  vk::ComputePipeline& tilePipeline(int mode);
  void makeSets(Slot& slot);
  // The resampled draws recorded since the last flush, in one dispatch: their displays copied
  // into the atlas (each once), the draw and work-group tables updated after this frame's earlier
  // batch (nothing a recorded dispatch reads is rewritten).
  void flushResamples(VkCommandBuffer cmd);
  struct BatchDraw {
    const vk::Buffer* display;
    int size;
    glm::ivec4 rect;
    float ax, ay, b;
  };
  std::vector<BatchDraw> batch_;
  vk::Buffer atlas_, draws_, groups_;  // grown as needed (words, kResampleDrawTexels texels, words)
  VkDescriptorSet batchSet_ = VK_NULL_HANDLE;
  uint64_t batchSetView_ = 0;  // viewGeneration_ of batchSet_
  size_t atlasUsed_ = 0, drawsUsed_ = 0, groupsUsed_ = 0;  // this frame's, in words / draws / groups
  std::vector<uint32_t> drawWords_, groupWords_;
  // flushResamples' working lists (kept: no allocation per frame once grown).
  std::vector<std::pair<const vk::Buffer*, size_t>> placed_;
  std::vector<size_t> offsetOf_;
  std::vector<bool> firstUse_;
  vk::Context& ctx_;
  // One conversion pipeline per mode (specialization constant 0); the sets, made from the first,
  // fit them all (identically defined set layouts).
  std::vector<std::unique_ptr<vk::ComputePipeline>> tilePipelines_;
  vk::ComputePipeline resample_;
  vk::Buffer view_, readback_, params_, dummy_;
  vk::Buffer scratch_;  // scroll()'s shifted copy
  uint64_t viewGeneration_ = 1, paramsGeneration_ = 0;
  int width_ = 0, height_ = 0, readWidth_ = 0, readHeight_ = 0;
  bool bgra_ = false, readBgra_ = false, haveParams_ = false, fineLayer_ = false, viewShot_ = false;
  ViewParams lastParams_{};
  int conversions_ = 0, copies_ = 0, resamples_ = 0;
  std::vector<VkBufferCopy> regions_;
  // The 1:1 fine tiles of this frame, for copyToImage: display buffer and region.
  std::vector<std::pair<VkBuffer, VkBufferImageCopy>> direct_;
};

}  // namespace spt::viewer
