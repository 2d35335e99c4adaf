// dpsym-track: where something moved around an omnidirectional camera, frame
// by frame, from C++: the whole chain (frames -> front end -> signature ->
// motion ROI) in one file, one CSV row per frame.
//
//   dpsym-track INPUT [-o OUT.csv] [--params FILE.yml] [--write-params FILE.yml]
//               [--front-end FILE.yml | --panorama] [--reference N] [--fps F] [--quiet | -q]
//               [--method fused|symmetry]
//
// The default, --method fused, runs dpsym::FusedMotionDetector (docs/decision.md;
// the plain panorama from the same front end without equalisation) and adds
// the columns detected and level, as `dpsym track` (whose default it is too:
// the best method of docs/EVALUATION.md). --method symmetry runs
// dpsym::MotionDetector, the paper's symmetry ROI, with the motion node of
// --params; with reference_frames >= 3 (--reference N) it decides too
// (docs/decision.md, "The symmetry detector's decision") and the CSV has the
// columns detected and level. Without --method, a --params file whose motion
// node sets the symmetry method's own error or update is bad usage (as
// `dpsym track`).
//
// INPUT is a video file, a folder of images (sorted by name), one image, or a
// camera index. Frames are raw catadioptric images; the front end is the
// "frontend" node of --front-end FILE, or by default the polar unwrap that
// dpsym.frontend.polar_front_end computes from the first frame; --panorama
// takes the frames as panoramas (grey). Frames are read as `dpsym track`
// (pyx/dpsym/frames.py) reads them, so the Python library gives the same
// rows. Exit codes: 0 done, 1 failure while running (the CSV written so far
// is kept), 2 bad usage or parameters, 130 interrupted. See docs/dpsym-track.md.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <dpsym/dpsym.hpp>

namespace fs = std::filesystem;

namespace {

const char* const kUsage =
    "usage: dpsym-track INPUT [-o OUT.csv] [--params FILE.yml] [--write-params FILE.yml]\n"
    "                   [--front-end FILE.yml | --panorama] [--reference N] [--fps F] [--quiet | -q]\n"
    "                   [--method fused|symmetry]\n"
    "--method fused (the default): moved or not (columns detected, level), the best method of\n"
    "docs/EVALUATION.md; --method symmetry: the paper's symmetry ROI (the motion node of --params)\n";

int usage(const std::string& why) {
    std::fprintf(stderr, "dpsym-track: %s\n%s", why.c_str(), kUsage);
    return 2;
}

// SIGINT / SIGTERM: stop the frame's DPS (dpsym/stop.hpp: within
// milliseconds, the frame is dropped), then the summary
volatile std::sig_atomic_t gStop = 0;
const dpsym::StopToken gStopDps;  // requestStop() is a lock-free store: safe in a signal handler
extern "C" void onSignal(int) {
    gStop = 1;
    gStopDps.requestStop();
}

bool allDigits(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// The extensions `dpsym track` takes as images (frames.py IMAGE_EXTENSIONS):
// both programs see the same frames, and a corrupt .png is reported, not skipped.
bool isImageName(std::string name) {
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const char* ext : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm", ".webp"}) {
        const size_t n = std::strlen(ext);
        if (name.size() >= n && name.compare(name.size() - n, n, ext) == 0) return true;
    }
    return false;
}

bool exists(const std::string& path) {
    std::error_code ec;
    return fs::exists(path, ec);
}

std::string sizeText(const cv::Mat& m) {
    return std::to_string(m.cols) + "x" + std::to_string(m.rows) + "x" + std::to_string(m.channels());
}

// Frames from a folder (or one image), a video or a camera, BGR or (grey)
// single channel. open() returns "" or why INPUT cannot be used at all (exit
// 2); next() returns false at the end or on a failure, then failure() says
// which frame and why (exit 1).
class FrameSource {
public:
    double fps = 0;           // from the container or camera (0: unknown)
    long long declared = -1;  // frames the container declares (-1: unknown)

    std::string open(const std::string& input, bool grey) {
        grey_ = grey;
        std::error_code ec;
        if (allDigits(input) && !exists(input)) {
            camera_ = true;
            if (!cap_.open(std::atoi(input.c_str()))) return "cannot open camera " + input;
        } else if (fs::is_directory(input, ec)) {
            for (const auto& e : fs::directory_iterator(input))
                if (isImageName(e.path().filename().string()) && e.is_regular_file())
                    files_.push_back(e.path().string());
            std::sort(files_.begin(), files_.end());
            if (files_.empty()) return input + " holds no image (.png .jpg .jpeg .bmp .tif .tiff .pgm .ppm .webp)";
        } else if (isImageName(input)) {
            if (!cv::haveImageReader(input)) return input + " is not an image OpenCV can decode";
            files_.push_back(input);
        } else {
            if (!cap_.open(input)) return input + " is not a video OpenCV can decode";
            const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
            if (n > 0) declared = static_cast<long long>(n);
        }
        if (files_.empty()) fps = cap_.get(cv::CAP_PROP_FPS);
        else declared = static_cast<long long>(files_.size());
        if (!(fps > 0 && std::isfinite(fps))) fps = 0;
        return "";
    }

    bool next(cv::Mat& frame) {
        const long long k = read_;
        const std::string at = "frame " + std::to_string(k);
        if (!files_.empty()) {
            if (k >= declared) return false;
            frame = cv::imread(files_[k], grey_ ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
            if (frame.empty()) return fail(at + " (" + files_[k] + ") cannot be decoded");
        } else if (!cap_.read(frame) || frame.empty()) {
            // VideoCapture says no more than false at a truncated end: compare with the declared count
            if (k == 0) return fail(camera_ ? "the camera delivered no frame" : "the video gives no frame");
            if (!camera_ && declared > 0 && k < declared)
                return fail("stopped at frame " + std::to_string(k) + " of " + std::to_string(declared) + ": " + at +
                            " cannot be read (truncated or corrupt video)");
            return false;  // the end (or a camera that stopped)
        } else if (grey_ && frame.channels() == 3) {
            cv::cvtColor(frame, frame, cv::COLOR_BGR2GRAY);
        }
        if (k == 0) first_ = frame;
        else if (frame.size() != first_.size() || frame.type() != first_.type())
            return fail(at + " is " + sizeText(frame) + ", the frames before it " + sizeText(first_));
        ++read_;
        return true;
    }

    const std::string& failure() const { return failure_; }

private:
    bool fail(const std::string& why) {
        failure_ = why;
        return false;
    }

    cv::VideoCapture cap_;
    std::vector<std::string> files_;
    bool camera_ = false, grey_ = false;
    long long read_ = 0;
    cv::Mat first_;  // frame 0's header: the size and type every frame must have
    std::string failure_;
};

// The front end of dpsym.frontend.polar_front_end (inner 0.2, width 720),
// step for step, so C++ and Python unwrap the same annulus.
cv::Ptr<dpsym::OmniFrontEnd> polarFrontEnd(const cv::Mat& image) {
    const dpsym::MirrorRegion rim = dpsym::estimateMirrorRegion(image);
    const double cx = rim.centre.x, cy = rim.centre.y, w = image.cols, h = image.rows;
    const double outer = std::min({0.97 * rim.outerRadius, cx, cy, w - 1 - cx, h - 1 - cy});
    const double inner = 0.2 * rim.outerRadius;
    if (!(outer > inner + 4))  // as `dpsym track` refuses it
        DPSYM_FAIL(cv::Error::StsError, "the mirror rim found (centre (%.1f, %.1f), radius %.1f) leaves no annulus "
                   "on the image", cx, cy, rim.outerRadius);
    dpsym::PanoramaParams pano;
    pano.width = 720;
    pano.height = static_cast<int>(std::nearbyint(outer - inner));  // Python round(): half to even
    return dpsym::OmniFrontEnd::create(dpsym::PolarUnwrap{rim.centre, inner, outer}, image.size(), pano);
}

std::string number(double v, const char* fmt) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

}  // namespace

int main(int argc, char** argv) {
    // OpenCV logs an error for every video backend that refuses a file, and for a file it cannot write;
    // the one line of this program says it (OPENCV_LOG_LEVEL in the environment keeps OpenCV's)
    if (!std::getenv("OPENCV_LOG_LEVEL")) cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);

    std::string input, output = "-", paramsIn, paramsOut, frontEndIn, method = "fused";
    bool panorama = false, quiet = false, haveInput = false, methodGiven = false;
    int reference = 0;
    double fpsArg = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool takesValue = a == "-o" || a == "--params" || a == "--write-params" || a == "--front-end" ||
                                a == "--reference" || a == "--fps" || a == "--method";
        if (takesValue && i + 1 >= argc) return usage(a + " needs a value");
        char* end = nullptr;
        errno = 0;
        if (a == "-h" || a == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (a == "-o") output = argv[++i];
        else if (a == "--params") paramsIn = argv[++i];
        else if (a == "--write-params") paramsOut = argv[++i];
        else if (a == "--front-end") frontEndIn = argv[++i];
        else if (a == "--panorama") panorama = true;
        else if (a == "--method") {
            method = argv[++i];
            methodGiven = true;
            if (method != "symmetry" && method != "fused")
                return usage("--method must be fused or symmetry, got '" + method + "'");
        }
        else if (a == "--quiet" || a == "-q") quiet = true;  // -q as dpsym track
        else if (a == "--reference") {
            const char* v = argv[++i];
            const long n = std::strtol(v, &end, 10);
            if (!*v || *end || errno || n < 1 || n > INT_MAX)
                return usage(std::string("--reference must be an integer >= 1, got '") + v + "'");
            reference = static_cast<int>(n);
        } else if (a == "--fps") {
            const char* v = argv[++i];
            fpsArg = std::strtod(v, &end);
            if (!*v || *end || errno || !(fpsArg > 0) || !std::isfinite(fpsArg))
                return usage(std::string("--fps must be a number > 0, got '") + v + "'");
        } else if (a.size() > 1 && a[0] == '-') return usage("unknown option " + a);
        else if (haveInput) return usage("more than one INPUT: " + input + ", " + a);
        else {
            input = a;
            haveInput = true;
        }
    }
    if (panorama && !frontEndIn.empty()) return usage("--front-end and --panorama exclude each other");
    if (!haveInput && paramsOut.empty()) return usage("no INPUT");
    // Decided from the command line and the file system alone, before any decoding: bad usage.
    if (haveInput && !(allDigits(input) && !exists(input)) && access(input.c_str(), R_OK) != 0)
        return usage("cannot read INPUT " + input + ": " + std::strerror(errno));

    // Parameters: a file that cannot be read or holds a bad value is bad usage, as in `dpsym track`.
    dpsym::MotionDetectorParams params;
    dpsym::OmniFrontEndParams frontEndParams;
    dpsym::FusedMotionParams fusedParams;  // --method fused: its defaults, --reference
    const bool fused = method == "fused";
    try {
        if (!paramsIn.empty()) dpsym::loadParams(paramsIn, params);
        if (reference > 0) params.motion.referenceFrames = reference;
        params.validate();
        if (fused && reference > 0) fusedParams.referenceFrames = reference;
        try {
            fusedParams.validate();
        } catch (const cv::Exception& e) {
            return usage((methodGiven ? "--method fused: " : "the default method, fused: ") +
                         dpsym::detail::messageOf(e));
        }
        if (!frontEndIn.empty()) dpsym::loadParams(frontEndIn, frontEndParams);
    } catch (const cv::Exception& e) {
        return usage(dpsym::detail::messageOf(e));
    }
    // The fused detector reads only the symmetry, axes and hysteresis nodes of --params: a motion node that
    // asks for the symmetry method's own error or reference update is not silently dropped by the default.
    if (!methodGiven && !paramsIn.empty()) {
        const dpsym::MotionParams defaults;
        const char* field = params.motion.error != defaults.error     ? "error"
                            : params.motion.update != defaults.update ? "update"
                                                                      : nullptr;
        if (field)
            return usage("--params " + paramsIn + " sets motion." + field +
                         ", which goes with --method symmetry, not the default method, fused: give --method "
                         "symmetry (or --method fused to use only its symmetry, axes and hysteresis nodes)");
    }
    // the columns detected and level: the fused detector, and the symmetry one with a reference of >= 3 frames
    const bool decides = fused || params.motion.referenceFrames >= 3;
    if (!fused && params.motion.referenceFrames == 0)
        return usage("reference_frames is 0 in " + paramsIn +
                     ": the reference is the first frames here; give --reference N");

    std::FILE* out = stdout;
    long long rows = 0;
    try {
        if (!paramsOut.empty()) dpsym::saveParams(paramsOut, params);  // throws (exit 1) when it cannot write
        if (!haveInput) return 0;

        FrameSource src;
        const std::string why = src.open(input, panorama);  // panoramas grey, as `dpsym track` (without --color)
        if (!why.empty()) return usage(why);
        const double fps = fpsArg > 0 ? fpsArg : src.fps;

        // the rows go to a temporary file beside the output, renamed over it at the end (after a failure
        // too, with the rows written before it): an old file is replaced only by a finished run's
        dpsym::detail::WriteTarget csv;
        if (output != "-") {
            csv = dpsym::detail::writeTargetFor(output);
            if (!(out = std::fopen(csv.tmp.c_str(), "w"))) {
                std::fprintf(stderr, "dpsym-track: cannot write %s: %s\n", output.c_str(), std::strerror(errno));
                return 1;
            }
        }
        std::fputs(decides ? "frame,time,reference,roi_column,roi_start,roi_width,bearing,error,detected,level\n"
                         : "frame,time,reference,roi_column,roi_start,roi_width,bearing,error\n",
                   out);
        std::fflush(out);

        std::signal(SIGINT, onSignal);
        std::signal(SIGTERM, onSignal);
        // a progress line only where a person watches it, and not over CSV rows on the same terminal
        const bool progress = !quiet && isatty(STDERR_FILENO) && !(out == stdout && isatty(STDOUT_FILENO));

        using Clock = std::chrono::steady_clock;
        const Clock::time_point start = Clock::now();
        Clock::time_point lastProgress = start;
        double dpsymSeconds = 0;
        long long referenceRows = 0;
        std::map<int, long long> buckets;  // 10-degree bearing buckets of the compared frames
        cv::Ptr<dpsym::MotionDetector> detector;
        cv::Ptr<dpsym::FusedMotionDetector> fusedDetector;
        cv::Ptr<dpsym::OmniFrontEnd> frontEnd;  // fused: the panoramas are made here
        long long detectedRows = 0;
        cv::Mat frame, pano, plain;
        std::string failure;
        for (long long k = 0; !gStop && src.next(frame); ++k) {
            const Clock::time_point t0 = Clock::now();
            try {
                if (k == 0) {  // the front end needs the first frame: its size, or its mirror rim
                    if (!frontEndIn.empty()) {
                        const cv::Size s = frontEndParams.imageSize;
                        if (frame.size() != s) {
                            failure = "frame 0 is " + sizeText(frame) + ", the front end of " + frontEndIn +
                                      " is for " + std::to_string(s.width) + "x" + std::to_string(s.height) + " frames";
                            break;
                        }
                        frontEnd = dpsym::OmniFrontEnd::create(frontEndParams);
                    } else if (!panorama) {
                        frontEnd = polarFrontEnd(frame);
                    }
                    if (fused) {
                        fusedDetector = dpsym::FusedMotionDetector::create(params.pipeline, fusedParams);
                    } else {
                        detector = dpsym::MotionDetector::create(params, frontEnd);
                    }
                }
                dpsym::MotionResult r;
                try {
                    const dpsym::StopScope scope(gStopDps);
                    if (fused) {
                        if (frontEnd) {
                            frontEnd->applyWithPlain(frame, pano, plain);  // plain: without equalisation
                        } else {
                            pano = frame;
                            plain = frame;
                        }
                        if (pano.channels() == 3) cv::cvtColor(pano, pano, cv::COLOR_BGR2GRAY);  // as grey()
                        if (plain.channels() == 3) cv::cvtColor(plain, plain, cv::COLOR_BGR2GRAY);
                        r = fusedDetector->apply(pano, plain);
                    } else {
                        r = detector->apply(frame);
                    }
                } catch (const dpsym::Stopped&) {
                    break;  // interrupted in this frame: it has no row
                }
                dpsymSeconds += std::chrono::duration<double>(Clock::now() - t0).count();

                std::string row = std::to_string(k) + "," + (fps > 0 ? number(k / fps, "%.6f") : "") + ",";
                if (r.isReference) {
                    row += decides ? "1,,,,,,,\n" : "1,,,,,\n";
                    ++referenceRows;
                } else {
                    row += "0," + std::to_string(r.roi.center) + "," + std::to_string(r.roi.start) + "," +
                           std::to_string(r.roi.width) + "," + number(r.roi.bearing, "%.6f") + "," +
                           number(r.roi.error, "%.17g");
                    if (decides) {  // empty without a decision
                        row += std::string(",") + (r.detected ? (*r.detected ? "1" : "0") : "") + "," +
                               (r.detected ? number(r.level, "%.17g") : "");
                        detectedRows += r.detected.value_or(false);
                    }
                    row += "\n";
                    ++buckets[static_cast<int>(std::floor((r.roi.bearing + 180.0) / 10.0))];
                }
                // flushed row by row: a failure or a kill later keeps every finished frame (a kill: in the
                // temporary file, not yet renamed over the output)
                if (std::fputs(row.c_str(), out) < 0 || std::fflush(out) != 0) {
                    failure = "cannot write row " + std::to_string(k) + ": " + std::strerror(errno);
                    break;
                }
            } catch (const cv::Exception& e) {
                failure = "frame " + std::to_string(k) + ": " + dpsym::detail::messageOf(e);
                if (!detector && !fusedDetector && !panorama && frontEndIn.empty())
                    failure += " (the polar front end needs a mirror rim on frame 0: give --front-end FILE, or "
                               "--panorama if the frames are panoramas)";
                break;
            }
            ++rows;
            if (progress && Clock::now() - lastProgress >= std::chrono::seconds(1)) {
                lastProgress = Clock::now();
                const double s = std::chrono::duration<double>(lastProgress - start).count();
                const std::string of = src.declared > 0 ? " of " + std::to_string(src.declared) : "";
                std::fprintf(stderr, "\rdpsym-track: frame %lld%s, %.1f frames/s ", rows, of.c_str(), rows / s);
            }
        }
        if (failure.empty()) failure = src.failure();
        if (out != stdout) {
            if (std::fclose(out) != 0 && failure.empty()) failure = "cannot write " + output + ": " + std::strerror(errno);
            if (const int err = dpsym::detail::putInPlace(csv); err != 0 && failure.empty())
                failure = "cannot write " + output + ": " + std::strerror(err);
        }
        if (progress) std::fputs("\r\033[K", stderr);

        if (!quiet) {
            const double ms = 1e3 * std::chrono::duration<double>(Clock::now() - start).count();
            std::string common = "no frame compared";
            if (!buckets.empty()) {
                const auto best = std::max_element(buckets.begin(), buckets.end(),
                                                   [](const auto& a, const auto& b) { return a.second < b.second; });
                common = "most frequent bearing " + std::to_string(best->first * 10 - 180) + ".." +
                         std::to_string(best->first * 10 - 170) + " deg (" + std::to_string(best->second) + " of " +
                         std::to_string(rows - referenceRows) + " compared frames)";
            }
            if (decides)
                common += ", motion detected on " + std::to_string(detectedRows) + " of " +
                          std::to_string(rows - referenceRows) + " compared frames";
            std::fprintf(stderr, "dpsym-track: %lld frames (%lld reference)%s, %.2f ms per frame (%.2f in dpsym), %s\n",
                         rows, referenceRows, gStop ? ", interrupted" : "", rows ? ms / rows : 0.0,
                         rows ? 1e3 * dpsymSeconds / rows : 0.0, common.c_str());
        }
        if (!failure.empty()) {
            std::fprintf(stderr, "dpsym-track: %s; %lld rows written\n", failure.c_str(), rows);
            return 1;
        }
    } catch (const cv::Exception& e) {
        std::fprintf(stderr, "dpsym-track: %s\n", dpsym::detail::messageOf(e).c_str());
        return 1;
    } catch (const std::exception& e) {  // std::filesystem, allocation
        std::fprintf(stderr, "dpsym-track: %s\n", e.what());
        return 1;
    }
    return gStop ? 130 : 0;
}
