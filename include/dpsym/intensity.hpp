// Motion as a decision from one intensity evidence (docs/decision.md,
// "Single-evidence detectors"): the intensity methods a user would pick
// instead of symmetry (frame differencing of illumination-normalised
// panoramas, plain frame differencing, OpenCV's MOG2), each with the fused
// detector's calibrated decision.
//
//   dpsym::IntensityMotionParams p;              // kind lognorm
//   auto det = dpsym::IntensityMotionDetector::create(p);
//   for (...) {
//       dpsym::MotionResult r = det->apply(plainPanorama);
//       if (!r.isReference && *r.detected) std::cout << r.roi.bearing << " " << r.level << "\n";
//   }
//
// The evidence (per column, smoothed) is divided by its noise level from the
// reference frames and by the frame's median ratio; the frame is detected
// when it stands above a Student-t prediction bound of its null distribution
// (false_alarm_rate), confirmed by the previous frame; the noise level and
// null sample keep adapting on frames judged still.
#ifndef DPSYM_INTENSITY_HPP
#define DPSYM_INTENSITY_HPP

#include <utility>

#include <opencv2/core.hpp>

#include "decision.hpp"
#include "detail/names.hpp"
#include "params.hpp"
#include "pipeline.hpp"

namespace dpsym {

// The evidence of an IntensityMotionDetector. LogNorm: frame differencing of
// the illumination-normalised panorama; Diff: frame differencing of the
// panorama itself (grey levels); Mog2: OpenCV's MOG2 foreground.
enum class IntensityKind { LogNorm, Diff, Mog2 };

namespace detail {
inline constexpr std::pair<IntensityKind, const char*> kIntensityKindNames[] = {
    {IntensityKind::LogNorm, "lognorm"}, {IntensityKind::Diff, "diff"}, {IntensityKind::Mog2, "mog2"}};
}  // namespace detail

// Node "intensity_motion": the kind, the decision's fields (DecisionParams,
// the same keys and defaults as FusedMotionParams) and the kind's own.
struct IntensityMotionParams : DecisionParams {
    IntensityKind kind = IntensityKind::LogNorm;
    double blurSigma = 6.0;
    double logOffset = 4.0;
    int history = 500;
    double varThreshold = 16.0;
    double countOffset = 1.0;

    static constexpr const char* kTypeName = "IntensityMotionParams";
    static constexpr const char* kNodeName = "intensity_motion";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.kind, "kind", detail::kIntensityKindNames,
          "lognorm: colsum |L_t - L_{t-1}| of L = log(median5 + log_offset) - blur; diff: colsum |P_t - P_{t-1}|; "
          "mog2: the foreground count of OpenCV's MOG2 per column, plus count_offset");
        boundFields(s, v);
        gateFields(s, v);
        v(s.blurSigma, "blur_sigma", accept::between(kMinNormalizeSigma, kMaxNormalizeSigma),
          "lognorm: sigma of the blur subtracted from the log image (pixels; the range of normalize_sigma)");
        v(s.logOffset, "log_offset", accept::between(kMinLogEpsilon, kMaxLogEpsilon),
          "lognorm: L = log(median5(panorama) + log_offset), in the range of log_epsilon");
        v(s.history, "history", accept::atLeast(1), "mog2: the background model's history (frames)");
        v(s.varThreshold, "var_threshold", accept::above(0),
          "mog2: squared Mahalanobis distance above which a pixel is foreground");
        v(s.countOffset, "count_offset", accept::above(0),
          "mog2: added to every column's smoothed foreground count, so that a column without foreground keeps a "
          "finite ratio to its noise level");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// One intensity evidence and the calibrated decision of docs/decision.md,
// frame by frame; one object per stream, not thread-safe.
class IntensityMotionDetector : public cv::Algorithm {
public:
    static cv::Ptr<IntensityMotionDetector> create(const IntensityMotionParams& params = IntensityMotionParams());
    // `panorama`: single-channel CV_8U, every frame the first frame's size;
    // for lognorm the plain panorama (without equalisation), for diff and
    // mog2 the panorama the method should see. The first reference_frames
    // frames are the reference (isReference, no decision); every later frame
    // gives detected, level, the score z (error = score), roi and rois. The
    // result has no signature.
    virtual MotionResult apply(cv::InputArray panorama) = 0;
    // A new reference (and a new MOG2 model) from the next frames.
    virtual void reset() = 0;
    // Frames of the reference seen so far (up to reference_frames).
    virtual int getReferenceCount() const = 0;
    virtual IntensityMotionParams getParams() const = 0;
};

}  // namespace dpsym

#include "detail/intensity_impl.hpp"

#endif
