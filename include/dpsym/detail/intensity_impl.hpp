// Implementation of intensity.hpp (docs/decision.md, "Single-evidence detectors").
#ifndef DPSYM_DETAIL_INTENSITY_IMPL_HPP
#define DPSYM_DETAIL_INTENSITY_IMPL_HPP

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "../intensity.hpp"

namespace dpsym {
namespace detail {

class IntensityMotionDetectorImpl final : public IntensityMotionDetector {
public:
    explicit IntensityMotionDetectorImpl(const IntensityMotionParams& p) : p_(p) {
        p_.validate();
        reset();
    }

    MotionResult apply(cv::InputArray panorama) override {
        const cv::Mat P = panorama.getMat();
        checkPanorama8U(P, "panorama");
        checkStreamFrame(P, size_, p_);
        MotionResult r;
        cv::Mat e;
        const bool first = !evidence(P, e);
        size_ = P.size();
        if (decision_.reference(first ? std::vector<cv::Mat>{} : std::vector<cv::Mat>{e}, p_)) {
            r.isReference = true;
            return r;
        }
        decision_.decideOne(e, p_, r);
        return r;
    }

    void reset() override {
        decision_.reset();
        prev_.release();
        size_ = cv::Size();
        mog_ = p_.kind == IntensityKind::Mog2
                   ? cv::createBackgroundSubtractorMOG2(p_.history, p_.varThreshold, /*detectShadows=*/false)
                   : cv::Ptr<cv::BackgroundSubtractorMOG2>();
    }
    int getReferenceCount() const override { return decision_.referenceCount(); }
    IntensityMotionParams getParams() const override { return p_; }
    cv::String getDefaultName() const override { return "dpsym.IntensityMotionDetector"; }

private:
    // The frame's evidence e (1xW CV_64F); false for the stream's first
    // frame, which has none (mog2: it starts the background model).
    bool evidence(const cv::Mat& P, cv::Mat& e) {
        const bool first = size_.empty();
        if (p_.kind == IntensityKind::Mog2) {
            cv::Mat fg, counts;
            mog_->apply(P, fg);
            if (first) return false;
            cv::reduce(fg, counts, 0, cv::REDUCE_SUM, CV_64F);
            smoothError(counts / 255.0, e, p_.smoothing, "smoothing");
            e += p_.countOffset;
            return true;
        }
        cv::Mat cur;
        if (p_.kind == IntensityKind::LogNorm)
            cur = illuminationNormalised(P, p_.logOffset, p_.blurSigma, CV_64F);
        else
            P.convertTo(cur, CV_64F);
        const cv::Mat prev = prev_;
        prev_ = cur;
        if (first) return false;
        columnChange(prev, cur, p_.smoothing, e);
        return true;
    }

    IntensityMotionParams p_;
    cv::Ptr<cv::BackgroundSubtractorMOG2> mog_;
    cv::Mat prev_;
    cv::Size size_;
    CalibratedDecision decision_{1};
};

}  // namespace detail

inline cv::Ptr<IntensityMotionDetector> IntensityMotionDetector::create(const IntensityMotionParams& params) {
    return cv::makePtr<detail::IntensityMotionDetectorImpl>(params);
}

}  // namespace dpsym

#endif
