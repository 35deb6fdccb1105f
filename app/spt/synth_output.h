#pragma once
// The files of `spt synth`: albedo.<ext> (the kind of file the exemplar is), <name>.<ext> per
// map, coords.exr, structure.png and band.png, streamed in bands of tile rows as the session's
// tiles arrive (rows of tiles from the top, left to right), so memory stays bounded.
#include <memory>
#include <string>
#include <vector>

#include "engine/io/image_io.h"
#include "engine/io/image_stream.h"
#include "engine/io/staged_dir.h"
#include "engine/synthesis/session.h"

namespace spt::cli {

struct OutputKind {
  std::string ext;
  io::PixelType type;
};
// The output kind of a map read from `input`: EXR for EXR or float files, else PNG 8/16-bit.
OutputKind outputKindOf(const std::filesystem::path& input, const io::Image& im);
double nowSeconds();

class SynthOutputs {
 public:
  // `band`: rows per band (the tile size, or the height when smaller).
  SynthOutputs(const io::StagedDirectory& dir, const synthesis::Session& session, int width, int band);
  void add(const synthesis::SessionTile& tile);  // tiles of a band left to right, bands top-down
  void finish();

 private:
  struct Out {
    std::string file;
    int channels;
    std::unique_ptr<io::ImageStreamWriter> writer;
    std::vector<float> band;
  };
  const synthesis::Session& session_;
  int width_, height_, band_, originX_, originY_;
  size_t nMaps_, coordsOut_;
  std::vector<Out> outs_;
  int filled_ = 0;  // columns of the current band received
};

}  // namespace spt::cli
