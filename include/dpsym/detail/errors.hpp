// Error reporting shared by every stage, and every argument check. Each
// failure is a cv::Exception whose code says what kind of mistake it is, so
// bindings can map it:
//   value out of range / bad argument  -> cv::Error::StsBadArg, StsOutOfRange
//   unsupported type or channel count  -> cv::Error::StsUnsupportedFormat
//   wrong shape or size                -> cv::Error::StsBadSize, StsUnmatchedSizes
// and whose message names the argument and the values it accepts.
#ifndef DPSYM_DETAIL_ERRORS_HPP
#define DPSYM_DETAIL_ERRORS_HPP

#include <cfloat>
#include <cctype>
#include <climits>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/core/core_c.h>  // cvErrorStr: the name of an error code

#define DPSYM_FAIL(code, ...) cv::error((code), cv::format(__VA_ARGS__), CV_Func, __FILE__, __LINE__)

namespace dpsym {
namespace detail {

inline std::string depthName(int depth) { return cv::depthToString(depth); }

// What a user is shown of a cv::Exception (the programs and the Python
// binding alike): dpsym's own checks (raised in a dpsym header) give their
// message alone, which names the argument and the values it accepts; an
// error raised inside OpenCV gives its kind, message and function, never a
// source path or line (its message alone is often only the failed
// expression). No final newline.
inline std::string messageOf(const cv::Exception& e) {
    std::string err;
    if (e.err.rfind("> ", 0) == 0) {  // cv::Exception put "> " before each line of a message of several: one line
        size_t start = 0;
        while (start < e.err.size()) {
            size_t end = e.err.find('\n', start);
            if (end == std::string::npos) end = e.err.size();
            std::string line = e.err.substr(start, end - start);
            if (line.rfind(">", 0) == 0) line.erase(0, line.size() > 1 && line[1] == ' ' ? 2 : 1);
            if (!line.empty()) err += (err.empty() ? "" : " ") + line;
            start = end + 1;
        }
    } else {
        err = e.err;
    }
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    if (e.file.find("dpsym") != std::string::npos) return err;
    std::string text = "OpenCV: " + std::string(cvErrorStr(e.code)) + " (" + err + ")";
    if (!e.func.empty()) text += " in " + e.func;
    return text;
}

// ------------------------------------------------------------------ numbers

inline void checkFinite(double v, const char* name) {
    if (!std::isfinite(v)) DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a finite number, got %g", name, v);
}

inline void checkPositive(double v, const char* name) {
    if (!std::isfinite(v) || v <= 0)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a finite number > 0, got %g", name, v);
}

// A finite number >= 0 (threshold, weights, slopes); `allowInf` for thresholds.
inline void checkNonNegative(double v, const char* name, bool allowInf = false) {
    if (std::isnan(v) || v < 0 || (!allowInf && std::isinf(v)))
        DPSYM_FAIL(cv::Error::StsBadArg, "%s must be a %snumber >= 0, got %g", name,
                   allowInf ? "" : "finite ", v);
}

inline void checkIntRange(long long v, long long lo, long long hi, const char* name) {
    if (v < lo || v > hi)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "%s must be in [%lld, %lld], got %lld", name, lo, hi, v);
}

// The weight of the newest value in a running mean: 0 < rate <= 1 (NaN fails).
inline void checkRate(double rate, const char* name) {
    if (!(rate > 0.0 && rate <= 1.0))
        DPSYM_FAIL(cv::Error::StsOutOfRange, "%s must be in (0, 1], got %g", name, rate);
}

// ------------------------------------------------------------------ geometry

// Both sides >= 1, and <= maxSide when one is given (cv::remap's 16-bit maps).
inline void checkImageSize(cv::Size size, const char* name, int maxSide = INT_MAX) {
    if (size.width <= 0 || size.height <= 0 || size.width > maxSide || size.height > maxSide) {
        if (maxSide == INT_MAX)
            DPSYM_FAIL(cv::Error::StsBadSize, "%s must be positive, got %dx%d", name, size.width, size.height);
        DPSYM_FAIL(cv::Error::StsBadSize, "%s must be 1..%d pixels per side, got %dx%d", name, maxSide, size.width,
                   size.height);
    }
}

// The centre of a model or region must lie on the image: [0, W) x [0, H).
inline void checkCentreInImage(const cv::Point2d& c, cv::Size image, const char* name) {
    checkImageSize(image, "image size");
    if (!(c.x >= 0 && c.x < image.width && c.y >= 0 && c.y < image.height))
        DPSYM_FAIL(cv::Error::StsOutOfRange,
                   "%s (%g, %g) is outside the %dx%d image: expected 0 <= x < %d and 0 <= y < %d", name, c.x,
                   c.y, image.width, image.height, image.width, image.height);
}

// An annulus (centre, inner and outer radius): the shape of a MirrorRegion
// and of a PolarUnwrap. `what` names it in messages ("region", "polar").
inline void checkAnnulus(const cv::Point2d& centre, double inner, double outer, const char* what) {
    const std::string name(what);
    checkFinite(centre.x, (name + " centre x").c_str());
    checkFinite(centre.y, (name + " centre y").c_str());
    checkNonNegative(inner, (name + " inner_radius").c_str());
    checkPositive(outer, (name + " outer_radius").c_str());
    if (outer <= inner)
        DPSYM_FAIL(cv::Error::StsBadArg, "%s outer_radius (%g) must be larger than inner_radius (%g)", what, outer,
                   inner);
}

// ------------------------------------------------------------------ images

inline void checkNonEmpty2D(const cv::Mat& m, const char* name) {
    if (m.empty()) DPSYM_FAIL(cv::Error::StsBadArg, "%s is empty: expected a non-empty 2-D image", name);
    if (m.dims != 2) DPSYM_FAIL(cv::Error::StsBadSize, "%s must be a 2-D image, got %d dimensions", name, m.dims);
}

// Input image: non-empty 2-D, depth CV_8U / CV_16U / CV_32F, 1 or 3 channels,
// float input finite everywhere.
inline void checkImage(const cv::Mat& src, const char* name) {
    checkNonEmpty2D(src, name);
    const int depth = src.depth();
    if (depth != CV_8U && depth != CV_16U && depth != CV_32F)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat,
                   "%s has depth %s: supported depths are CV_8U, CV_16U and CV_32F", name,
                   depthName(depth).c_str());
    if (src.channels() != 1 && src.channels() != 3)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has %d channels: supported are 1 and 3", name,
                   src.channels());
    if (depth == CV_32F) {
        cv::Point bad;
        if (!cv::checkRange(src, true, &bad))
            DPSYM_FAIL(cv::Error::StsBadArg, "%s has a NaN or infinite pixel at (x=%d, y=%d)", name,
                       bad.x, bad.y);  // checkRange reports pixel, not element, columns
    }
}

// A single-channel CV_8U, CV_16U or CV_32F image (S, N or H), finite.
inline void checkOneChannelImage(const cv::Mat& m, const char* name) {
    checkImage(m, name);
    if (m.channels() != 1)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has %d channels: expected a single-channel image",
                   name, m.channels());
}

// A camera frame for pre-processing: non-empty 2-D CV_8UC1 or CV_8UC3.
inline void check8UImage(const cv::Mat& m, const char* name) {
    checkNonEmpty2D(m, name);
    if (m.type() != CV_8UC1 && m.type() != CV_8UC3)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat,
                   "%s has type %s: expected CV_8UC1 or CV_8UC3 (uint8, 1 or 3 channels)", name,
                   cv::typeToString(m.type()).c_str());
}

// An optional region mask of `src`: empty, or CV_8UC1 of src's size.
inline void checkOptionalMask(const cv::Mat& m, const cv::Mat& src) {
    if (m.empty()) return;
    if (m.type() != CV_8UC1)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "mask has type %s: expected CV_8UC1",
                   cv::typeToString(m.type()).c_str());
    if (m.size() != src.size())
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "mask is %dx%d but src is %dx%d", m.cols, m.rows, src.cols,
                   src.rows);
}

// A frame given to an object built for frames of `built` (`owner`: "the remapper").
inline void checkFrameSize(const cv::Mat& frame, cv::Size built, const char* owner) {
    if (frame.size() != built)
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "frame is %dx%d but %s was built for %dx%d images", frame.cols,
                   frame.rows, owner, built.width, built.height);
}

// A DPS path of step n visits at most 2n+1 cells, each costing w * T(l, r)
// with w <= wmax and T <= channels * range: refuses weights whose costs could
// overflow to infinity (an overflowed cell would count as unreachable, not as
// exceeding the threshold, and change the result). Only the ratio of the
// weights to the threshold matters, so both can be scaled down together.
inline void checkCostBound(double wmax, double range, int channels, int n) {
    const double bound = (2.0 * n + 1.0) * wmax * range * channels;
    if (!(bound < DBL_MAX))
        DPSYM_FAIL(cv::Error::StsOutOfRange,
                   "the weights (largest %g) times pixel differences up to %g over %d channel(s) and a path of "
                   "up to %d cells overflow the double range: scale the weights and the threshold down together "
                   "(the result depends only on their ratio)", wmax, range, channels, 2 * n + 1);
}

// A frame of a stream whose earlier frames were `size` and `type` (`owner`:
// "the detector"; `reset`: how to start a new stream).
inline void checkSameStream(const cv::Mat& frame, cv::Size size, int type, const char* owner, const char* reset) {
    if (frame.size() != size || frame.type() != type)
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes,
                   "frame is %dx%d %s but %s has taken %dx%d %s frames since its reference began (a change of "
                   "size or type would show as motion): %s to start a new stream",
                   frame.cols, frame.rows, cv::typeToString(frame.type()).c_str(), owner, size.width, size.height,
                   cv::typeToString(type).c_str(), reset);
}

// ------------------------------------------------------------------ signatures

// The first column of a 1xW CV_64F row that is NaN or infinite, or -1
// (cv::checkRange would also refuse +-DBL_MAX).
inline int firstNonFinite(const cv::Mat& v) {
    const double* p = v.ptr<double>();
    for (int x = 0; x < v.cols; ++x)
        if (!std::isfinite(p[x])) return x;
    return -1;
}

// A signature-like vector: non-empty 1xW CV_64FC1, finite.
inline void checkSignature(const cv::Mat& v, const char* name) {
    if (v.empty()) DPSYM_FAIL(cv::Error::StsBadArg, "%s is empty: expected a 1xW CV_64F row vector", name);
    if (v.type() != CV_64FC1)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has type %s: expected CV_64FC1 (float64)", name,
                   cv::typeToString(v.type()).c_str());
    if (v.dims != 2 || v.rows != 1)
        DPSYM_FAIL(cv::Error::StsBadSize, "%s is %dx%d: expected a 1xW row vector", name, v.rows, v.cols);
    const int bad = firstNonFinite(v);
    if (bad >= 0) DPSYM_FAIL(cv::Error::StsBadArg, "%s has a NaN or infinite value at column %d", name, bad);
}

// A 1xW CV_64F result computed from finite signatures: fails when it overflowed.
inline void checkNoOverflow(const cv::Mat& v, const char* what) {
    const int bad = firstNonFinite(v);
    if (bad >= 0)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "%s overflows at column %d (its magnitude exceeds %g)", what, bad,
                   DBL_MAX);
}

inline void checkSignatureWidths(const cv::Mat& a, const cv::Mat& b, const char* nameA, const char* nameB) {
    if (a.cols != b.cols)
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "signature length mismatch: %s has %d columns, %s has %d",
                   nameA, a.cols, nameB, b.cols);
}

// Two images compared pixel by pixel (the symmetry images of two frames):
// the same size and type.
inline void checkSameImageSize(const cv::Mat& a, const cv::Mat& b, const char* nameA, const char* nameB) {
    if (a.size() != b.size())
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "image size mismatch: %s is %dx%d, %s is %dx%d (rows x columns)",
                   nameA, a.rows, a.cols, nameB, b.rows, b.cols);
    if (a.type() != b.type())
        DPSYM_FAIL(cv::Error::StsUnmatchedSizes, "image type mismatch: %s is %s, %s is %s", nameA,
                   cv::typeToString(a.type()).c_str(), nameB, cv::typeToString(b.type()).c_str());
}

}  // namespace detail
}  // namespace dpsym

#endif
