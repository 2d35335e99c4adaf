// Symmetry image signatures and the motion region of interest
// (docs/DPS.md sections 4 and 5).
//
//   cv::Mat s, e;
//   dpsym::computeSignature(H, s);                 // s_x = sum over rows of H(y, x), 1xW CV_64F
//   dpsym::ReferenceSignature ref;                 // mean of n signatures
//   ref.add(s0); ref.add(s1);
//   dpsym::signatureError(ref.mean(), s, e);       // e_x = (s_ref_x - s_x)^2
//   dpsym::MotionRoi roi = dpsym::motionRoi(e, 32);  // argmax, width 32, bearing in degrees
#ifndef DPSYM_SIGNATURE_HPP
#define DPSYM_SIGNATURE_HPP

#include <opencv2/core.hpp>

#include "axes.hpp"
#include "detail/errors.hpp"
#include "detail/exact_sum.hpp"

namespace dpsym {

// Section 4: the signature of H (single channel CV_8U, CV_16U or CV_32F), the
// sum of every column, as a 1xW CV_64F row vector.
inline void computeSignature(cv::InputArray H, cv::OutputArray signature) {
    const cv::Mat h = H.getMat();
    detail::checkOneChannelImage(h, "H");
    cv::reduce(h, signature, 0, cv::REDUCE_SUM, CV_64F);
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

// The circular moving average of `error` over 2*radius+1 columns,
// out_x = mean of error_{(x+d) mod W}, |d| <= radius (every column at most
// once, since 2*radius+1 <= W); radius 0 copies. 1xW CV_64F. Each window sum
// is exactly rounded (math.fsum), then divided by 2*radius+1: windows holding
// the same values give the same mean, whatever their order. A window sum
// beyond the double range is an error (StsOutOfRange).
inline void smoothError(cv::InputArray error, cv::OutputArray smoothed, int radius) {
    const cv::Mat e = error.getMat();
    detail::checkSignature(e, "error");
    if (radius < 0 || radius > (e.cols - 1) / 2)
        DPSYM_FAIL(cv::Error::StsOutOfRange,
                   "smoothing must be in [0, %d] (2*smoothing+1 <= the signature length %d), got %d",
                   (e.cols - 1) / 2, e.cols, radius);
    if (radius == 0) {
        e.copyTo(smoothed);
        return;
    }
    const int W = e.cols;
    const double* v = e.ptr<double>();
    cv::Mat mean(1, W, CV_64F);
    double* m = mean.ptr<double>();
    detail::ExactSum window;
    for (int x = 0; x < W; ++x) {
        window.clear();
        for (int d = -radius; d <= radius; ++d) window.add(v[(x + d + W) % W]);
        m[x] = window.sum() / (2 * radius + 1);
    }
    detail::checkNoOverflow(mean, "the window sum of error (smoothing)");
    mean.copyTo(smoothed);
}

// Section 5: the bearing in degrees of column u of a 360-degree panorama of
// width W, theta(u) = (u + 0.5) * 360 / W - 180.
inline double columnBearing(double u, int width) {
    if (width < 1) DPSYM_FAIL(cv::Error::StsOutOfRange, "width must be >= 1, got %d", width);
    detail::checkFinite(u, "column");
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

    bool valid() const { return center >= 0; }
};

// Section 5: the ROI of an error vector (1xW CV_64F, finite), width in 1..W.
// With smoothing > 0 the argmax is taken on the circular moving average over
// 2*smoothing+1 columns (smoothError), which `score` receives; with 0 (the
// paper) on the error itself.
inline MotionRoi motionRoi(cv::InputArray error, int width, int smoothing = 0,
                           cv::OutputArray score = cv::noArray()) {
    const cv::Mat e = error.getMat();
    detail::checkSignature(e, "error");
    const int W = e.cols;
    if (width < 1 || width > W)
        DPSYM_FAIL(cv::Error::StsOutOfRange, "roi_width must be in [1, %d] (the signature length), got %d", W,
                   width);
    cv::Mat sc;
    smoothError(e, sc, smoothing);

    // argmax, ties to the smallest column
    const double* v = sc.ptr<double>();
    int c = 0;
    for (int x = 1; x < W; ++x)
        if (v[x] > v[c]) c = x;

    MotionRoi roi;
    roi.center = c;
    roi.width = width;
    roi.start = ((c - width / 2) % W + W) % W;
    roi.bearing = columnBearing(c, W);
    roi.error = v[c];
    if (score.needed()) sc.copyTo(score);
    return roi;
}

// The reference signature: the mean of the signatures added so far, built
// incrementally (add) and reset; blend() applies a running-mean update. The
// mean is the sum of the signatures divided by their number; a sum beyond
// the double range is an error (StsOutOfRange) that leaves the reference as
// it was.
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
        sum_ = sum;
        ++count_;
        cv::divide(sum_, cv::Scalar(count_), mean_);
    }

    // The running mean: mean <- (1 - rate) * mean + rate * signature, 0 < rate <= 1.
    // Later add() calls continue from the blended mean as if it were the mean
    // of count() signatures.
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
        mean_ = mean;
        sum_ = sum;
    }

    void reset() {
        sum_.release();
        mean_.release();
        count_ = 0;
    }

    // A copy of the mean signature, 1xW CV_64F.
    cv::Mat mean() const {
        if (empty()) DPSYM_FAIL(cv::Error::StsError, "the reference is empty: add a signature first");
        return mean_.clone();
    }
    int count() const { return count_; }
    bool empty() const { return count_ == 0; }
    int width() const { return empty() ? 0 : mean_.cols; }

private:
    cv::Mat sum_, mean_;
    int count_ = 0;
};

}  // namespace dpsym

#endif
