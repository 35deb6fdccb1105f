#include "support/pptbf_fixtures.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdlib>

namespace fs = std::filesystem;

namespace spt::test {

// 8-bit grey PNG as a buffer in REF's orientation: buffer row j = PNG row H−1−j (§7.3).
bool loadGrey(const fs::path& path, int& W, int& H, std::vector<uint8_t>& buf) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) return false;
    const OIIO::ImageSpec& spec = in->spec();
    W = spec.width;
    H = spec.height;
    std::vector<uint8_t> px(static_cast<size_t>(W) * H * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data())) return false;
    buf.resize(static_cast<size_t>(W) * H);
    for (int r = 0; r < H; ++r)
        for (int i = 0; i < W; ++i) buf[i + static_cast<size_t>(H - 1 - r) * W] = px[(i + static_cast<size_t>(r) * W) * spec.nchannels];
    return true;
}


std::vector<PresetFile> presetFiles() {
    std::vector<PresetFile> out;
    const fs::path presets = fs::path(SPT_SOURCE_DIR) / "presets";
    const fs::path ref = fs::path(SPT_TEST_DATA_DIR) / "reference";
    const char* filter = std::getenv("SPT_PPTBF_FILES");
    for (const auto& cls : fs::directory_iterator(presets)) {
        if (!cls.is_directory()) continue;
        for (const auto& f : fs::directory_iterator(cls.path())) {
            const std::string fn = f.path().filename().string();
            const std::string suffix = "_pptbf_params.txt";
            if (fn.size() <= suffix.size() || fn.compare(fn.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
            const std::string base = fn.substr(0, fn.size() - suffix.size());
            PresetFile p;
            p.name = cls.path().filename().string() + "/" + base;
            if (filter && p.name.find(filter) == std::string::npos) continue;
            p.params = f.path();
            p.field = ref / cls.path().filename() / (base + "_pptbf.png");
            p.binary = ref / cls.path().filename() / (base + "_pptbf_binary.png");
            out.push_back(p);
        }
    }
    std::sort(out.begin(), out.end(), [](const PresetFile& a, const PresetFile& b) { return a.name < b.name; });
    return out;
}

// Statistics of a field as a structure: variance and 1-pixel autocorrelation (x and y).
FieldShape fieldShape(const std::vector<float>& f, int W, int H) {
    double s = 0;
    for (float v : f) s += v;
    const double mean = s / f.size();
    double var = 0, cov = 0;
    int ncov = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const double a = f[i + j * W] - mean;
            var += a * a;
            if (i + 1 < W) cov += a * (f[i + 1 + j * W] - mean), ++ncov;
            if (j + 1 < H) cov += a * (f[i + (j + 1) * W] - mean), ++ncov;
        }
    var /= f.size();
    return {mean, var, var > 0 ? (cov / ncov) / var : 0.0};
}


}  // namespace spt::test
