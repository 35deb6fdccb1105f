#version 460
// Structure database: two-point coincidence counts of one tile at one displacement d per
// invocation — N11 = #{p : p and p + d foreground}, N1 = #{p : p foreground}, over the pixels p
// with both p and p + d in the tile — 32 pixels at a time on the packed bits. C++ reference:
// estimator/descriptor.cpp referenceTileCounts (per pixel). Layouts: db_interface.h.
#extension GL_GOOGLE_include_directive : require

#include "db_interface.h"

layout(local_size_x = kDbGroupSize) in;

struct Tile { DB_TILE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kTileBindingBits) readonly buffer Bits { uint bits[]; };
layout(std430, set = 0, binding = kTileBindingTiles) readonly buffer Tiles { Tile tiles[]; };
layout(std430, set = 0, binding = kTileBindingCounts) writeonly buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kTileBindingOffsets) readonly buffer Offsets { ivec2 offsets[]; };
layout(push_constant) uniform Push { DB_TILE_PUSH_FIELDS(SPT_FIELD) } pc;

// 32 pixels of an image row starting at pixel `pos` (any integer; pixels outside the row are 0).
uint bits32(uint row, int stride, int pos) {
    int w = pos >> 5, s = pos & 31;
    uint lo = (w >= 0 && w < stride) ? bits[row + uint(w)] : 0u;
    if (s == 0) return lo;
    uint hi = (w + 1 >= 0 && w + 1 < stride) ? bits[row + uint(w + 1)] : 0u;
    return (lo >> uint(s)) | (hi << uint(32 - s));
}

void main() {
    uint gid = gl_GlobalInvocationID.x;
    uint t = gid / uint(pc.displacements), k = gid % uint(pc.displacements);
    if (t >= uint(pc.tiles)) return;
    Tile tile = tiles[t];
    ivec2 d = offsets[k];
    // First ends p = (x, y) with p and p + d inside the tile.
    int xlo = max(0, -d.x), xhi = min(tile.width, tile.width - d.x);
    int ylo = max(0, -d.y), yhi = min(tile.height, tile.height - d.y);
    uint n11 = 0u, n1 = 0u;
    for (int y = ylo; y < yhi; ++y) {
        uint rowA = tile.bitsOffset + uint((tile.y0 + y) * tile.stride);
        uint rowB = tile.bitsOffset + uint((tile.y0 + y + d.y) * tile.stride);
        for (int xs = xlo & ~31; xs < xhi; xs += 32) {
            int a = max(xlo, xs) - xs, b = min(xhi, xs + 32) - xs;  // valid bits [a, b) of this chunk
            uint mask = (b - a == 32) ? 0xFFFFFFFFu : (((1u << uint(b - a)) - 1u) << uint(a));
            uint A = bits32(rowA, tile.stride, tile.x0 + xs) & mask;
            uint B = bits32(rowB, tile.stride, tile.x0 + xs + d.x);
            n1 += uint(bitCount(A));
            n11 += uint(bitCount(A & B));
        }
    }
    counts[tile.counts + 2u * k] = n11;
    counts[tile.counts + 2u * k + 1u] = n1;
}
