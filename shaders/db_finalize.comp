#version 460
// Structure database: the counts of an image's tiles → its descriptor, four bytes per
// invocation, byte = round(255 · num / den) in integers (estimator/descriptor.cpp finalizeCounts);
// the invocation after the last word writes the foreground and pixel counts. Layouts:
// db_interface.h.
#extension GL_GOOGLE_include_directive : require

#include "db_interface.h"

layout(local_size_x = kDbGroupSize) in;

struct Feature { DB_FEATURE_FIELDS(SPT_FIELD) };
struct Image { DB_IMAGE_FIELDS(SPT_FIELD) };
layout(std430, set = 0, binding = kFinalBindingCounts) readonly buffer Counts { uint counts[]; };
layout(std430, set = 0, binding = kFinalBindingImages) readonly buffer Images { Image images[]; };
layout(std430, set = 0, binding = kFinalBindingLayout) readonly buffer Layout { Feature features[]; };
layout(std430, set = 0, binding = kFinalBindingOut) writeonly buffer Out { uint outWords[]; };
layout(push_constant) uniform Push { DB_FINAL_PUSH_FIELDS(SPT_FIELD) } pc;

uint total(Image im, int first, int n) {
    uint s = 0u;
    for (uint t = 0u; t < im.tiles; ++t)
        for (int i = 0; i < n; ++i) s += counts[(im.firstTile + t) * uint(kDbCountWords) + uint(first + i)];
    return s;
}

void main() {
    uint gid = gl_GlobalInvocationID.x;
    uint per = uint(pc.words + 1);
    uint i = gid / per, w = gid % per;
    if (i >= uint(pc.images)) return;
    Image im = images[i];
    if (w == uint(pc.words)) {
        outWords[im.outWord + w] = total(im, 0, 1);
        outWords[im.outWord + w + 1u] = im.pixels;
        return;
    }
    uint word = 0u;
    for (int b = 0; b < 4; ++b) {
        int f = int(w) * 4 + b;
        if (f >= pc.features) break;
        Feature ft = features[f];
        uint num = total(im, ft.a, ft.na);
        uint den = ft.kind == kFeatureCoverage ? im.pixels : total(im, ft.b, ft.nb);
        uint q = den == 0u ? 0u : min((510u * num + den) / (2u * den), 255u);
        word |= q << uint(8 * b);
    }
    outWords[im.outWord + w] = word;
}
