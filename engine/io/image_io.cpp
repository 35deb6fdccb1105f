#include "engine/io/image_io.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>

#include "engine/io/atomic_file.h"
#include "engine/io/oiio/oiio_plugin.h"
#include "engine/io/png_codec.h"

namespace spt::io {
namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// libspt_oiio.so: beside the executable, else where the build put it.
struct OiioPlugin {
  decltype(&spt_oiio_read) read = nullptr;
  decltype(&spt_oiio_write) write = nullptr;
  std::string error;
};
const OiioPlugin& oiioPlugin() {
  static OiioPlugin plugin;
  static std::once_flag once;
  std::call_once(once, [] {
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path() / "libspt_oiio.so");
#ifdef SPT_OIIO_PLUGIN_PATH
    candidates.push_back(SPT_OIIO_PLUGIN_PATH);
#endif
    for (const fs::path& p : candidates) {
      void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        plugin.error = ::dlerror();
        continue;
      }
      plugin.read = reinterpret_cast<decltype(&spt_oiio_read)>(::dlsym(h, "spt_oiio_read"));
      plugin.write = reinterpret_cast<decltype(&spt_oiio_write)>(::dlsym(h, "spt_oiio_write"));
      if (plugin.read && plugin.write) return;
      plugin.error = p.string() + ": not the spt OpenImageIO plugin";
    }
    if (plugin.error.empty()) plugin.error = "libspt_oiio.so not found";
  });
  return plugin;
}

const OiioPlugin& requirePlugin(const fs::path& path) {
  const OiioPlugin& p = oiioPlugin();
  if (!p.read)
    throw IoError(path.string() + ": not PNG or EXR, and the OpenImageIO plugin for other formats is missing (" +
                  p.error + ")");
  return p;
}

// The other formats, through the plugin (OpenImageIO associates alpha unless asked not to).
Image readOther(const fs::path& path, size_t maxPixels, bool unassociatedAlpha, int* alphaChannel) {
  const OiioPlugin& p = requirePlugin(path);
  Image img;
  SptOiioImage info{};
  char error[512] = "";
  auto alloc = [](void* ctx, size_t n) {
    auto* v = static_cast<std::vector<float>*>(ctx);
    v->resize(n);
    return v->data();
  };
  if (!p.read(path.c_str(), maxPixels, unassociatedAlpha ? 1 : 0, &info, alloc, &img.pixels, error, sizeof error))
    throw IoError(path.string() + ": " + error);
  img.width = info.width;
  img.height = info.height;
  img.channels = info.channels;
  img.bitsPerChannel = info.bitsPerChannel;
  if (alphaChannel) *alphaChannel = info.alphaChannel;
  return img;
}

void writeWith(const fs::path& path, int width, int height, int channels, PixelType type,
               const std::function<void(ScanlineWriter&)>& rows) {
  checkWritable(path);
  const std::string ext = lowerExtension(path);
  writeAtomically(path, [&](const fs::path& tmp) {
    std::unique_ptr<ScanlineWriter> w;
    if (ext == ".png") w = makePngWriter(tmp, path.string(), width, height, channels, type);
    else if (ext == ".exr") w = makeExrWriter(tmp, path.string(), width, height, channels);
    if (w) {
      rows(*w);
      w->finish();
      return;
    }
    // Another format: the whole image through the plugin.
    std::vector<float> all;
    struct Gather : ScanlineWriter {
      std::vector<float>& out;
      size_t row;
      explicit Gather(std::vector<float>& o, size_t r) : out(o), row(r) {}
      void writeRows(int n, const float* px) override { out.insert(out.end(), px, px + size_t(n) * row); }
      void finish() override {}
    } gather(all, size_t(width) * channels);
    rows(gather);
    const OiioPlugin& p = requirePlugin(path);
    char error[512] = "";
    const int t = type == PixelType::U8 ? 0 : type == PixelType::U16 ? 1 : 2;
    if (!p.write(tmp.c_str(), path.c_str(), width, height, channels, t, all.data(), error, sizeof error))
      throw IoError(path.string() + ": " + error);
  });
}

}  // namespace

Image readImage(const fs::path& path, size_t maxPixels, bool unassociatedAlpha, int* alphaChannel) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a directory, expected an image");
  if (::access(path.c_str(), R_OK) != 0) throw IoError(path.string() + ": cannot read (permission denied)");
  if (isPngFile(path)) return readPng(path, maxPixels, alphaChannel);
  if (isExrFile(path)) return readExr(path, maxPixels, alphaChannel);
  return readOther(path, maxPixels, unassociatedAlpha, alphaChannel);
}

void writeImage(const fs::path& path, const Image& image, PixelType type) {
  writeWith(path, image.width, image.height, image.channels, type,
            [&](ScanlineWriter& w) { w.writeRows(image.height, image.pixels.data()); });
}

void writeGray8BottomUp(const fs::path& path, int width, int height, const std::vector<uint8_t>& bottomUp) {
  writeWith(path, width, height, 1, PixelType::U8, [&](ScanlineWriter& w) {
    std::vector<float> row(static_cast<size_t>(width));
    for (int y = height - 1; y >= 0; --y) {  // file row 0 is the top: buffer row height − 1
      const uint8_t* src = bottomUp.data() + size_t(y) * width;
      for (int x = 0; x < width; ++x) row[size_t(x)] = float(src[x]) * (1.0f / 255.0f);
      w.writeRows(1, row.data());
    }
  });
}

void writeFloatBottomUp(const fs::path& path, int width, int height, int channels,
                        const std::vector<float>& bottomUp) {
  writeWith(path, width, height, channels, PixelType::F32, [&](ScanlineWriter& w) {
    const size_t row = size_t(width) * channels;
    for (int y = height - 1; y >= 0; --y) w.writeRows(1, bottomUp.data() + size_t(y) * row);
  });
}

}  // namespace spt::io
