// Motion as a decision (docs/decision.md): the fused detector, which says on
// every frame whether something moved, how far its evidence stands above
// the scene's own noise, and where.
//
//   auto det = dpsym::FusedMotionDetector::create();   // PipelineParams, FusedMotionParams
//   for (...) {
//       dpsym::MotionResult r = det->apply(panorama, plainPanorama);
//       if (!r.isReference && *r.detected) std::cout << r.roi.bearing << " " << r.level << "\n";
//   }
//
// Its evidences are the change over `lag` frames of the illumination-normalised
// panorama (log of the median-filtered plain panorama minus its blur) and of
// the dense symmetry image S; each is divided by its per-column noise level
// from the reference frames and by the frame's median ratio, and the frame is
// detected when both stand above a Student-t prediction bound of their null
// distribution (false_alarm_rate), confirmed by the compared frame `lag`
// frames earlier. The noise
// levels and null samples keep adapting on frames judged still.
#ifndef DPSYM_DECISION_HPP
#define DPSYM_DECISION_HPP

#include <cmath>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "params.hpp"
#include "pipeline.hpp"
#include "signature.hpp"

namespace dpsym {

// The calibrated decision's parameters (docs/decision.md), shared by the
// detectors that decide (FusedMotionParams, IntensityMotionParams in
// intensity.hpp): the same fields with the same keys and defaults in each
// detector's node. Not a parameter struct of its own: a detector's table
// lists boundFields, its own fields, then gateFields.
struct DecisionParams {
    int referenceFrames = 8;
    double falseAlarmRate = 0.01;
    double sigmaFloor = 0.3;
    double noiseFloor = 0.25;
    int window = 60;
    double adaptRate = 0.05;
    int holdoff = 5;
    bool confirm = true;
    int confirmRadius = 64;
    int smoothing = 4;
    int roiWidth = 32;
    int peaks = 1;
    int peakSeparation = 0;

    // reference_frames, false_alarm_rate, sigma_floor
    template <class Self, class Visit>
    static void boundFields(Self& s, Visit&& v) {
        v(s.referenceFrames, "reference_frames", accept::atLeast(3),
          "the first n frames (nobody moving) calibrate the noise levels and null samples; n - 1 differences");
        v(s.falseAlarmRate, "false_alarm_rate", accept::aboveUpTo(0, 0.5),
          "the one-sided tail of the Student-t prediction bound each evidence must exceed");
        v(s.sigmaFloor, "sigma_floor", accept::aboveUpTo(0, kMaxSigmaFloor),
          "the least spread (log units) of the intensity evidence's null sample");
    }
    // noise_floor .. peak_separation
    template <class Self, class Visit>
    static void gateFields(Self& s, Visit&& v) {
        v(s.noiseFloor, "noise_floor", accept::between(0, 1),
          "a column's noise level is at least noise_floor times the median over the columns");
        v(s.window, "window", accept::atLeast(2), "null values kept per evidence (the newest)");
        v(s.adaptRate, "adapt_rate", accept::between(0, 1),
          "noise level update on still frames: n = (1 - rate) n + rate e; 0: no adaptation");
        v(s.holdoff, "holdoff", accept::atLeast(0),
          "frames after a raw detection before the noise levels and null samples adapt again");
        v(s.confirm, "confirm",
          "detected only when an earlier compared frame (the previous one; the fused detector's lag rule: lag "
          "frames earlier) had intensity evidence above the threshold within confirm_radius columns of the ROI");
        v(s.confirmRadius, "confirm_radius", accept::atLeast(0), "columns (circular) for confirm");
        v(s.smoothing, "smoothing", accept::atLeast(0),
          "circular moving average of each evidence over 2*smoothing+1 columns");
        v(s.roiWidth, "roi_width", accept::atLeast(1), "ROI width in columns");
        v(s.peaks, "peaks", accept::atLeast(1), "how many ROIs (the strongest separated peaks of z_I)");
        v(s.peakSeparation, "peak_separation", accept::atLeast(0), "least distance between ROI centres; 0: roi_width");
    }
};

struct FusedMotionParams : DecisionParams {
    int lag = 3;
    double structureSigmaFloor = 0.05;
    double blurSigma = 6.0;
    double logOffset = 4.0;

    static constexpr const char* kTypeName = "FusedMotionParams";
    static constexpr const char* kNodeName = "fused";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        boundFields(s, v);
        v(s.lag, "lag", accept::atLeast(1),
          "a second rule beside the frame-to-frame one: each frame compared with the one lag frames earlier (or "
          "the stream's first) and confirmed by the compared frame lag frames earlier; a small or slow mover "
          "changes more over several frames; 1: the frame-to-frame rule alone");
        v(s.structureSigmaFloor, "structure_sigma_floor", accept::aboveUpTo(0, kMaxSigmaFloor),
          "the least spread (log units) of the structure (S difference) evidence's null sample");
        gateFields(s, v);
        v(s.blurSigma, "blur_sigma", accept::between(kMinNormalizeSigma, kMaxNormalizeSigma),
          "sigma of the blur subtracted from the log image (pixels; the range of normalize_sigma)");
        v(s.logOffset, "log_offset", accept::between(kMinLogEpsilon, kMaxLogEpsilon),
          "L = log(median5(plain) + log_offset), in the range of log_epsilon");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

namespace detail {
// The Student-t quantile t(p; df): the t with P(T <= t) = p, for 0 < p < 1 and
// df > 0 (docs/decision.md); accurate to about 1e-10.
inline double studentTQuantile(double p, double df);
}  // namespace detail

// The one-sided Student-t prediction bound of the next value of a sample of n
// (mean, standard deviation sd): a new value v exceeds it with probability
// `falseAlarmRate` when the sample and v are normal and independent.
// k = t(1 - falseAlarmRate; n - 1) * sqrt(1 + 1/n) in units of sd; n >= 2.
inline double predictionBound(int n, double falseAlarmRate) {
    if (n < 2) DPSYM_FAIL(cv::Error::StsOutOfRange, "a prediction bound needs at least 2 values, got %d", n);
    if (!(falseAlarmRate > 0 && falseAlarmRate < 1))
        DPSYM_FAIL(cv::Error::StsOutOfRange, "false_alarm_rate must be in (0, 1), got %g", falseAlarmRate);
    return detail::studentTQuantile(1.0 - falseAlarmRate, n - 1.0) * std::sqrt(1.0 + 1.0 / n);
}

// The intensity and structure evidences of docs/decision.md, frame by frame;
// one object per stream, not thread-safe. apply() makes the intensity image
// on a thread of its own while the calling thread runs the pipeline, when
// OpenCV has more than one thread (with cv::setNumThreads(1) one after the
// other); the results are the same either way.
class FusedMotionDetector : public cv::Algorithm {
public:
    static cv::Ptr<FusedMotionDetector> create(const PipelineParams& pipeline = PipelineParams(),
                                               const FusedMotionParams& fused = FusedMotionParams());
    // `panorama`: the equalised grey panorama (single-channel CV_8U), what
    // DPS sees; `plain`: the same geometry without equalisation (default:
    // panorama). The first reference_frames frames are the reference
    // (isReference, no decision); every later frame gives detected, level,
    // the score z_I (error = score), roi and rois.
    virtual MotionResult apply(cv::InputArray panorama, cv::InputArray plain = cv::noArray()) = 0;
    // A new reference from the next frames (a new scene or camera pose).
    virtual void reset() = 0;
    // Frames of the reference seen so far (up to reference_frames).
    virtual int getReferenceCount() const = 0;
    virtual PipelineParams getPipelineParams() const = 0;
    virtual FusedMotionParams getFusedParams() const = 0;
};

}  // namespace dpsym

#include "detail/decision_impl.hpp"
#include "detail/pipeline_impl.hpp"  // MotionDetector decides with detail::Evidence

#endif
