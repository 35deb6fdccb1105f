#version 460
// Structure database: run (chord) lengths of one tile along one direction per invocation
// (0°, 90°, 45°, 135°): every maximal run of equal pixels on every line of the tile adds its
// length to the bin of (direction, phase, chordBin(length)). The loop nest visits each pixel once
// (tile width · height ≤ 65535: llvmpipe stops longer loop nests). C++ reference:
// estimator/descriptor.cpp referenceTileCounts. Layouts: db_interface.h.
#extension GL_GOOGLE_include_directive : require

#include "db_interface.h"

layout(local_size_x = kDbGroupSize) in;

struct Tile { DB_TILE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kTileBindingBits) readonly buffer Bits { uint bits[]; };
layout(std430, set = 0, binding = kTileBindingTiles) readonly buffer Tiles { Tile tiles[]; };
layout(std430, set = 0, binding = kTileBindingCounts) buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kTileBindingOffsets) readonly buffer Offsets { ivec2 offsets[]; };
layout(push_constant) uniform Push { DB_TILE_PUSH_FIELDS(SPT_FIELD) } pc;

uint hist[2 * kDbChordBins];

int chordBin(uint len) {
    int m = findMSB(len);
    int hb = (len * len >= (1u << uint(2 * m + 1))) ? 1 : 0;
    return clamp(2 * m + hb - 1, 0, kDbChordBins - 1);
}

bool pixel(Tile t, int x, int y) {
    int X = t.x0 + x;
    return ((bits[t.bitsOffset + uint((t.y0 + y) * t.stride + (X >> 5))] >> uint(X & 31)) & 1u) != 0u;
}

void main() {
    uint gid = gl_GlobalInvocationID.x;
    uint t = gid / uint(kDbChordDirections), dir = gid % uint(kDbChordDirections);
    if (t >= uint(pc.tiles)) return;
    Tile tile = tiles[t];
    for (int i = 0; i < 2 * kDbChordBins; ++i) hist[i] = 0u;
    int W = tile.width, H = tile.height;
    // Lines: rows (dir 0), columns (1), diagonals from the bottom row then the left (2) or the
    // right (3) column. Line l starts at (sx0, sy0) and steps by (sx, sy).
    int sx = dir == 1u ? 0 : (dir == 3u ? -1 : 1), sy = dir == 0u ? 0 : 1;
    int lines = dir == 0u ? H : (dir == 1u ? W : W + H - 1);
    for (int l = 0; l < lines; ++l) {
        int x, y;
        if (dir == 0u) { x = 0; y = l; }
        else if (dir == 1u) { x = l; y = 0; }
        else if (l < W) { x = dir == 2u ? l : W - 1 - l; y = 0; }
        else { x = dir == 2u ? 0 : W - 1; y = l - W + 1; }
        bool phase = pixel(tile, x, y);
        uint len = 0u;
        while (x >= 0 && x < W && y < H) {
            bool v = pixel(tile, x, y);
            if (v != phase) {
                hist[(phase ? kDbChordBins : 0) + chordBin(len)] += len;
                phase = v;
                len = 0u;
            }
            ++len;
            x += sx;
            y += sy;
        }
        hist[(phase ? kDbChordBins : 0) + chordBin(len)] += len;
    }
    uint base = tile.counts + uint(kDbChordBase) + dir * uint(2 * kDbChordBins);
    for (int i = 0; i < 2 * kDbChordBins; ++i) counts[base + uint(i)] = hist[i];
}
