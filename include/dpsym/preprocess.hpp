// Pre-processing of raw catadioptric frames as the paper does it: extract the
// mirror region, median filter, histogram equalisation over the mirror region
// only; each step switchable. Plus an estimate of the mirror disc from an image.
//
//   dpsym::MirrorRegion region = dpsym::estimateMirrorRegion(frame);  // centre, rim radius
//   region.innerRadius = 0.2 * region.outerRadius;                     // hide the camera
//   dpsym::preprocessFrame(frame, out, dpsym::PreprocessParams(), region);
#ifndef DPSYM_PREPROCESS_HPP
#define DPSYM_PREPROCESS_HPP

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "mirror.hpp"

namespace dpsym {

struct PreprocessParams {
    bool grayscale = true;
    bool extractRegion = true;
    bool median = true;
    int medianKsize = 3;
    bool equalize = true;

    static constexpr const char* kTypeName = "PreprocessParams";
    static constexpr const char* kNodeName = "preprocess";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.grayscale, "grayscale", "BGR frames become grey first (DPS on intensities)");
        v(s.extractRegion, "extract_region", "pixels outside the mirror region become 0");
        v(s.median, "median", "a median filter ...");
        v(s.medianKsize, "median_ksize", accept::anything(), "... of this aperture: odd, 3..255");
        v(s.equalize, "equalize", "histogram equalisation computed over the mirror region only");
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

// The steps in the paper's order: (grey,) extract the mirror region, median
// filter, equalisation over the region. src: CV_8UC1 or CV_8UC3 (BGR).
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
