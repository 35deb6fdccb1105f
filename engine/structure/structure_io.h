#pragma once
// Binary structures as image files, through engine/io (OpenImageIO).
// Reading: any size, grey / grey+alpha / RGB / RGBA; luminance (structure_make.h) > 0.5 is
// foreground (white), alpha is ignored; the rows are flipped to the buffer convention (j = 0 at
// the bottom). Writing: 8-bit grey PNG, foreground 255, background 0, top row first in the file.
#include <filesystem>

#include "engine/structure/grid.h"
#include "engine/structure/structure_make.h"

namespace spt::structure {

Grid<float> readLuminance(const std::filesystem::path& path);
Binary readStructure(const std::filesystem::path& path);
void writeStructure(const std::filesystem::path& path, const Binary& structure);

// `spt structure make --exemplar photo --out structure.png [--method] [--clean R]`, minus the CLI.
MadeStructure makeStructureFile(const std::filesystem::path& photo, const std::filesystem::path& out,
                                const MakeOptions& options = {});

}  // namespace spt::structure
