// Implementation of pipeline.hpp: the signature pipeline and the motion
// detector as cv::Algorithms.
// Included at the end of pipeline.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_PIPELINE_IMPL_HPP
#define DPSYM_DETAIL_PIPELINE_IMPL_HPP

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <vector>

#include "../pipeline.hpp"  // and decision.hpp: detail::Evidence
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
        panoramaSignatureWith(pano, signature, params_, work_, symmetry, axes, hysteresis, &stats_);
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
    PipelineWork work_;  // the images of the last frame, written over by the next
};

}  // namespace detail

inline cv::Ptr<SignaturePipeline> SignaturePipeline::create(const PipelineParams& params,
                                                           const cv::Ptr<FrontEnd>& frontEnd) {
    return cv::makePtr<detail::SignaturePipelineImpl>(params, frontEnd);
}

namespace detail {

// The symmetry detector's decision (docs/decision.md, "The symmetry
// detector's decision"): one evidence, the chosen error smoothed as the
// ROI's score, against its per-column noise level and null sample
// (detail::Evidence), calibrated on the reference.
class MotionDecision {
public:
    // A reference signature, and the error it gives against the previous
    // frame (the difference errors' null evidence; empty: none).
    void addReference(const cv::Mat& signature, const cv::Mat& difference) {
        signatures_.push_back(signature.clone());
        if (!difference.empty()) differences_.push_back(difference.clone());
    }
    void reset() { *this = MotionDecision(); }

    // The decision on a compared frame's evidence e (its score) whose first
    // ROI is centred at column `center`; calibrates first when the reference
    // changed since. detected stays empty and level NaN without a decision
    // (fewer than 3 reference signatures, or fewer than 2 null evidences).
    void decide(const MotionParams& m, const cv::Mat& e, int center, std::optional<bool>& detected,
                double& level) {
        if (calibratedOn_ != signatures_.size() + differences_.size() && !calibrate(m)) return;
        const cv::Mat z = evidence_.normalise(e);
        const int W = z.cols;
        const double* zp = z.ptr<double>();
        const double x = logOfMax(zp, W);
        double mu, sigma, k;
        evidence_.stats(m.sigmaFloor, m.falseAlarmRate, mu, sigma, k);
        level = (x - mu) / sigma;
        const bool raw = level > k;
        detected = raw;
        if (m.confirm) {
            std::vector<char> mask(W);
            for (int c = 0; c < W; ++c) mask[c] = (std::log(std::max(zp[c], 1e-300)) - mu) / sigma > k;
            if (raw) {  // the previous compared frame's mask near the ROI
                bool near = false;
                for (int c = 0; c < static_cast<int>(mask_.size()) && !near; ++c) {
                    const int dist = std::abs(c - center);
                    near = mask_[c] && std::min(dist, W - dist) <= m.confirmRadius;
                }
                detected = near;
            }
            mask_ = std::move(mask);
        }
        hold_ = raw ? m.holdoff : std::max(hold_ - 1, 0);
        if (!raw && hold_ == 0 && m.adaptRate > 0) evidence_.adapt(e, x, m.adaptRate, m.noiseFloor, m.window);
    }

private:
    // The null evidences: the difference errors' differences between
    // consecutive reference frames, or each reference signature's error
    // against the others (leave one out); smoothed as the score.
    bool calibrate(const MotionParams& m) {
        const int K = static_cast<int>(signatures_.size());
        if (K < 3) return false;
        std::vector<cv::Mat> nulls;
        const bool difference =
            m.error == MotionError::SignatureDifference || m.error == MotionError::SymmetryDifference;
        if (difference) {
            nulls = differences_;
        } else {
            for (int j = 0; j < K; ++j) {
                ReferenceSignature others;
                for (int i = 0; i < K; ++i)
                    if (i != j) others.add(signatures_[i]);
                cv::Mat e;
                if (m.error == MotionError::ZScore)
                    zscoreError(others.mean(), others.variance(), signatures_[j], m.varianceFloor, e);
                else
                    signatureError(others.mean(), signatures_[j], e);
                nulls.push_back(e);
            }
        }
        if (nulls.size() < 2) return false;
        for (cv::Mat& e : nulls) {
            cv::Mat smoothed;
            smoothError(e, smoothed, m.smoothing, "smoothing");
            e = smoothed;
        }
        evidence_ = Evidence();
        evidence_.calibrate(nulls, m.noiseFloor, m.window);
        mask_.clear();
        hold_ = 0;
        calibratedOn_ = signatures_.size() + differences_.size();
        return true;
    }

    std::vector<cv::Mat> signatures_, differences_;  // the reference's, since the last reset
    size_t calibratedOn_ = 0;                        // 0: not calibrated; else the counts it was calibrated on
    Evidence evidence_;
    std::vector<char> mask_;  // the previous compared frame's confirmation mask (empty: none)
    int hold_ = 0;
};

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
            noteReference(r.signature, S);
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
        // the decision on a copy of its state, kept once nothing can fail
        MotionDecision decision = decision_;
        decision.decide(m, r.score, r.roi.center, r.detected, r.level);
        if (m.tracker) {  // before any change of state: a failed update leaves the detector as it was
            std::vector<BearingMeasurement> measurements;
            measurements.reserve(r.rois.size());
            if (r.detected.value_or(true))  // deciding: a detected frame's rois only
                for (const MotionRoi& roi : r.rois) measurements.push_back({roi.bearing, roi.error});
            r.tracks = tracker_->update(measurements, 1.0 / m.frameRate);
        }
        if (m.update == ReferenceUpdate::Running) reference_.blend(r.signature, m.updateRate);
        decision_ = std::move(decision);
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
        noteReference(s, S);
        remember(s, S);
    }
    void addReferenceSignature(cv::InputArray signature) override {
        reference_.add(signature);
        const cv::Mat s = signature.getMat().clone();
        noteReference(s, cv::Mat());
        previousSignature_ = s;  // the previous symmetry image stays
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
        decision_.reset();
    }
    // A signature just added to the reference (and its frame's symmetry
    // image S, empty for a signature alone): the decision's calibration data,
    // with the difference errors' change from the previous frame.
    void noteReference(const cv::Mat& signature, const cv::Mat& S) {
        cv::Mat difference;
        const MotionError error = params_.motion.error;
        if (error == MotionError::SignatureDifference && !previousSignature_.empty())
            signatureError(previousSignature_, signature, difference);
        else if (error == MotionError::SymmetryDifference && !previousSymmetry_.empty() && !S.empty())
            symmetryDifference(previousSymmetry_, S, difference);
        decision_.addReference(signature, difference);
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
    MotionDecision decision_;
};

}  // namespace detail

inline cv::Ptr<MotionDetector> MotionDetector::create(const MotionDetectorParams& params,
                                                     const cv::Ptr<FrontEnd>& frontEnd) {
    return cv::makePtr<detail::MotionDetectorImpl>(params, frontEnd);
}

}  // namespace dpsym

#endif
