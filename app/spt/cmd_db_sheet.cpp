// spt db sheet: a contact sheet of database samples — random sample indices of an N-sample
// database, each rendered in its database window and thresholded at a level, tiled into one PNG
// (docs/estimator.md), with each sample's categories listed on stdout.
#include <cinttypes>
#include <cstdio>

#include "app/spt/cmd_db.h"
#include "engine/io/atomic_file.h"
#include "engine/io/image_io.h"
#include "estimator/descriptor.h"
#include "estimator/sampler.h"
#include "estimator/structure_batch.h"

namespace spt::cli {

void addDbSheetCommand(CLI::App& db, Globals& g) {
  struct Args {
    uint64_t count = 150000, seed = estimator::kDefaultSeed, pick = 1;
    int samples = 64, columns = 8, level = 1;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  auto* cmd = db.add_subcommand("sheet", "Contact sheet of random database samples (binary structures at one level)");
  cmd->add_option("--out", a->out, "Output PNG")->required();
  cmd->add_option("--count", a->count, "The database's sample count N (samples are drawn from 0..N-1)")->capture_default_str();
  cmd->add_option("--samples", a->samples, "Samples on the sheet")->capture_default_str();
  cmd->add_option("--columns", a->columns, "Columns")->capture_default_str();
  cmd->add_option("--level", a->level, "Threshold level: 0 (20 %), 1 (50 %), 2 (80 %)")->capture_default_str();
  cmd->add_option("--seed", a->seed, "Sampler seed")->capture_default_str();
  cmd->add_option("--pick", a->pick, "Seed of the random choice of samples")->capture_default_str();
  cmd->callback([a, &g] {
    if (a->samples < 1 || a->samples > 1024) throw InputError("--samples: must be in 1..1024");
    if (a->columns < 1 || a->columns > 64) throw InputError("--columns: must be in 1..64");
    if (a->level < 0 || a->level >= estimator::kLevelCount) throw InputError("--level: must be 0, 1 or 2");
    if (a->count < 1) throw InputError("--count: must be positive");
    io::checkWritable(a->out);
    vk::Context ctx(contextOptions(g));
    const int S = estimator::kImageSize, gap = 4, cols = a->columns, rows = (a->samples + cols - 1) / cols;
    std::vector<estimator::StructureItem> items;
    std::vector<uint64_t> indices;
    for (int q = 0; q < a->samples; ++q) {
      const uint64_t i = estimator::sampleHash(a->pick, uint64_t(q), 300) % a->count;
      const estimator::Sample s = estimator::sampleAt(a->seed, i);
      items.push_back({s.params, s.window});
      indices.push_back(i);
    }
    estimator::StructureBatch sb(ctx, estimator::descriptorDesign(estimator::kDefaultDescriptor), S, a->samples,
                                 {estimator::kLevels[a->level]}, true);
    const estimator::StructureResult r = sb.run(items);
    io::Image sheet;
    sheet.width = cols * S + (cols + 1) * gap;
    sheet.height = rows * S + (rows + 1) * gap;
    sheet.channels = 1;
    sheet.pixels.assign(size_t(sheet.width) * sheet.height, 0.5f);
    for (int q = 0; q < a->samples; ++q) {
      const int x0 = gap + (q % cols) * (S + gap), y0 = gap + (q / cols) * (S + gap);
      const estimator::PackedImage& b = r.binaries[size_t(q)];
      for (int y = 0; y < S; ++y)
        for (int x = 0; x < S; ++x) sheet.at(x0 + x, y0 + (S - 1 - y)) = b.at(x, y) ? 1.0f : 0.0f;  // top row = highest y
      const pptbf::Params& p = items[size_t(q)].params;
      std::printf("%2d sample %-7" PRIu64 " tiling %2d shape %d mixture %d resolution %3d coverage %.2f\n", q, indices[size_t(q)],
                  p.tilingType(), p.windowShape(), p.featureMixture(), p.resolution(),
                  r.descriptors[size_t(q)].coverage());
    }
    io::writeImage(a->out, sheet, io::PixelType::U8);
  });
}

}  // namespace spt::cli
