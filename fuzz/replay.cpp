// A libFuzzer harness's inputs without libFuzzer: every file named, and every
// file of every folder named, once through LLVMFuzzerTestOneInput, under each
// DPS kernel this CPU has (DPSYM_KERNEL). Built by GCC, it runs the corpora
// through the AVX2 / AVX-512 kernels that the clang builds of `make fuzz`
// leave out (dps_lanes_wide.hpp is GCC-only): `make fuzz-replay`, and the
// seed corpora as meson tests (tests/meson.build), also under ASan+UBSan.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <dpsym/symmetry.hpp>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    std::vector<fs::path> files;
    for (int i = 1; i < argc; ++i) {
        if (fs::is_directory(argv[i])) {
            for (const auto& e : fs::directory_iterator(argv[i]))
                if (e.is_regular_file()) files.push_back(e.path());
        } else if (fs::is_regular_file(argv[i])) {
            files.push_back(argv[i]);
        } else {
            std::fprintf(stderr, "replay: %s is neither a file nor a folder\n", argv[i]);
            return 2;
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: %s FILE_OR_FOLDER...: no input found\n", argv[0]);
        return 2;
    }
    std::sort(files.begin(), files.end());
    std::vector<std::vector<uint8_t>> inputs;
    for (const fs::path& f : files) {
        std::ifstream in(f, std::ios::binary);
        inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    for (const std::string& kernel : dpsym::availableKernels()) {
        setenv("DPSYM_KERNEL", kernel.c_str(), 1);
        for (const auto& bytes : inputs) LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
        std::printf("replay: %zu inputs on kernel %s\n", inputs.size(), kernel.c_str());
    }
    unsetenv("DPSYM_KERNEL");
    return 0;
}
