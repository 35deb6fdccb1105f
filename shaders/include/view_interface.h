// Interface of the viewer's display shaders (C++: app/viewer/compositor.h). See interface.h.
//   view_tile.comp      a tile's values → its display buffer (packed 8-bit pixels, colour-mapped by
//                       mode), once per change of the tile or of the mode;
//   view_resample.comp  display buffers → the view, where a tile is not drawn 1:1 (previews,
//                       scales between powers of two); 1:1 tiles are copied (vkCmdCopyBuffer).
// Every value shown comes from the engine's passes (PptbfPass, ThresholdPass / StructurePipeline,
// Synthesizer): these shaders only map values to colours and move pixels.
#ifndef VIEW_INTERFACE_H
#define VIEW_INTERFACE_H
#include "interface.h"

SPT_CONST(int, kViewGroupX, 32)  // 32×8 work groups (llvmpipe pays per group)
SPT_CONST(int, kViewGroupY, 8)

// ---- view_tile.comp bindings (set 0) ----
SPT_CONST(int, kTileBindingField, 0)     // storage: float field[pitch·pitch] (PptbfPass value vv)
SPT_CONST(int, kTileBindingBinary, 1)    // storage: uint binary[] (ThresholdPass, 0/1)
SPT_CONST(int, kTileBindingDistance, 2)  // storage: float distance[] (JumpFloodPass)
SPT_CONST(int, kTileBindingGuidance, 3)  // storage: GuidancePixel[] {code, χ, label, reserved}
SPT_CONST(int, kTileBindingColour, 4)    // storage: vec4 colour[] (Synthesizer, the first map)
SPT_CONST(int, kTileBindingDisplay, 5)   // storage: uint display[size·size], row 0 = the tile's TOP row
SPT_CONST(int, kTileBindingParams, 6)    // storage: the display constants (below)
SPT_CONST(int, kTileBindingCount, 7)

// ---- modes: view_tile.comp's specialization constant 0 ----
SPT_CONST(int, kViewModeField, 0)     // grey = spt render's field byte trunc(vv / fmax · 255)
SPT_CONST(int, kViewModeBinary, 1)    // white = foreground
SPT_CONST(int, kViewModeDistance, 2)  // signed distance: warm inside, cool outside, isolines
// labels, guidance, χ: the pixels of spt structure render's labels.png, guidance.png (Fig. 2's
// encoding: R / G = inside / outside strength, B = label / N) and chi.png
SPT_CONST(int, kViewModeLabels, 3)    // a colour per label, background black
SPT_CONST(int, kViewModeGuidance, 4)  // Fig. 2: R = 100 + 150·inside strength, G = outside, B = 55 + 200·label/N
SPT_CONST(int, kViewModeChi, 5)       // grey = χ (255 = 1)
SPT_CONST(int, kViewModeTexture, 6)   // the synthesized colour
SPT_CONST(int, kViewModeTexturePreview, 7)  // binary → the exemplar's mean foreground / background colour
SPT_CONST(int, kViewModeCount, 8)

// The field byte thresholds: byte(v) = #{k in 1..255 : v >= fieldThreshold[k]} (entry 0 unused),
// computed on the host from normalize.h's fieldByte, so the display equals spt render's PNG
// without relying on the device's division.
SPT_CONST(int, kViewFieldThresholds, 256)

// Tile pixel (i, j) (j = 0 the bottom row of the core) is read at (i + offset) + (j + offset)·pitch.
#define VIEW_TILE_PUSH_FIELDS(F) \
    F(int, size) F(int, pitch) F(int, offset) \
    F(int, nLabels)   /* guidance mode: N; texture mode: the map's channel count */ \
    F(int, swapRB)    /* 1: the display is B, G, R, A in memory (the swapchain's order) */

// ---- view_resample.comp: every resampled draw of a batch in one dispatch ----
// Binding 0: the drawn tiles' displays one after another (the atlas, one word per pixel); 1: the
// draws, kResampleDrawTexels RGBA32 texels each; 2: per work group, the index of its draw; 3: the
// view (write). Draw d (texels 3d .. 3d + 2):
//   {rect.x0, rect.y0, rect.x1, rect.y1}, {ax, ay, b (float bits), size}, {atlas offset,
//   first group, groups per row, 0}.
// Work group firstGroup + k covers the 32×8 block (k mod groupsPerRow, k div groupsPerRow) of
// the rect. Screen pixel (x, y) (y = 0 the top row) of [x0, x1) × [y0, y1) shows tile pixel
//   i = floor(ax + x·b + 0.5),  j = floor(ay + (viewHeight − 1 − y)·b + 0.5)
// (tile pixel (0, 0) = the bottom-left of the tile's core; display row size − 1 − j); outside
// [0, size) the pixel is left alone. (One dispatch for all: on lavapipe a dispatch costs
// ≈ 0.15 ms of its own, and a pan into unseen plane drew 80–100 previews a frame.)
SPT_CONST(int, kResampleBindingAtlas, 0)
SPT_CONST(int, kResampleBindingDraws, 1)
SPT_CONST(int, kResampleBindingGroups, 2)
SPT_CONST(int, kResampleBindingView, 3)
SPT_CONST(int, kResampleDrawTexels, 3)
#define VIEW_RESAMPLE_PUSH_FIELDS(F) \
    F(int, viewWidth) F(int, viewHeight) F(int, firstGroup) F(int, groups)

#endif
