// Interface of shaders/view_tile.comp, the viewer's display shader (C++: app/viewer/compositor.h).
// See interface.h. The viewer draws the view into a buffer of packed 8-bit pixels, one dispatch
// per (tile, screen rectangle); every value it shows comes from the engine's passes (PptbfPass,
// ThresholdPass / StructurePipeline, Synthesizer): this shader only maps them to colours.
#ifndef VIEW_INTERFACE_H
#define VIEW_INTERFACE_H
#include "interface.h"

SPT_CONST(int, kViewGroupSize, 8)  // 8×8 work groups

// ---- bindings (set 0) ----
SPT_CONST(int, kViewBindingField, 0)     // storage: float field[pitch·rows] (PptbfPass value vv)
SPT_CONST(int, kViewBindingBinary, 1)    // storage: uint binary[] (ThresholdPass, 0/1)
SPT_CONST(int, kViewBindingDistance, 2)  // storage: float distance[] (JumpFloodPass, level pixels)
SPT_CONST(int, kViewBindingGuidance, 3)  // storage: GuidancePixel[] {code, χ, label, reserved}
SPT_CONST(int, kViewBindingColour, 4)    // storage: vec4 colour[] (Synthesizer maps, first map)
SPT_CONST(int, kViewBindingOut, 5)       // storage: uint view[viewWidth·viewHeight], row 0 = top
SPT_CONST(int, kViewBindingParams, 6)    // storage: VIEW_PARAMS (below)
SPT_CONST(int, kViewBindingCount, 7)

// ---- modes ----
SPT_CONST(int, kViewModeField, 0)     // grey = spt render's field byte trunc(vv / fmax · 255)
SPT_CONST(int, kViewModeBinary, 1)    // white = foreground
SPT_CONST(int, kViewModeDistance, 2)  // signed distance: warm inside, cool outside, isolines
SPT_CONST(int, kViewModeLabels, 3)    // a colour per label, background dark
SPT_CONST(int, kViewModeGuidance, 4)  // R = distance code, G = label / N, B = χ (the guidance vector)
SPT_CONST(int, kViewModeChi, 5)       // grey = χ
SPT_CONST(int, kViewModeTexture, 6)   // the synthesized colour
SPT_CONST(int, kViewModeTexturePreview, 7)  // binary → the exemplar's mean foreground / background colour
SPT_CONST(int, kViewModeCount, 8)

// The field byte thresholds: byte(v) = #{k in 1..255 : v >= fieldThreshold[k]} (entry 0 unused),
// computed on the host from normalize.h's fieldByte, so the display equals spt render's PNG
// without relying on the device's division.
SPT_CONST(int, kViewFieldThresholds, 256)

// ---- push constants of one draw ----
// Screen pixel (x, y) (y = 0 the top row) of the rectangle [x0, x1) × [y0, y1) shows tile pixel
//   i = floor(ax + x·b + 0.5),  j = floor(ay + (viewHeight − 1 − y)·b + 0.5)
// (tile pixel (0, 0) = the bottom-left of the tile's core), read at index
//   (i + offset) + (j + offset)·pitch
// of the slot's buffers; outside [0, tileSize) the pixel is left alone.
#define VIEW_PUSH_FIELDS(F) \
    F(ivec4, rect)        /* x0, y0, x1, y1 */ \
    F(float, ax) F(float, ay) F(float, b) \
    F(int, viewWidth) F(int, viewHeight) \
    F(int, tileSize) F(int, pitch) F(int, offset) \
    F(int, mode) \
    F(int, nLabels)          /* guidance mode: N; texture mode: the map's channel count */ \
    F(float, distanceScale)  /* level pixels → finest display pixels */ \
    F(int, swapRB)           /* 1: the view buffer is B, G, R, A in memory */

#endif
