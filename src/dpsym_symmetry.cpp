// dpsym-symmetry: the DPS symmetry image of one picture, from C++.
//
//   dpsym-symmetry [--params FILE.yml] [--write-params FILE.yml] [INPUT OUTPUT]
//
// Reads the "symmetry" node of a parameter file (as written by
// dpsym.SymmetryParams.save in Python), computes S of INPUT (read as grey) and
// writes it to OUTPUT: a 16-bit PNG/TIFF keeps the raw values, any other
// format gets S scaled to 0..255. --write-params writes the parameters in
// effect, so a parameter file can be checked or normalised without an image.
// Ctrl-C (or SIGTERM) stops the computation within milliseconds: exit 130.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <dpsym/dpsym.hpp>

namespace {

const dpsym::StopToken gStop;  // requestStop() is a lock-free store: safe in a signal handler
extern "C" void onSignal(int) { gStop.requestStop(); }

int usage(const char* argv0) {
    std::fprintf(stderr, "usage: %s [--params FILE.yml] [--write-params FILE.yml] [INPUT OUTPUT]\n", argv0);
    return 2;
}

bool isSixteenBitFormat(const std::string& path) {
    const auto dot = path.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    return ext == "png" || ext == "tif" || ext == "tiff";
}

}  // namespace

int main(int argc, char** argv) {
    std::string paramsIn, paramsOut, input, output;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--params") && i + 1 < argc) paramsIn = argv[++i];
        else if (!std::strcmp(argv[i], "--write-params") && i + 1 < argc) paramsOut = argv[++i];
        else if (argv[i][0] == '-') return usage(argv[0]);
        else if (input.empty()) input = argv[i];
        else if (output.empty()) output = argv[i];
        else return usage(argv[0]);
    }
    if (input.empty() != output.empty() || (input.empty() && paramsOut.empty())) return usage(argv[0]);

    try {
        dpsym::SymmetryParams params;
        if (!paramsIn.empty()) dpsym::loadParams(paramsIn, params);
        if (!paramsOut.empty()) dpsym::saveParams(paramsOut, params);
        if (input.empty()) return 0;

        const cv::Mat img = cv::imread(input, cv::IMREAD_GRAYSCALE);
        if (img.empty()) {
            std::fprintf(stderr, "cannot read image %s\n", input.c_str());
            return 1;
        }
        cv::Mat S;
        std::signal(SIGINT, onSignal);
        std::signal(SIGTERM, onSignal);
        {
            const dpsym::StopScope scope(gStop);
            dpsym::computeSymmetry(img, S, params);
        }
        if (!isSixteenBitFormat(output)) cv::normalize(S, S, 0, 255, cv::NORM_MINMAX, CV_8U);
        // encoded in memory, then written whole or not at all (a failed write keeps an old file)
        const size_t dot = output.rfind('.'), slash = output.rfind('/');
        const std::string ext = dot == std::string::npos || (slash != std::string::npos && dot < slash)
                                    ? std::string() : output.substr(dot);
        std::vector<uchar> encoded;
        bool ok = false;
        try {
            ok = cv::imencode(ext, S, encoded);
        } catch (const cv::Exception&) {
            ok = false;
        }
        if (!ok) {
            std::fprintf(stderr, "cannot write %s: OpenCV has no image writer for '%s'\n", output.c_str(),
                         ext.c_str());
            return 1;
        }
        dpsym::detail::writeStorageFile(output, std::string(encoded.begin(), encoded.end()));
        std::printf("%s: %dx%d, S in [0, %d] -> %s\n", input.c_str(), img.cols, img.rows,
                    static_cast<int>(cv::norm(S, cv::NORM_INF)), output.c_str());
    } catch (const dpsym::Stopped&) {
        std::fprintf(stderr, "dpsym-symmetry: interrupted, nothing written\n");
        return 130;
    } catch (const cv::Exception& e) {
        std::fprintf(stderr, "error: %s\n", dpsym::detail::messageOf(e).c_str());
        return 1;
    }
    return 0;
}
