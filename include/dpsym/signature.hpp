// Symmetry image signatures and the motion region of interest
// (docs/DPS.md sections 4 and 5).
//
//   cv::Mat s, e;
//   dpsym::computeSignature(H, s);                 // s_x = sum over rows of H(y, x), 1xW CV_64F
//   dpsym::ReferenceSignature ref;                 // mean of n signatures
//   ref.add(s0); ref.add(s1);
//   dpsym::signatureError(ref.mean(), s, e);       // e_x = (s_ref_x - s_x)^2
//   dpsym::MotionRoi roi = dpsym::motionRoi(e, 32);  // argmax, width 32, bearing in degrees
//   std::vector<dpsym::MotionRoi> rois = dpsym::motionRois(e, 32, 3, 32);  // the 3 strongest peaks
//
// Noise-aware options (docs/signatures.md, "Error options"): ref.variance(),
// zscoreError (the error over the reference's per-column variance) and
// symmetryDifference (frame-to-frame change of the dense symmetry image).
#ifndef DPSYM_SIGNATURE_HPP
#define DPSYM_SIGNATURE_HPP

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

#include "axes.hpp"
#include "detail/errors.hpp"
#include "detail/exact_sum.hpp"
#include "detail/fp.hpp"

namespace dpsym {

// The documented ranges of the decision's floors (docs/decision.md, "Ranges").
// sigma_floor, structure_sigma_floor: (0, 5] log units. The bound an evidence
// must pass is k * sigma above the null mean (k about 2.4 at the default
// false_alarm_rate); at a floor of 5 that is e^12, 160,000 times the null
// level, beyond any evidence of a real or simulated frame (the simulated
// walker's strongest is e^4.3): a larger floor can only mean "never detect".
constexpr double kMaxSigmaFloor = 5.0;
// variance_floor: (0, 1e100] signature units squared. A floor above every
// column's variance makes zscore the paper's error divided by the floor (the
// same ROI); up to 1e100 the quotient of any squared difference above 1e-200
// stays a normal double, beyond it the errors underflow to 0 and the ROI is
// lost.
constexpr double kMaxVarianceFloor = 1e100;

// Section 4: the signature of H (single channel CV_8U, CV_16U or CV_32F), the
// sum of every column, as a 1xW CV_64F row vector.
inline void computeSignature(cv::InputArray H, cv::OutputArray signature) {
    const cv::Mat h = H.getMat();
    detail::checkOneChannelImage(h, "H");
    cv::reduce(h, signature, 0, cv::REDUCE_SUM, CV_64F);
}

// A soft signature (docs/signatures.md, "Soft signatures"): of the dense
// symmetry image S (single channel CV_8U, CV_16U or CV_32F, finite),
// s_x = sum over rows y of max(S(y, x) - level, 0), each term rounded to
// double once (S - level) and the column's sum exactly rounded (math.fsum,
// detail::ExactSum), 1xW CV_64F. level finite; level 0 on S >= 0 gives the
// column sums of S. It changes by as much as S changes (no NMS, no
// hysteresis switching axes on and off).
inline void symmetrySignature(cv::InputArray S, cv::OutputArray signature, double level = 0.0) {
    const cv::Mat m = S.getMat();
    detail::checkOneChannelImage(m, "S");
    detail::checkFinite(level, "signature level");
    if (m.depth() != CV_32F && level == std::floor(level) && std::abs(level) <= 65536 && m.rows <= (1 << 20)) {
        // integer S and level: every term is an integer below 2^17 and every
        // column sum below 2^37, so the plain sum is exact (the fsum's value)
        cv::Mat f, out;
        m.convertTo(f, CV_64F);
        f -= level;
        f = cv::max(f, 0.0);
        cv::reduce(f, out, 0, cv::REDUCE_SUM, CV_64F);
        out.copyTo(signature);
        return;
    }
    cv::Mat f;
    m.convertTo(f, CV_64F);  // exact for every accepted type
    if (!cv::checkRange(f)) DPSYM_FAIL(cv::Error::StsBadArg, "S must be finite");
    cv::Mat out(1, f.cols, CV_64F);
    double* o = out.ptr<double>();
    std::vector<detail::ExactSum> sums(static_cast<size_t>(f.cols));
    for (int y = 0; y < f.rows; ++y) {
        const double* p = f.ptr<double>(y);
        for (int x = 0; x < f.cols; ++x) {
            const double t = p[x] - level;
            if (t > 0) sums[static_cast<size_t>(x)].add(t);
        }
    }
    for (int x = 0; x < f.cols; ++x) o[x] = sums[static_cast<size_t>(x)].sum();
    detail::checkNoOverflow(out, "the soft signature");
    out.copyTo(signature);
}

// Section 5: e_x = (reference_x - signature_x)^2, 1xW CV_64F; an e_x beyond
// the double range is an error (StsOutOfRange).
inline void signatureError(cv::InputArray reference, cv::InputArray signature, cv::OutputArray error) {
    const cv::Mat r = reference.getMat(), s = signature.getMat();
    detail::checkSignature(r, "reference");
    detail::checkSignature(s, "signature");
    detail::checkSignatureWidths(r, s, "reference", "signature");
    cv::Mat d, e;
    cv::subtract(r, s, d);
    cv::multiply(d, d, e);
    detail::checkNoOverflow(e, "the error (reference - signature)^2");
    e.copyTo(error);
}

// The noise-aware error (docs/signatures.md, "zscore"):
// e_x = (reference_x - signature_x)^2 / max(variance_x, floor), 1xW CV_64F.
// The numerator is signatureError's (the same bits); variance is the
// reference's per-column variance (finite, >= 0), floor > 0 finite. A result
// beyond the double range is an error (StsOutOfRange).
inline void zscoreError(cv::InputArray reference, cv::InputArray variance, cv::InputArray signature, double floor,
                        cv::OutputArray error) {
    const cv::Mat r = reference.getMat(), v = variance.getMat(), s = signature.getMat();
    detail::checkSignature(r, "reference");
    detail::checkSignature(v, "variance");
    detail::checkSignature(s, "signature");
    detail::checkSignatureWidths(r, s, "reference", "signature");
    detail::checkSignatureWidths(r, v, "reference", "variance");
    if (!(floor > 0 && floor <= kMaxVarianceFloor))
        DPSYM_FAIL(cv::Error::StsBadArg, "variance_floor must be in (0, %g], got %g", kMaxVarianceFloor, floor);
    const double* pv = v.ptr<double>();
    for (int x = 0; x < v.cols; ++x)
        if (pv[x] < 0) DPSYM_FAIL(cv::Error::StsBadArg, "variance must be >= 0, got %g at column %d", pv[x], x);
    cv::Mat e;
    signatureError(r, s, e);
    double* pe = e.ptr<double>();
    for (int x = 0; x < e.cols; ++x) pe[x] = pe[x] / std::max(pv[x], floor);
    detail::checkNoOverflow(e, "the z-score error (reference - signature)^2 / max(variance, variance_floor)");
    e.copyTo(error);
}

// The frame-to-frame change of the dense symmetry image (docs/signatures.md,
// "symmetry_difference"): e_x = sum over rows y of |current(y,x) - previous(y,x)|,
// 1xW CV_64F. Both single channel CV_8U, CV_16U or CV_32F of the same size and
// type (StsUnmatchedSizes otherwise). Exact for CV_8U and CV_16U (each term is
// an integer, every partial sum below 2^53).
inline void symmetryDifference(cv::InputArray previous, cv::InputArray current, cv::OutputArray difference) {
    const cv::Mat a = previous.getMat(), b = current.getMat();
    detail::checkOneChannelImage(a, "previous symmetry image");
    detail::checkOneChannelImage(b, "symmetry image");
    detail::checkSameImageSize(a, b, "the previous frame's symmetry image", "this frame's symmetry image");
    cv::Mat d, e;
    cv::absdiff(a, b, d);
    cv::reduce(d, e, 0, cv::REDUCE_SUM, CV_64F);
    detail::checkNoOverflow(e, "the symmetry difference");
    e.copyTo(difference);
}

// The circular moving average of `error` over 2*radius+1 columns,
// out_x = mean of error_{(x+d) mod W}, |d| <= radius (every column at most
// once, since 2*radius+1 <= W); radius 0 copies. 1xW CV_64F. Each window sum
// is exactly rounded (math.fsum), then divided by 2*radius+1: windows holding
// the same values give the same mean, whatever their order. A window sum
// beyond the double range is an error (StsOutOfRange).
// `name` names radius in messages (motionRoi's "smoothing").
inline void smoothError(cv::InputArray error, cv::OutputArray smoothed, int radius, const char* name = "radius") {
    const cv::Mat e = error.getMat();
    detail::checkSignature(e, "error");
    if (radius < 0 || radius > (e.cols - 1) / 2)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "%s must be in [0, %d] (2*%s+1 <= the signature length %d), got %d",
                   name, (e.cols - 1) / 2, name, e.cols, radius);
    if (radius == 0) {
        e.copyTo(smoothed);
        return;
    }
    const int W = e.cols;
    const double* v = e.ptr<double>();
    cv::Mat mean(1, W, CV_64F);
    double* m = mean.ptr<double>();
    // The window slides: the exact sum drops the column that leaves and adds
    // the one that enters, so each sum is still the exactly rounded sum of
    // its 2 radius + 1 terms (bit for bit the sum of a fresh window). A slid
    // sum that is not finite (an intermediate of 2 radius terms can overflow
    // where the window does not) is taken again from a fresh window.
    detail::ExactSum window;
    const auto fresh = [&](int x) {
        window.clear();
        for (int d = -radius; d <= radius; ++d) window.add(v[(x + d + W) % W]);
        return window.sum();
    };
    for (int x = 0; x < W; ++x) {
        double s;
        if (x == 0) {
            s = fresh(0);
        } else {
            window.add(-v[(x - radius - 1 + W) % W]);
            window.add(v[(x + radius) % W]);
            s = window.sum();
            if (!std::isfinite(s)) s = fresh(x);
        }
        m[x] = s / (2 * radius + 1);
    }
    detail::checkNoOverflow(mean, "the window sum of error (smoothing)");
    mean.copyTo(smoothed);
}

// Section 5: the bearing in degrees of column u of a 360-degree panorama of
// width W, theta(u) = (u + 0.5) * 360 / W - 180, for -0.5 <= u <= W - 0.5
// (the outer edges of columns 0 and W-1; a column past them is an error, not
// a bearing past 180 degrees).
inline double columnBearing(double u, int width) {
    if (width < 1) DPSYM_FAIL(cv::Error::StsOutOfRange, "width must be >= 1, got %d", width);
    detail::checkFinite(u, "column");
    if (!(u >= -0.5 && u <= width - 0.5))
        DPSYM_FAIL(cv::Error::StsOutOfRange, "column must be in [-0.5, %g] (the outer edges of columns 0 and "
                   "width - 1), got %g", width - 0.5, u);
    return (u + 0.5) * 360.0 / width - 180.0;
}

// The motion region of interest: `width` columns centred at the column of
// largest error, wrapping around the seam.
struct MotionRoi {
    int center = -1;       // c = argmax of the error (ties: smallest column); -1: none
    int width = 0;         // number of columns
    int start = 0;         // first column, (c - floor(width/2)) mod W; the ROI is start .. start+width-1 mod W
    double bearing = 0.0;  // theta(c) in degrees
    double error = 0.0;    // the error (or smoothed error) at c
    // The peak's extent: the maximal circular run of columns through c whose
    // score is >= error / 2, from extentStart rightwards (increasing, mod W)
    // to extentEnd inclusive; extentStart > extentEnd when it crosses the
    // seam; 0 .. W-1 when every column qualifies.
    int extentStart = 0;
    int extentEnd = 0;

    bool valid() const { return center >= 0; }
};

namespace detail {

inline void checkRoiWidth(int width, int W) {
    if (width < 1 || width > W)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "roi_width must be in [1, %d] (the signature length), got %d", W,
                   width);
}

// The ROI centred at column c of the score v[0..W-1], with its extent.
inline MotionRoi roiAt(const double* v, int W, int c, int width) {
    MotionRoi roi;
    roi.center = c;
    roi.width = width;
    roi.start = ((c - width / 2) % W + W) % W;
    roi.bearing = columnBearing(c, W);
    roi.error = v[c];
    const double half = v[c] * 0.5;
    int left = 0, right = 0;  // columns taken on each side of c
    while (left < W - 1 && v[((c - left - 1) % W + W) % W] >= half) ++left;
    if (left == W - 1) {  // every column: the whole circle
        roi.extentStart = 0;
        roi.extentEnd = W - 1;
        return roi;
    }
    while (v[(c + right + 1) % W] >= half) ++right;  // stops at the column < half found on the left at the latest
    roi.extentStart = ((c - left) % W + W) % W;
    roi.extentEnd = (c + right) % W;
    return roi;
}

// argmax of v, ties to the smallest column.
inline int argmaxSmallest(const double* v, int W) {
    int c = 0;
    for (int x = 1; x < W; ++x)
        if (v[x] > v[c]) c = x;
    return c;
}

}  // namespace detail

// Section 5: the ROI of an error vector (1xW CV_64F, finite), width in 1..W.
// With smoothing > 0 the argmax is taken on the circular moving average over
// 2*smoothing+1 columns (smoothError), which `score` receives; with 0 (the
// paper) on the error itself. The extent is that of the peak in the score.
inline MotionRoi motionRoi(cv::InputArray error, int width, int smoothing = 0,
                           cv::OutputArray score = cv::noArray()) {
    const cv::Mat e = error.getMat();
    detail::checkSignature(e, "error");
    const int W = e.cols;
    detail::checkRoiWidth(width, W);
    cv::Mat sc;
    smoothError(e, sc, smoothing, "smoothing");
    const double* v = sc.ptr<double>();
    const MotionRoi roi = detail::roiAt(v, W, detail::argmaxSmallest(v, W), width);
    if (score.needed()) sc.copyTo(score);
    return roi;
}

// Several ROIs (docs/signatures.md, "Several ROIs"): the k strongest peaks of
// the circular score (1xW CV_64F, finite; no smoothing is applied here),
// greedily: the argmax (ties: the smallest column), then among the columns
// whose circular distance min(|x - c|, W - |x - c|) to every centre chosen so
// far is >= separation the one of largest score (ties: the smallest column),
// and so on, until k are chosen or no column is left. width in 1..W, k >= 1,
// separation >= 1, or 0 for `width` (adjacent ROIs do not overlap). The
// first ROI is motionRoi(score, width); the list is in order of choice
// (non-increasing score).
inline std::vector<MotionRoi> motionRois(cv::InputArray score, int width, int k, int separation = 0) {
    const cv::Mat sc = score.getMat();
    detail::checkSignature(sc, "score");
    const int W = sc.cols;
    detail::checkRoiWidth(width, W);
    if (k < 1) DPSYM_FAIL(cv::Error::StsOutOfRange, "peaks must be >= 1, got %d", k);
    if (separation < 0)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "peak_separation must be >= 0 (0: the ROI width), got %d", separation);
    const int sep = separation == 0 ? width : separation;
    const double* v = sc.ptr<double>();
    std::vector<MotionRoi> rois;
    std::vector<char> allowed(W, 1);
    for (int n = 0; n < k; ++n) {
        int c = -1;
        for (int x = 0; x < W; ++x)
            if (allowed[x] && (c < 0 || v[x] > v[c])) c = x;
        if (c < 0) break;
        rois.push_back(detail::roiAt(v, W, c, width));
        for (int x = 0; x < W; ++x) {
            const int d = std::abs(x - c);
            if (std::min(d, W - d) < sep) allowed[x] = 0;
        }
    }
    return rois;
}

// The reference signature: the mean of the signatures added so far, built
// incrementally (add) and reset; blend() applies a running-mean update. The
// mean is the sum of the signatures divided by their number; a sum beyond
// the double range is an error (StsOutOfRange) that leaves the reference as
// it was. Beside the mean it keeps the per-column variance of the signatures
// (docs/signatures.md, "Reference variance"): the population variance of the
// added signatures (Welford's update), exponentially weighted under blend().
class ReferenceSignature {
public:
    // Adds a 1xW CV_64F signature; every signature must have the first one's width.
    void add(cv::InputArray signature) {
        const cv::Mat s = signature.getMat();
        detail::checkSignature(s, "signature");
        cv::Mat sum;
        if (count_ == 0) {
            sum = cv::Mat::zeros(1, s.cols, CV_64F) + s;
        } else {
            detail::checkSignatureWidths(sum_, s, "reference", "signature");
            sum = sum_ + s;
        }
        detail::checkNoOverflow(sum, "the sum of the reference signatures (signature added)");
        cv::Mat mean;
        cv::divide(sum, cv::Scalar(count_ + 1), mean);
        // Welford: m2 <- max(0, m2 + (s - mean_old) * (s - mean_new)); m2 = 0 for the first
        cv::Mat m2 = count_ == 0 ? cv::Mat::zeros(1, s.cols, CV_64F) : m2_.clone();
        if (count_ > 0) {
            const double *ps = s.ptr<double>(), *po = mean_.ptr<double>(), *pn = mean.ptr<double>();
            double* pm = m2.ptr<double>();
            for (int x = 0; x < s.cols; ++x) {
                const double t = pm[x] + detail::rounded((ps[x] - po[x]) * (ps[x] - pn[x]));
                pm[x] = t < 0 ? 0.0 : t;  // a rounding below 0 is 0; an overflow (inf, NaN) stays for variance()
            }
        }
        sum_ = sum;
        mean_ = mean;
        m2_ = m2;
        ++count_;
    }

    // The running mean: mean <- (1 - rate) * mean + rate * signature, 0 < rate <= 1,
    // and the exponentially weighted variance:
    // variance <- (1 - rate) * (variance + rate * d^2), d = signature - mean (the mean before).
    // Later add() calls continue from the blended mean and variance as if
    // they were those of count() signatures.
    void blend(cv::InputArray signature, double rate) {
        const cv::Mat s = signature.getMat();
        if (empty()) DPSYM_FAIL(cv::Error::StsError, "the reference is empty: add a signature before blend");
        detail::checkSignature(s, "signature");
        detail::checkSignatureWidths(mean_, s, "reference", "signature");
        detail::checkRate(rate, "update_rate");
        cv::Mat mean;
        cv::addWeighted(mean_, 1.0 - rate, s, rate, 0.0, mean);
        const cv::Mat sum = mean * static_cast<double>(count_);
        detail::checkNoOverflow(sum, "the blended reference times its count (signature blended)");
        cv::Mat m2(1, s.cols, CV_64F);
        const double *ps = s.ptr<double>(), *po = mean_.ptr<double>(), *pm = m2_.ptr<double>();
        double* pn = m2.ptr<double>();
        const double n = static_cast<double>(count_);
        for (int x = 0; x < s.cols; ++x) {
            const double d = ps[x] - po[x];
            const double var = pm[x] / n;
            pn[x] = detail::rounded((1.0 - rate) * (var + detail::rounded(rate * detail::rounded(d * d)))) * n;
        }
        mean_ = mean;
        sum_ = sum;
        m2_ = m2;
    }

    void reset() {
        sum_.release();
        mean_.release();
        m2_.release();
        count_ = 0;
    }

    // A copy of the mean signature, 1xW CV_64F.
    cv::Mat mean() const {
        if (empty()) DPSYM_FAIL(cv::Error::StsError, "the reference is empty: add a signature first");
        return mean_.clone();
    }
    // The per-column variance, 1xW CV_64F, >= 0: m2 / count (0 for one
    // signature). A variance beyond the double range (signatures near
    // +-1e154 and beyond) is an error (StsOutOfRange) here, not in add().
    cv::Mat variance() const {
        if (empty()) DPSYM_FAIL(cv::Error::StsError, "the reference is empty: add a signature first");
        cv::Mat v;
        cv::divide(m2_, cv::Scalar(count_), v);
        detail::checkNoOverflow(v, "the variance of the reference signatures");
        return v;
    }
    int count() const { return count_; }
    bool empty() const { return count_ == 0; }
    int width() const { return empty() ? 0 : mean_.cols; }

private:
    cv::Mat sum_, mean_, m2_;  // m2_: count * variance
    int count_ = 0;
};

}  // namespace dpsym

#endif
