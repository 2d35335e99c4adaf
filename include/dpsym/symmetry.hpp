// DPS: the quantitative bilateral symmetry image (docs/DPS.md section 1).
//
//   dpsym::SymmetryParams p;            // threshold, weights, mask, radius, border
//   cv::Mat S, PL, PR, cost;
//   dpsym::computeSymmetry(img, S, p, PL, PR, cost);   // S = PL + PR per pixel
#ifndef DPSYM_SYMMETRY_HPP
#define DPSYM_SYMMETRY_HPP

#include <climits>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "detail/names.hpp"
#include "params.hpp"

namespace dpsym {

// Which cells (l, r) of the search space a path may use.
enum class MaskType {
    None,    // every cell
    Band,    // |l - r| <= band
    Sector,  // |l - r| <= sector * max(l, r)
    Custom   // customMask(l, r) != 0
};

// Clip: an ordinary image, patterns stop at the image edge.
// Wrap: a cylindrical 360-degree panorama, patterns continue across the seam.
enum class Border { Clip, Wrap };

// Vertical: vertical symmetry axes, patterns along rows.
// Horizontal: horizontal axes, patterns along columns.
enum class Orientation { Vertical, Horizontal };

// What the transition cost t(l, r) compares (docs/costs.md): the pixels
// themselves (the paper's |L - R|), their quantised logarithm, the logarithm
// minus its local mean, or census codes with mirrored windows.
enum class MatchingCost { Absolute, Log, Normalized, Census };

namespace detail {
inline constexpr std::pair<MaskType, const char*> kMaskNames[] = {
    {MaskType::None, "none"}, {MaskType::Band, "band"}, {MaskType::Sector, "sector"}, {MaskType::Custom, "custom"}};
inline constexpr std::pair<Border, const char*> kBorderNames[] = {{Border::Clip, "clip"}, {Border::Wrap, "wrap"}};
inline constexpr std::pair<Orientation, const char*> kOrientationNames[] = {
    {Orientation::Vertical, "vertical"}, {Orientation::Horizontal, "horizontal"}};
inline constexpr std::pair<MatchingCost, const char*> kCostNames[] = {{MatchingCost::Absolute, "absolute"},
                                                                      {MatchingCost::Log, "log"},
                                                                      {MatchingCost::Normalized, "normalized"},
                                                                      {MatchingCost::Census, "census"}};
}  // namespace detail

// Largest census radius: a (2h+1)^2 - 1 bit code per channel, at most 48.
constexpr int kMaxCensusRadius = 3;

// Largest max radius: keeps S = PL + PR within 16 bits.
constexpr int kMaxRadiusLimit = 32767;

// Largest normalize_sigma (pixels): a Gaussian of 6 sigma + 1 = 6001 taps is a
// global mean on any panorama; larger ones only cost time (and 3 sigma must
// stay an int: fuzz_symmetry found 1e247).
constexpr double kMaxNormalizeSigma = 1000.0;
// Smallest normalize_sigma: at 0.5 the centre keeps 62 % of the 3x3 window's
// weight; at 0.2 its neighbours weigh 4e-6 each, the local mean is the pixel
// itself and the cost image is flat (every pixel 128: all perfectly symmetric).
constexpr double kMinNormalizeSigma = 0.5;
// log_scale (levels per natural-log unit) in [1, 1000]: below 1 an 8-bit
// image has at most 4 log levels (ln(259/4) = 4.2 at e = 4); above 1000 the
// float32 rounding of the logarithm in normalized (an ulp of 90 is 7.6e-6)
// reaches a hundredth of a level and grows with the scale (at 1e10 it is
// thousands of levels: the image is noise saturated to 0 and 255).
constexpr double kMinLogScale = 1.0;
constexpr double kMaxLogScale = 1000.0;
// log_epsilon (the offset e, in the input's units) in [1e-6, 1e6]: float32
// (normalized) holds e and log(e) without underflow; a larger e is flat over
// any 16-bit range (the log of 1 + 65535/e is under 0.07).
constexpr double kMinLogEpsilon = 1e-6;
constexpr double kMaxLogEpsilon = 1e6;

struct SymmetryParams {
    double threshold = 100.0;
    double w1 = 1.0;
    double w2 = 1.0;
    double w3 = 1.0;
    MaskType mask = MaskType::Band;
    int band = 2;
    double sector = 0.5;
    int maxRadius = 64;
    Border border = Border::Clip;
    Orientation orientation = Orientation::Vertical;
    cv::Mat customMask;  // CV_8UC1 (maxRadius+1) x (maxRadius+1); row l, column r
    MatchingCost cost = MatchingCost::Absolute;
    double logEpsilon = 4.0;
    double logScale = 32.0;
    double normalizeSigma = 6.0;
    int censusRadius = 1;
    bool endAtSaturation = false;
    double saturationLevel = 255.0;

    static constexpr const char* kTypeName = "SymmetryParams";
    static constexpr const char* kNodeName = "symmetry";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.threshold, "threshold", accept::atLeast(0).orInfinity(),
          "T: a pixel stops growing when the best border cost exceeds it");
        v(s.w1, "w1", accept::atLeast(0), "weight of a step in l only (the left pattern advances)");
        v(s.w2, "w2", accept::atLeast(0), "weight of a step in r only (the right pattern advances)");
        v(s.w3, "w3", accept::atLeast(0), "weight of a diagonal step (both advance), and of (0,0)");
        v(s.mask, "mask", detail::kMaskNames, "which cells (l, r) a path may use");
        v(s.band, "band", accept::atLeast(0).when(s.mask == MaskType::Band), "b of band(b): |l - r| <= b");
        v(s.sector, "sector", accept::atLeast(0).when(s.mask == MaskType::Sector),
          "s of sector(s): |l - r| <= s * max(l, r)");
        v(s.maxRadius, "max_radius", accept::between(0, kMaxRadiusLimit),
          "R: the largest l or r ever visited; each pixel's radius is also bounded by the image (clamped, "
          "no error): min(R, floor(W/2)) under wrap, min(R, x, W-1-x) under clip, W the pattern's length");
        v(s.border, "border", detail::kBorderNames, "clip: an ordinary image; wrap: a 360-degree panorama");
        v(s.orientation, "orientation", detail::kOrientationNames,
          "vertical: vertical axes, patterns along rows; horizontal: along columns");
        v(s.customMask, "custom_mask", "mask 'custom': cell (l, r) is valid where custom_mask[l, r] != 0");
        v(s.cost, "cost", detail::kCostNames,
          "what t(l, r) compares: absolute |L - R|, log, normalized (log minus local mean), census (docs/costs.md)");
        v(s.logEpsilon, "log_epsilon", accept::between(kMinLogEpsilon, kMaxLogEpsilon),
          "e of log and normalized: q from log(max(I, 0) + e)");
        v(s.logScale, "log_scale", accept::between(kMinLogScale, kMaxLogScale),
          "levels per natural-log unit of log and normalized (threshold T counts these levels)");
        v(s.normalizeSigma, "normalize_sigma",
          accept::between(kMinNormalizeSigma, kMaxNormalizeSigma).when(s.cost == MatchingCost::Normalized),
          "sigma in pixels of the Gaussian local mean that normalized subtracts");
        v(s.censusRadius, "census_radius", accept::between(1, kMaxCensusRadius),
          "h of census: a (2h+1) x (2h+1) window, (2h+1)^2 - 1 bits per channel");
        v(s.endAtSaturation, "end_at_saturation",
          "a pattern stops before the first pixel with a channel >= saturation_level (and such a pixel has S = 0)");
        v(s.saturationLevel, "saturation_level", accept::finite(),
          "end_at_saturation: the input level (any channel, before the cost transform) that counts as clipped");
    }

    // Throws cv::Exception naming the first invalid field.
    void validate() const {
        validateFields(*this);
        if (mask == MaskType::Custom) {
            if (customMask.empty())
                DPSYM_FAIL(cv::Error::StsBadArg, "custom_mask is empty but mask is 'custom'");
            if (customMask.type() != CV_8UC1)
                DPSYM_FAIL(cv::Error::StsUnsupportedFormat,
                           "custom_mask has type %s: expected CV_8UC1 (uint8, one channel)",
                           cv::typeToString(customMask.type()).c_str());
            if (customMask.rows != maxRadius + 1 || customMask.cols != maxRadius + 1)
                DPSYM_FAIL(cv::Error::StsBadSize,
                           "custom_mask is %dx%d: expected (max_radius+1)x(max_radius+1) = %dx%d",
                           customMask.rows, customMask.cols, maxRadius + 1, maxRadius + 1);
        }
    }
    // The fields of the node `fn` (e.g. fs["symmetry"]); absent keys keep their values.
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    // The fields into the current node of `fs`.
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The symmetry image S = PL + PR of `src` (CV_8U, CV_16U or CV_32F; 1 or 3
// channels, L1 over channels; params.cost picks what is compared,
// docs/costs.md), and optionally the path ends PL, PR (CV_16UC1)
// and the cost of the returned cell (CV_32FC1), all the size of `src`.
inline void computeSymmetry(cv::InputArray src, cv::OutputArray S, const SymmetryParams& params,
                            cv::OutputArray PL = cv::noArray(), cv::OutputArray PR = cv::noArray(),
                            cv::OutputArray cost = cv::noArray());

// The image the DPS kernel compares for `params.cost` (docs/costs.md), the
// size of `src`: absolute: a copy of src; log, normalized: CV_8U with src's
// channels; census: CV_8U, (2h+1)^2 - 1 channels of 0/1 bits per channel of
// src. computeSymmetry(src) equals DPS on this image with the cost's
// transition (L1, census: L1 against the mirrored code).
inline void computeCostImage(cv::InputArray src, cv::OutputArray dst, const SymmetryParams& params);

// The DPS kernels this program can run on this CPU, narrowest first:
// "scalar" (the reference), "simd128" (SSE2 / NEON), and on x86_64 with GCC
// "avx2", "avx512" where the CPU has them. The widest runs by default
// (AVX-512 only when asked for by name: not yet run on hardware);
// DPSYM_KERNEL=<name> in the environment picks one (docs/choices.md#kernels).
inline std::vector<std::string> availableKernels();

// The same as a cv::Algorithm, configured once and reused.
class SymmetryDetector : public cv::Algorithm {
public:
    static cv::Ptr<SymmetryDetector> create(const SymmetryParams& params = SymmetryParams());

    virtual void compute(cv::InputArray src, cv::OutputArray S, cv::OutputArray PL = cv::noArray(),
                         cv::OutputArray PR = cv::noArray(), cv::OutputArray cost = cv::noArray()) = 0;
    virtual SymmetryParams getParams() const = 0;
    virtual void setParams(const SymmetryParams& params) = 0;
};

}  // namespace dpsym

#include "detail/symmetry_impl.hpp"

#endif
