// libFuzzer: place-map files (docs/localisation.md, "Map files"). The first
// byte picks the extension (YAML, JSON or XML) and the mode:
// - load: PlaceMap::load of arbitrary file contents; what loads is saved in
//   each format and must load back the same (labels, poses, descriptors,
//   parameters: bit for bit; the settings as their tables write them);
// - labels: a map built from the bytes (labels cut from them at 0xff, each
//   added or refused by add), saved in each format, must load back the same.
// A finding is a crash, a sanitizer report, an exception other than
// cv::Exception, or a map that does not come back as it was saved (abort).
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <dpsym/dpsym.hpp>

#include "fuzz_input.hpp"

namespace {

// The settings as their field tables write them (YAML in memory; doubles
// in full precision), or "" when the map has none.
std::string settingsText(const cv::Ptr<dpsym::PlaceMap>& m) {
    const auto s = m->getSettings();
    if (!s) return "";
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "settings" << "{";
    s->write(fs);
    fs << "}";
    return fs.releaseAndGetString();
}

bool same(const cv::Ptr<dpsym::PlaceMap>& a, const cv::Ptr<dpsym::PlaceMap>& b) {
    const dpsym::LocalisationParams p = a->getParams(), q = b->getParams();
    if (a->size() != b->size() || p.descriptor != q.descriptor || p.bands != q.bands ||
        p.fourierCoefficients != q.fourierCoefficients || p.candidates != q.candidates)
        return false;
    if (a->getSettings().has_value() != b->getSettings().has_value() || settingsText(a) != settingsText(b))
        return false;
    for (int i = 0; i < a->size(); ++i) {
        if (a->label(i) != b->label(i)) return false;
        const auto pa = a->pose(i), pb = b->pose(i);
        if (pa.has_value() != pb.has_value()) return false;
        if (pa && (std::memcmp(&pa->x, &pb->x, sizeof(double)) || std::memcmp(&pa->y, &pb->y, sizeof(double)) ||
                   std::memcmp(&pa->heading, &pb->heading, sizeof(double))))
            return false;
        const cv::Mat da = a->descriptor(i), db = b->descriptor(i);
        if (da.size() != db.size() || std::memcmp(da.data, db.data, da.total() * da.elemSize())) return false;
    }
    return true;
}

// Saves `map` in each format and loads it back: it must be the same.
void roundTrip(const cv::Ptr<dpsym::PlaceMap>& map, const std::string& base) {
    for (const char* ext : {".yml", ".json", ".xml"}) {
        const std::string out = base + ".out" + ext;
        map->save(out);  // what is in a map saves (a failure here is a finding too: not a cv::Exception below)
        cv::Ptr<dpsym::PlaceMap> back;
        try {
            back = dpsym::PlaceMap::load(out);
        } catch (const cv::Exception& e) {
            std::fprintf(stderr, "a saved map does not load (%s): %s\n", ext, e.err.c_str());
            std::abort();
        }
        std::remove(out.c_str());
        if (!same(map, back)) {
            std::fprintf(stderr, "a saved map loads back changed (%s)\n", ext);
            std::abort();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FuzzInput in{data, size};
    static const char* exts[] = {".yml", ".json", ".xml"};
    const int mode = in.range(0, 5);  // 0-2: load a file of that extension; 3-5: labels
    const std::string base = "/tmp/dpsym_fuzz_map_" + std::to_string(getpid());
    if (mode < 3) {
        const std::string path = base + exts[mode];
        const std::string text = in.rest();
        if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
            std::fwrite(text.data(), 1, text.size(), f);
            std::fclose(f);
        }
        cv::Ptr<dpsym::PlaceMap> map;
        try {
            map = dpsym::PlaceMap::load(path);
        } catch (const cv::Exception&) {
        }
        std::remove(path.c_str());
        if (map) roundTrip(map, base);
        return 0;
    }
    dpsym::LocalisationParams p;
    p.descriptor = mode == 5 ? dpsym::PlaceDescriptor::Fourier : dpsym::PlaceDescriptor::Axes;
    p.fourierCoefficients = 2;
    cv::Ptr<dpsym::PlaceMap> map = dpsym::PlaceMap::create(p);
    const std::string text = in.rest();
    size_t start = 0;
    for (int i = 0; start <= text.size() && i < 64; ++i) {
        size_t end = text.find('\xff', start);
        if (end == std::string::npos) end = text.size();
        const std::string label = text.substr(start, end - start);
        cv::Mat d(1, 4, CV_64F);
        for (int x = 0; x < 4; ++x) d.at<double>(x) = 0.25 * ((i + x) % 7) - 0.5;
        try {
            map->add(d, label, i % 2 ? std::optional<dpsym::PlacePose>(dpsym::PlacePose{0.5 * i, -1.0, 3.0})
                                     : std::nullopt);
        } catch (const cv::Exception&) {  // refused: it must say why, and the map is as it was
        }
        start = end + 1;
    }
    roundTrip(map, base);
    return 0;
}
