// Implementation of pipeline.hpp: the signature pipeline and the motion
// detector as cv::Algorithms.
// Included at the end of pipeline.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_PIPELINE_IMPL_HPP
#define DPSYM_DETAIL_PIPELINE_IMPL_HPP

#include <opencv2/core.hpp>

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
        panoramaSignature(pano, signature, params_, symmetry, axes, hysteresis);
        if (panorama.needed()) pano.copyTo(panorama);
    }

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
    }

    MotionResult apply(cv::InputArray frame, cv::OutputArray symmetry, cv::OutputArray axes,
                       cv::OutputArray hysteresis, cv::OutputArray panorama) override {
        MotionResult r;
        pipeline_->compute(frame, r.signature, symmetry, axes, hysteresis, panorama);
        if (reference_.count() < params_.motion.referenceFrames) {
            reference_.add(r.signature);
            r.isReference = true;
            return r;
        }
        if (reference_.empty())
            DPSYM_FAIL(cv::Error::StsError,
                       "the reference is empty: reference_frames is 0, so add reference frames first "
                       "(addReference / add_reference)");
        signatureError(reference_.mean(), r.signature, r.error);
        r.roi = motionRoi(r.error, params_.motion.roiWidth, params_.motion.smoothing, r.score);
        if (params_.motion.update == ReferenceUpdate::Running)
            reference_.blend(r.signature, params_.motion.updateRate);
        return r;
    }

    void addReference(cv::InputArray frame) override {
        cv::Mat s;
        pipeline_->compute(frame, s);
        reference_.add(s);
    }
    void addReferenceSignature(cv::InputArray signature) override { reference_.add(signature); }
    void resetReference() override { reference_.reset(); }
    cv::Mat getReference() const override { return reference_.empty() ? cv::Mat() : reference_.mean(); }
    int getReferenceCount() const override { return reference_.count(); }

    MotionDetectorParams getParams() const override { return params_; }
    void setParams(const MotionDetectorParams& p) override {
        p.validate();
        pipeline_->setParams(p.pipeline);
        params_ = p;
        reference_.reset();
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
    MotionDetectorParams params_;
    cv::Ptr<SignaturePipeline> pipeline_;
    ReferenceSignature reference_;
};

}  // namespace detail

inline cv::Ptr<MotionDetector> MotionDetector::create(const MotionDetectorParams& params,
                                                     const cv::Ptr<FrontEnd>& frontEnd) {
    return cv::makePtr<detail::MotionDetectorImpl>(params, frontEnd);
}

}  // namespace dpsym

#endif
