// Pre-processing of raw catadioptric frames as the paper does it: extract the
// mirror region, median filter, histogram equalisation over the mirror region
// only (global, the paper, or local: CLAHE); each step switchable. Plus an
// estimate of the mirror disc from an image and of a frame's noise level.
//
//   dpsym::MirrorRegion region = dpsym::estimateMirrorRegion(frame);  // centre, rim radius
//   region.innerRadius = 0.2 * region.outerRadius;                     // hide the camera
//   dpsym::preprocessFrame(frame, out, dpsym::PreprocessParams(), region);
#ifndef DPSYM_PREPROCESS_HPP
#define DPSYM_PREPROCESS_HPP

#include <utility>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "mirror.hpp"
#include "params.hpp"

namespace dpsym {

// How `equalize` equalises: one histogram over the region (the paper) or
// contrast-limited adaptive equalisation (cv::createCLAHE) within it.
enum class Equalization { Global, Clahe };

namespace detail {
inline constexpr std::pair<Equalization, const char*> kEqualizationNames[] = {{Equalization::Global, "global"},
                                                                             {Equalization::Clahe, "clahe"}};
}  // namespace detail

// The largest clahe_clip: OpenCV's limit per histogram bin is clip * (tile
// pixels) / 256, so at 256 a bin may hold the whole tile, which is no
// clipping; a larger clip is the same (and a large enough one, 1e10 for
// 32x32 tiles, overflows OpenCV's int limit, which then clips hardest).
// clahe_clip is in (0, 256].
constexpr double kMaxClaheClip = 256.0;

struct PreprocessParams {
    bool grayscale = true;
    bool extractRegion = true;
    bool median = true;
    int medianKsize = 3;
    bool equalize = true;
    Equalization equalization = Equalization::Global;
    double claheClip = 2.0;
    int claheTiles = 8;

    static constexpr const char* kTypeName = "PreprocessParams";
    static constexpr const char* kNodeName = "preprocess";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.grayscale, "grayscale", "BGR frames become grey first (DPS on intensities)");
        v(s.extractRegion, "extract_region", "pixels outside the mirror region become 0");
        v(s.median, "median", "a median filter ...");
        v(s.medianKsize, "median_ksize", accept::anything(), "... of this aperture: odd, 3..255");
        v(s.equalize, "equalize", "histogram equalisation computed over the mirror region only ...");
        v(s.equalization, "equalization", detail::kEqualizationNames,
          "... global: one histogram (the paper); clahe: cv::createCLAHE on the region's bounding box");
        v(s.claheClip, "clahe_clip", accept::aboveUpTo(0, kMaxClaheClip),
          "clahe: the clip limit (cv::CLAHE::setClipLimit): a bin holds at most clip / 256 of a tile's pixels; "
          "256: no clipping");
        v(s.claheTiles, "clahe_tiles", accept::between(1, 64), "clahe: tiles per side (tile grid n x n)");
    }

    void validate() const {
        validateFields(*this);
        if (median && (medianKsize < 3 || medianKsize > 255 || medianKsize % 2 == 0))
            DPSYM_FAIL(cv::Error::StsOutOfRange, "median_ksize must be odd and in [3, 255], got %d", medianKsize);
    }
    bool needsRegion() const { return extractRegion || equalize; }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Copy of `src` with the pixels outside the region set to `fill` (finite;
// saturated to src's depth).
inline void extractMirrorRegion(cv::InputArray src, cv::OutputArray dst, const MirrorRegion& region,
                                double fill = 0.0);

// Histogram equalisation of a CV_8UC1 image computed over the pixels where
// mask != 0 only (CV_8UC1, same size; empty = the whole image); the mapping
// is applied to those pixels, the others are copied unchanged. CV_8UC3 (BGR)
// is equalised on its luma (Y of YCrCb), chroma kept. The mapping rounds
// exactly (see detail::equalizationLut), so it may differ from
// cv::equalizeHist by one level.
inline void equalizeHistMasked(cv::InputArray src, cv::InputArray mask, cv::OutputArray dst);

// Contrast-limited adaptive histogram equalisation (cv::createCLAHE with
// clip limit `clip` in (0, 256] (kMaxClaheClip; 256: no clipping) and a tiles x tiles grid, 1..64) restricted to the
// pixels where mask != 0 (CV_8UC1, same size; empty = the whole image): CLAHE
// runs on the mask's bounding box, whose pixels outside the mask are first set
// to the mean of those inside (rounded), so that the rim does not pull the
// tiles' histograms towards the outside's value; the result is copied to the
// mask's pixels, the others are copied unchanged. CV_8UC3 (BGR): on the luma
// (Y of YCrCb), chroma kept. An empty mask region leaves src as it is.
inline void claheMasked(cv::InputArray src, cv::InputArray mask, cv::OutputArray dst, double clip = 2.0,
                        int tiles = 8);

// A robust estimate of the noise standard deviation of an image (single
// channel or several, CV_8U, CV_16U, CV_32F; at least 2 columns): with d the
// absolute differences |I(y, x+1) - I(y, x)| of horizontal neighbours (x = 0
// .. W-2, no wrap; every channel), m the lower median of d (element
// floor((n-1)/2) of the n sorted values), sigma = m / (0.6745 * sqrt(2)):
// the median absolute deviation of the neighbour differences (their median
// is 0) scaled to a Gaussian's sigma (a difference of two samples of sigma
// has sigma sqrt(2)). Edges and texture are a minority of d and do not move
// its median; 8-bit quantisation does (m is an integer there: the estimate
// takes the values 0, 1.048, 2.097, ...). Deterministic.
inline double estimateNoise(cv::InputArray image);

// The steps in the paper's order: (grey,) extract the mirror region, median
// filter, equalisation over the region (global or CLAHE). src: CV_8UC1 or CV_8UC3 (BGR).
// `region` is used by extractRegion and equalize; its centre must lie on src.
inline void preprocessFrame(cv::InputArray src, cv::OutputArray dst, const PreprocessParams& params,
                            const MirrorRegion& region);

// Estimate of the mirror disc of a catadioptric image (CV_8UC1 or CV_8UC3):
// the circle of the mirror rim found by cv::HoughCircles on a reduced copy,
// refined by a least-squares circle fit to the full-resolution edge points
// near it whose gradient points along the radius. The centre must lie on the
// image; the rim may be cut by the image border. radii in pixels, 0 = automatic
// (0.25 * the shorter side to 0.75 * the longer side). Returns the centre and
// outerRadius = the rim radius, innerRadius = 0. Throws (StsError) when no rim
// is found: no circle, or a circle that is not an edge (detail::rimSupport:
// fewer than 90 of its rays on the image, or under half of them on the edge,
// as on noise or texture).
inline MirrorRegion estimateMirrorRegion(cv::InputArray image, double minRadius = 0.0, double maxRadius = 0.0);

}  // namespace dpsym

#include "detail/preprocess_impl.hpp"

#endif
