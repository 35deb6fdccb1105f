#include "app/spt/synth_output.h"

namespace spt::cli {

SynthOutputs::SynthOutputs(const io::StagedDirectory& dir, const synthesis::Session& session, int width, int band)
    : session_(session), width_(width), height_(session.recipe().height), band_(band),
      originX_(session.recipe().originX), originY_(session.recipe().originY) {
  const synthesis::Recipe& r = session.recipe();
  const synthesis::SessionInputs& in = session.inputs();
  auto add = [&](const std::string& file, int channels, io::PixelType type) {
    Out o{file, channels, std::make_unique<io::ImageStreamWriter>(dir.file(file), width_, height_, channels, type), {}};
    o.band.resize(size_t(band_) * width_ * channels);
    outs_.push_back(std::move(o));
  };
  const OutputKind albedo = outputKindOf(r.exemplar, in.exemplar);
  add("albedo." + albedo.ext, in.exemplar.channels, albedo.type);
  for (size_t i = 0; i < r.maps.size(); ++i) {
    const OutputKind k = outputKindOf(r.maps[i].path, in.maps[i]);
    add(r.maps[i].name + "." + k.ext, in.maps[i].channels, k.type);
  }
  nMaps_ = 1 + r.maps.size();
  coordsOut_ = outs_.size();
  add("coords.exr", 3, io::PixelType::F32);
  add("structure.png", 1, io::PixelType::U8);
  add("band.png", 1, io::PixelType::U8);
}

void SynthOutputs::add(const synthesis::SessionTile& tile) {
  const synthesis::Rect& t = tile.rect;
  const synthesis::SynthesisResult& r = tile.result;
  const int exH = session_.exemplar().height;
  for (int y = 0; y < t.h; ++y) {
    const int bandRow = t.h - 1 - y;  // file order inside the band
    for (int x = 0; x < t.w; ++x) {
      const size_t src = size_t(y) * t.w + x;
      const size_t col = size_t(t.x0 - originX_ + x);
      for (size_t m = 0; m < nMaps_; ++m) {
        Out& o = outs_[m];
        const glm::vec4 v = r.maps[m][src];
        float* d = &o.band[(size_t(bandRow) * width_ + col) * o.channels];
        if (o.channels == 1) d[0] = v.r;
        else if (o.channels == 2) { d[0] = v.r; d[1] = v.a; }
        else for (int c = 0; c < o.channels; ++c) d[c] = v[c];
      }
      const glm::ivec2 f = synthesis::fileCoordinate(r.coords[src], exH);
      float* c = &outs_[coordsOut_].band[(size_t(bandRow) * width_ + col) * 3];
      c[0] = float(f.x);
      c[1] = float(f.y);
      c[2] = 0.0f;
      const glm::vec4 g = tile.guidance[src];
      outs_[coordsOut_ + 1].band[size_t(bandRow) * width_ + col] = g.x > 0.0f ? 1.0f : 0.0f;
      outs_[coordsOut_ + 2].band[size_t(bandRow) * width_ + col] = g.z == 0.0f ? 1.0f : 0.0f;
    }
  }
  filled_ += t.w;
  if (filled_ == width_) {  // the band is complete
    for (Out& o : outs_) o.writer->writeRows(t.h, o.band.data());
    filled_ = 0;
  }
}

void SynthOutputs::finish() {
  for (Out& o : outs_) o.writer->finish();
}

}  // namespace spt::cli
