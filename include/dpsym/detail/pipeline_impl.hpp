// Implementation of pipeline.hpp: the signature pipeline and the motion
// detector as cv::Algorithms.
// Included at the end of pipeline.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_PIPELINE_IMPL_HPP
#define DPSYM_DETAIL_PIPELINE_IMPL_HPP

#include <opencv2/core.hpp>

#include <vector>

#include "../pipeline.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

class SignaturePipelineImpl final : public SignaturePipeline {
public:
    SignaturePipelineImpl(const PipelineParams& p, const cv::Ptr<FrontEnd>& f) : params_(p), frontEnd_(f) {
        params_.validate();
    }

    void compute(cv::InputArray frame, cv::OutputArray signature, cv::OutputArray symmetry, cv::OutputArray axes,
                 cv::OutputArray hysteresis, cv::OutputArray panorama) override {
        cv::Mat pano;
        if (frontEnd_) {
            frontEnd_->apply(frame, pano);
            if (pano.empty()) DPSYM_FAIL(cv::Error::StsError, "the front end returned an empty panorama");
            detail::checkImage(pano, "panorama (front end output)");
        } else {
            pano = frame.getMat();
            detail::checkImage(pano, "frame");
        }
        panoramaSignature(pano, signature, params_, symmetry, axes, hysteresis, &stats_);
        if (panorama.needed()) pano.copyTo(panorama);
    }
    PipelineStats getLastStats() const override { return stats_; }

    PipelineParams getParams() const override { return params_; }
    void setParams(const PipelineParams& p) override {
        p.validate();
        params_ = p;
    }
    cv::Ptr<FrontEnd> getFrontEnd() const override { return frontEnd_; }
    void setFrontEnd(const cv::Ptr<FrontEnd>& f) override { frontEnd_ = f; }

    void read(const cv::FileNode& fn) override {
        PipelineParams p = params_;
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        params_.write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.SignaturePipeline"; }

private:
    PipelineParams params_;
    cv::Ptr<FrontEnd> frontEnd_;
    PipelineStats stats_;
};

}  // namespace detail

inline cv::Ptr<SignaturePipeline> SignaturePipeline::create(const PipelineParams& params,
                                                           const cv::Ptr<FrontEnd>& frontEnd) {
    return cv::makePtr<detail::SignaturePipelineImpl>(params, frontEnd);
}

namespace detail {

class MotionDetectorImpl final : public MotionDetector {
public:
    MotionDetectorImpl(const MotionDetectorParams& p, const cv::Ptr<FrontEnd>& f) : params_(p) {
        params_.validate();
        pipeline_ = SignaturePipeline::create(params_.pipeline, f);
        tracker_ = BearingTracker::create(params_.tracker);
    }

    MotionResult apply(cv::InputArray frame, cv::OutputArray symmetry, cv::OutputArray axes,
                       cv::OutputArray hysteresis, cv::OutputArray panorama) override {
        const MotionParams& m = params_.motion;
        MotionResult r;
        cv::Mat S;  // kept only for symmetry_difference
        checkStream(frame);
        if (m.error == MotionError::SymmetryDifference) {
            pipeline_->compute(frame, r.signature, S, axes, hysteresis, panorama);
            if (symmetry.needed()) S.copyTo(symmetry);
        } else {
            pipeline_->compute(frame, r.signature, symmetry, axes, hysteresis, panorama);
        }
        r.noise = pipeline_->getLastStats().noise;
        r.threshold = pipeline_->getLastStats().threshold;
        noteStream(frame);
        if (reference_.count() < m.referenceFrames) {
            reference_.add(r.signature);
            remember(r.signature.clone(), S);
            r.isReference = true;
            return r;
        }
        if (reference_.empty())
            DPSYM_FAIL(cv::Error::StsError,
                       "the reference is empty: reference_frames is 0, so add reference frames first "
                       "(addReference / add_reference)");
        switch (m.error) {
            case MotionError::Paper: signatureError(reference_.mean(), r.signature, r.error); break;
            case MotionError::ZScore:
                zscoreError(reference_.mean(), reference_.variance(), r.signature, m.varianceFloor, r.error);
                break;
            case MotionError::SignatureDifference:
                detail::checkSignatureWidths(reference_.mean(), r.signature, "reference", "signature");
                signatureError(previousSignature_, r.signature, r.error);
                break;
            case MotionError::SymmetryDifference:
                detail::checkSignatureWidths(reference_.mean(), r.signature, "reference", "signature");
                if (previousSymmetry_.empty())
                    DPSYM_FAIL(cv::Error::StsError,
                               "error 'symmetry_difference' needs the previous frame's symmetry image, and the "
                               "reference was built from signatures only: add a frame (addReference / "
                               "add_reference) first");
                symmetryDifference(previousSymmetry_, S, r.error);
                break;
        }
        r.roi = motionRoi(r.error, m.roiWidth, m.smoothing, r.score);
        if (m.peaks > 1)
            r.rois = motionRois(r.score, m.roiWidth, m.peaks, m.peakSeparation);
        else
            r.rois = {r.roi};
        if (m.tracker) {  // before any change of state: a failed update leaves the detector as it was
            std::vector<BearingMeasurement> measurements;
            measurements.reserve(r.rois.size());
            for (const MotionRoi& roi : r.rois) measurements.push_back({roi.bearing, roi.error});
            r.tracks = tracker_->update(measurements, 1.0 / m.frameRate);
        }
        if (m.update == ReferenceUpdate::Running) reference_.blend(r.signature, m.updateRate);
        remember(r.signature.clone(), S);
        return r;
    }

    void addReference(cv::InputArray frame) override {
        cv::Mat s, S;
        checkStream(frame);
        if (params_.motion.error == MotionError::SymmetryDifference)
            pipeline_->compute(frame, s, S);
        else
            pipeline_->compute(frame, s);
        noteStream(frame);
        reference_.add(s);
        remember(s, S);
    }
    void addReferenceSignature(cv::InputArray signature) override {
        reference_.add(signature);
        previousSignature_ = signature.getMat().clone();  // the previous symmetry image stays
    }
    void resetReference() override {
        reference_.reset();
        forget();
        tracker_->reset();
    }
    cv::Mat getReference() const override { return reference_.empty() ? cv::Mat() : reference_.mean(); }
    int getReferenceCount() const override { return reference_.count(); }

    MotionDetectorParams getParams() const override { return params_; }
    void setParams(const MotionDetectorParams& p) override {
        p.validate();
        pipeline_->setParams(p.pipeline);
        tracker_->setParams(p.tracker);
        params_ = p;
        reference_.reset();
        forget();
        tracker_->reset();
    }
    cv::Ptr<SignaturePipeline> getPipeline() const override {
        return SignaturePipeline::create(params_.pipeline, pipeline_->getFrontEnd());
    }

    void read(const cv::FileNode& fn) override {
        MotionDetectorParams p = getParams();
        p.read(fn);
        setParams(p);
    }
    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        getParams().write(fs);
    }
    cv::String getDefaultName() const override { return "dpsym.MotionDetector"; }

private:
    // The previous frame of the difference options: the last signature the
    // detector took (apply, addReference, addReferenceSignature) and the
    // symmetry image of the last frame through the pipeline (apply,
    // addReference), kept under symmetry_difference only.
    void remember(const cv::Mat& signature, const cv::Mat& S) {
        previousSignature_ = signature;
        previousSymmetry_ = S;
    }
    void forget() {
        previousSignature_.release();
        previousSymmetry_.release();
        streamType_ = -1;
    }
    // One stream of frames: the first frame after a reset fixes the size and
    // type (noted once it went through), later ones must match it.
    void checkStream(cv::InputArray frame) const {
        if (streamType_ >= 0)
            detail::checkSameStream(frame.getMat(), streamSize_, streamType_, "the detector",
                                    "resetReference() (Python: reset_reference())");
    }
    void noteStream(cv::InputArray frame) {
        streamSize_ = frame.size();
        streamType_ = frame.type();
    }

    MotionDetectorParams params_;
    cv::Ptr<SignaturePipeline> pipeline_;
    ReferenceSignature reference_;
    cv::Mat previousSignature_, previousSymmetry_;
    cv::Size streamSize_;
    int streamType_ = -1;  // none yet
    cv::Ptr<BearingTracker> tracker_;  // updated under MotionParams::tracker only
};

}  // namespace detail

inline cv::Ptr<MotionDetector> MotionDetector::create(const MotionDetectorParams& params,
                                                     const cv::Ptr<FrontEnd>& frontEnd) {
    return cv::makePtr<detail::MotionDetectorImpl>(params, frontEnd);
}

}  // namespace dpsym

#endif
