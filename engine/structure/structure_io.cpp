#include "engine/structure/structure_io.h"

#include "engine/io/image_io.h"

namespace spt::structure {

Grid<float> readLuminance(const std::filesystem::path& path) {
  const io::Image image = io::readImage(path);
  return luminance(image.pixels.data(), image.width, image.height, image.channels, true);
}

Binary readStructure(const std::filesystem::path& path) { return binaryFromLuminance(readLuminance(path)); }

void writeStructure(const std::filesystem::path& path, const Binary& structure) {
  std::vector<uint8_t> bytes(structure.size());
  for (std::size_t k = 0; k < bytes.size(); ++k) bytes[k] = structure.data[k] ? 255 : 0;
  io::writeGray8BottomUp(path, structure.width, structure.height, bytes);
}

MadeStructure makeStructureFile(const std::filesystem::path& photo, const std::filesystem::path& out,
                                const MakeOptions& options) {
  MadeStructure made = makeStructure(readLuminance(photo), options);
  writeStructure(out, made.structure);
  return made;
}

}  // namespace spt::structure
