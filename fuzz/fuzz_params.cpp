// libFuzzer: loadParams of every parameter and model struct on arbitrary
// file contents (the first byte picks the extension: YAML, JSON or XML).
#include <unistd.h>

#include <cstdio>

#include <dpsym/dpsym.hpp>

#include "fuzz_input.hpp"

namespace {

template <class P>
void load(const std::string& path) {
    try {
        P p;
        dpsym::loadParams(path, p);
        dpsym::saveParams(path + ".out.yml", p);  // what loads validates, so it saves and loads again
        P q;
        dpsym::loadParams(path + ".out.yml", q);
    } catch (const cv::Exception&) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FuzzInput in{data, size};
    static const char* exts[] = {".yml", ".json", ".xml"};
    const std::string path = "/tmp/dpsym_fuzz_params_" + std::to_string(getpid()) + exts[in.range(0, 2)];
    const int which = in.range(0, 8);
    const std::string text = in.rest();
    if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(text.data(), 1, text.size(), f);
        std::fclose(f);
    }
    switch (which) {
        case 0: load<dpsym::SymmetryParams>(path); break;
        case 1: load<dpsym::PipelineParams>(path); break;
        case 2: load<dpsym::MotionDetectorParams>(path); break;
        case 3: load<dpsym::OmniFrontEndParams>(path); break;
        case 4: load<dpsym::UnifiedModel>(path); break;
        case 5: load<dpsym::HyperbolicMirror>(path); break;
        case 6: load<dpsym::TrackerParams>(path); break;
        case 7: load<dpsym::SequenceParams>(path); break;
        default: load<dpsym::MotionParams>(path); break;
    }
    std::remove(path.c_str());
    std::remove((path + ".out.yml").c_str());
    return 0;
}
