// Interface of the structure database's descriptor shaders (shaders/db_*.comp; C++:
// estimator/descriptor_pass.cpp, reference: estimator/descriptor.cpp). See interface.h.
//
// Binary images are bit-packed: row y (y = 0 the bottom row) of an image of width W is
// `stride` = ceil(W / 32) words; pixel x is bit (x % 32) of word x / 32. An image is described by
// its tiles (T × T windows, T = the database's image size, or the whole image when smaller),
// each tile gets integer counts, and db_finalize.comp sums the counts of an image's tiles and
// turns them into descriptor bytes with integer arithmetic only — so the device and the C++
// reference agree exactly.
#ifndef DB_INTERFACE_H
#define DB_INTERFACE_H
#include "interface.h"

SPT_CONST(int, kDbGroupSize, 64)
SPT_CONST(int, kDbMaxDisplacements, 128)  // two-point displacements (entry 0 is (0, 0))
SPT_CONST(int, kDbChordDirections, 4)     // 0°, 90°, 45°, 135°
SPT_CONST(int, kDbChordBins, 12)          // run length L → bin min(floor(2·log2 L), 11)
SPT_CONST(int, kDbMaxDescriptorWords, 64) // descriptor bytes ≤ 256

// Counts of one tile (uint words, at tile.counts):
//   [0, 2·displacements)       per displacement k: N11 (both ends foreground), N1 (first end foreground)
//   then per direction d, phase p (0 background, 1 foreground), bin b:
//     [kDbChordBase + (d·2 + p)·kDbChordBins + b]  pixels in runs of that length bin
SPT_CONST(int, kDbChordBase, 2 * 128)
SPT_CONST(int, kDbCountWords, 2 * 128 + 4 * 2 * 12)

// ---- db_pack.comp: field slices → bits, binary = field > raw threshold (threshold_batch.comp) ----
SPT_CONST(int, kPackBindingField, 0)   // storage: float[] (PptbfBatch slices)
SPT_CONST(int, kPackBindingStats, 1)   // storage: DeviceThresholdStats (PPTBF_STATS_FIELDS) per (request, threshold)
SPT_CONST(int, kPackBindingJobs, 2)    // storage: DB_PACK_JOB_FIELDS per binary image
SPT_CONST(int, kPackBindingBits, 3)    // storage: uint[] packed images
#define DB_PACK_JOB_FIELDS(F) \
    F(uint, fieldOffset) F(int, width) F(int, height) F(uint, statsIndex) \
    F(uint, bitsOffset) F(int, stride) F(int, pad0) F(int, pad1)
#define DB_PACK_PUSH_FIELDS(F) F(int, jobs) F(int, wordsPerJob) F(int, pad0) F(int, pad1)

// ---- db_s2.comp (two-point counts) and db_chords.comp (run lengths): one tile per job ----
SPT_CONST(int, kTileBindingBits, 0)    // storage: uint[] packed images
SPT_CONST(int, kTileBindingTiles, 1)   // storage: DB_TILE_FIELDS per tile
SPT_CONST(int, kTileBindingCounts, 2)  // storage: uint[] kDbCountWords per tile
SPT_CONST(int, kTileBindingOffsets, 3) // storage: ivec2 displacement table (db_s2 only; bound in both)
#define DB_TILE_FIELDS(F) \
    F(uint, bitsOffset) F(int, stride)  /* the image's first word and row stride */ \
    F(int, x0) F(int, y0)               /* the tile's bottom-left pixel in the image */ \
    F(int, width) F(int, height)        /* the tile's size */ \
    F(uint, counts) F(int, pad)         /* first count word */
#define DB_TILE_PUSH_FIELDS(F) F(int, tiles) F(int, displacements) F(int, pad0) F(int, pad1)

// ---- db_finalize.comp: an image's tiles' counts → its descriptor bytes ----
SPT_CONST(int, kFinalBindingCounts, 0)  // storage: uint[] tile counts
SPT_CONST(int, kFinalBindingImages, 1)  // storage: DB_IMAGE_FIELDS per image
SPT_CONST(int, kFinalBindingLayout, 2)  // storage: DB_FEATURE_FIELDS per descriptor byte
SPT_CONST(int, kFinalBindingOut, 3)     // storage: uint[] per image: descriptor words, then fg count, pixel count
// One descriptor byte: byte = round(255 · num / den) (0 when den = 0), num = the sum of count
// words [a, a + na) over the image's tiles, den = that of [b, b + nb), or the image's pixels.
SPT_CONST(int, kFeatureRatio, 0)
SPT_CONST(int, kFeatureCoverage, 1)     // den = pixels
#define DB_FEATURE_FIELDS(F) F(int, kind) F(int, a) F(int, na) F(int, b) F(int, nb) F(int, pad0) F(int, pad1) F(int, pad2)
#define DB_IMAGE_FIELDS(F) \
    F(uint, firstTile) F(uint, tiles) F(uint, pixels) /* Σ tile pixels */ F(uint, outWord) /* first output word */
#define DB_FINAL_PUSH_FIELDS(F) F(int, images) F(int, words) /* descriptor words */ F(int, features) F(int, pad)

#endif
