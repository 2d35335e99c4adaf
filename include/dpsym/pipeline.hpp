// The signature pipeline (DPS -> axes -> hysteresis -> signature) and the
// motion detector built on it (the paper's sections IV and V).
//
//   dpsym::PipelineParams p;                       // DPS, axes and hysteresis; border wrap
//   auto pipeline = dpsym::SignaturePipeline::create(p);
//   cv::Mat s, S, N, H;
//   pipeline->compute(panorama, s, S, N, H);       // signature and the intermediates
//
//   auto detector = dpsym::MotionDetector::create();  // first frame = reference
//   for (const cv::Mat& frame : frames) {
//       dpsym::MotionResult r = detector->apply(frame);
//       if (!r.isReference) std::cout << r.roi.center << " " << r.roi.bearing << "\n";
//   }
//
// With a reference of at least 3 frames (MotionParams::referenceFrames >= 3)
// the detector also decides: MotionResult::detected and level
// (docs/decision.md, "The symmetry detector's decision").
//
// With MotionParams::tracker on, every compared frame also feeds its ROIs to a
// BearingTracker (tracking.hpp; dt = 1 / frame_rate; when the detector
// decides, a frame not detected gives it no measurement) and
// MotionResult::tracks holds the tracks after the frame.
//
// Options (docs/signatures.md, "Soft signatures and a noise-relative
// threshold"): p.signature.kind = SignatureKind::Symmetry gives the column
// sums of S instead of the axes signature; p.noiseThreshold.factor = k > 0
// thresholds DPS at max(k * estimateNoise(panorama), minimum).
//
// Parameter file: one node per stage, "symmetry", "axes", "hysteresis",
// "signature", "noise_threshold" and, for the motion detector, "motion" and
// "tracker"; the same file in C++ and Python.
#ifndef DPSYM_PIPELINE_HPP
#define DPSYM_PIPELINE_HPP

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "axes.hpp"
#include "detail/errors.hpp"
#include "detail/names.hpp"
#include "frontend.hpp"
#include "hysteresis.hpp"
#include "preprocess.hpp"
#include "signature.hpp"
#include "symmetry.hpp"
#include "tracking.hpp"

namespace dpsym {

// Which signature the pipeline gives (docs/signatures.md, "Soft signatures").
// Axes: the paper's column sums of the hysteresis output H. Symmetry: the
// column sums of the dense symmetry image S. SymmetryAbove: the column sums
// of max(S - level, 0).
enum class SignatureKind { Axes, Symmetry, SymmetryAbove };

namespace detail {
inline constexpr std::pair<SignatureKind, const char*> kSignatureKindNames[] = {
    {SignatureKind::Axes, "axes"}, {SignatureKind::Symmetry, "symmetry"}, {SignatureKind::SymmetryAbove, "symmetry_above"}};
}  // namespace detail

// The signature of the pipeline (node "signature"); the default is the paper's.
struct SignatureParams {
    SignatureKind kind = SignatureKind::Axes;
    double level = 0.0;

    static constexpr const char* kTypeName = "SignatureParams";
    static constexpr const char* kNodeName = "signature";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.kind, "kind", detail::kSignatureKindNames,
          "axes: column sums of H (the paper); symmetry: column sums of S; symmetry_above: column sums of "
          "max(S - level, 0)");
        v(s.level, "level", accept::finite(), "symmetry_above: the level subtracted from S (in S's units)");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// A DPS threshold relative to the frame's noise (node "noise_threshold"):
// with factor k > 0 every panorama is thresholded at
// T = max(k * estimateNoise(panorama), minimum) instead of symmetry.threshold;
// k = 0 (the default) keeps symmetry.threshold.
struct NoiseThresholdParams {
    double factor = 0.0;
    double minimum = 1.0;

    static constexpr const char* kTypeName = "NoiseThresholdParams";
    static constexpr const char* kNodeName = "noise_threshold";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.factor, "factor", accept::atLeast(0),
          "k: DPS threshold T = max(k * sigma, minimum), sigma the panorama's noise estimate; 0: symmetry.threshold");
        v(s.minimum, "minimum", accept::above(0), "the least T under factor > 0 (a noiseless or flat panorama)");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The parameters of every stage from a panorama to its signature. The DPS
// border defaults to wrap here (a 360-degree panorama), and the axes and
// hysteresis stages follow it unless their border is set explicitly.
struct PipelineParams {
    SymmetryParams symmetry;
    AxesParams axes;
    HysteresisParams hysteresis;
    SignatureParams signature;
    NoiseThresholdParams noiseThreshold;

    PipelineParams() { symmetry.border = Border::Wrap; }

    static constexpr const char* kTypeName = "PipelineParams";
    static constexpr const char* kNodeName = nullptr;  // its fields are nodes at the root

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.symmetry, "symmetry", "DPS (border wrap by default: a 360-degree panorama)");
        v(s.axes, "axes", "the axes: row maxima of S");
        v(s.hysteresis, "hysteresis", "the hysteresis threshold of the axes");
        v(s.signature, "signature", "which signature: the paper's axes (default) or a soft one of S");
        v(s.noiseThreshold, "noise_threshold", "a DPS threshold relative to the panorama's noise (default off)");
    }

    void validate() const {
        validateFields(*this);
        if (symmetry.orientation != Orientation::Vertical)
            DPSYM_FAIL(cv::Error::StsBadArg,
                       "orientation must be 'vertical' in a signature pipeline (the axes are maxima along "
                       "rows and the signature sums columns), got '%s'",
                       detail::enumName(detail::kOrientationNames, symmetry.orientation));
    }

    // The borders the axes and hysteresis stages use.
    Border axesBorder() const { return resolveBorder(axes.border, symmetry.border); }
    Border hysteresisBorder() const { return resolveBorder(hysteresis.border, symmetry.border); }

    // The nodes "symmetry", "axes", "hysteresis" of `root` (e.g. fs.root());
    // absent nodes and keys keep their values.
    void read(const cv::FileNode& root) { readFields(*this, root); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The DPS threshold the pipeline uses on `panorama`: symmetry.threshold, or
// under noise_threshold.factor > 0, max(factor * estimateNoise(panorama),
// minimum); `noise` (when given) receives the estimate, NaN when it is off.
inline double pipelineThreshold(cv::InputArray panorama, const PipelineParams& params, double* noise = nullptr) {
    double sigma = std::numeric_limits<double>::quiet_NaN(), T = params.symmetry.threshold;
    if (params.noiseThreshold.factor > 0) {
        sigma = estimateNoise(panorama);
        T = std::max(params.noiseThreshold.factor * sigma, params.noiseThreshold.minimum);
    }
    if (noise) *noise = sigma;
    return T;
}

// The axes signature needs a pixel of N >= hysteresis.high, and S = PL + PR
// is at most 2 n, n the largest DPS radius a panorama of W columns allows
// (min(max_radius, floor(W/2)) under wrap, min(max_radius, floor((W-1)/2))
// under clip, docs/DPS.md). Throws cv::Exception (StsOutOfRange) naming both
// parameters and the panorama's size when hysteresis.high > 2 n: the
// signature would be zero on every panorama of that size (docs/signatures.md,
// "Low-resolution panoramas").
inline void checkAxesReach(const PipelineParams& params, int cols, int rows) {
    if (cols <= 0 || rows <= 0) return;  // an empty panorama: computeSymmetry names it
    const SymmetryParams& sp = params.symmetry;
    const int n = std::max(detail::maxEffectiveRadius(sp, cols), 0);
    if (params.hysteresis.high > 2.0 * n)
        DPSYM_FAIL(cv::Error::StsOutOfRange,
                   "hysteresis.high %g exceeds 2 * %d = %d, the largest S of a %dx%d panorama (max_radius %d, border "
                   "%s: radius at most %d): the axes signature would be zero everywhere; give hysteresis.high <= %d "
                   "(and low <= high) or a larger max_radius",
                   params.hysteresis.high, n, 2 * n, cols, rows, sp.maxRadius,
                   sp.border == Border::Wrap ? "wrap" : "clip", n, 2 * n);
}

// What the pipeline reports beside its images: the panorama's noise estimate
// (NaN unless noise_threshold.factor > 0) and the DPS threshold used.
struct PipelineStats {
    double noise = std::numeric_limits<double>::quiet_NaN();
    double threshold = 0.0;
};

namespace detail {
// The images the pipeline makes on its way. A SignaturePipeline keeps them
// between frames, so a frame of the last one's size is written into the
// same memory: about 1.8 MB a 720x180 panorama, which new every frame cost
// page faults whenever the allocator had handed it back to the system
// (dpsym-track at 640x480: 10-20 % of a frame).
struct PipelineWork {
    cv::Mat S, N, H, PL, PR, cost;
};

inline void panoramaSignatureWith(const cv::Mat& pano, cv::OutputArray signature, const PipelineParams& params,
                                  PipelineWork& work, cv::OutputArray symmetry, cv::OutputArray axes,
                                  cv::OutputArray hysteresisImage, PipelineStats* stats) {
    params.validate();
    PipelineStats st;
    st.threshold = pipelineThreshold(pano, params, &st.noise);
    cv::Mat &S = work.S, &N = work.N, &H = work.H;
    SymmetryParams sp = params.symmetry;
    if (params.noiseThreshold.factor > 0) sp.threshold = st.threshold;
    // the kernel writes PL, PR and the cost into the kept images (the orientation is vertical: validate)
    computeSymmetry(pano, S, sp, work.PL, work.PR, work.cost);
    if (params.signature.kind == SignatureKind::Axes) checkAxesReach(params, pano.cols, pano.rows);  // pano checked
    const bool axesSignature = params.signature.kind == SignatureKind::Axes;
    if (axesSignature || axes.needed() || hysteresisImage.needed()) {
        rowMaxima(S, N, params.axes.radius, params.axesBorder());
        hysteresis(N, H, params.hysteresis.low, params.hysteresis.high, params.hysteresisBorder(),
                   params.hysteresis.binary);
    }
    switch (params.signature.kind) {
        case SignatureKind::Axes: computeSignature(H, signature); break;
        case SignatureKind::Symmetry: symmetrySignature(S, signature, 0.0); break;
        case SignatureKind::SymmetryAbove: symmetrySignature(S, signature, params.signature.level); break;
    }
    if (symmetry.needed()) S.copyTo(symmetry);
    if (axes.needed()) N.copyTo(axes);
    if (hysteresisImage.needed()) H.copyTo(hysteresisImage);
    if (stats) *stats = st;
}
}  // namespace detail

// One-shot: the signature of a panorama, and optionally the symmetry image S
// (CV_16U), the axes image N (CV_16U) and the hysteresis output H (CV_16U, or
// CV_8U 255 when binary). The panorama is what computeSymmetry accepts
// (normally CV_8UC1 or CV_8UC3). The signature is params.signature's kind; N
// and H are computed for the soft kinds only when asked for. `stats` (when
// given) receives the noise estimate and the threshold used.
inline void panoramaSignature(cv::InputArray panorama, cv::OutputArray signature, const PipelineParams& params,
                              cv::OutputArray symmetry = cv::noArray(), cv::OutputArray axes = cv::noArray(),
                              cv::OutputArray hysteresisImage = cv::noArray(), PipelineStats* stats = nullptr) {
    detail::PipelineWork work;
    detail::panoramaSignatureWith(panorama.getMat(), signature, params, work, symmetry, axes, hysteresisImage,
                                  stats);
}

// The pipeline as a cv::Algorithm, configured once. With a front end, frames
// are raw camera images turned into panoramas by frontEnd->apply() first;
// without one, frames are panoramas. Not thread-safe: one object per thread
// (it keeps the images of the last frame and writes the next one into them).
// Stateless between frames: each compute() takes a frame of any size and
// type on its own (a MotionDetector, which compares frames, keeps to one).
class SignaturePipeline : public cv::Algorithm {
public:
    using Params = PipelineParams;

    static cv::Ptr<SignaturePipeline> create(const PipelineParams& params = PipelineParams(),
                                             const cv::Ptr<FrontEnd>& frontEnd = cv::Ptr<FrontEnd>());

    // The signature of `frame` (1xW CV_64F); the intermediates when requested.
    virtual void compute(cv::InputArray frame, cv::OutputArray signature,
                         cv::OutputArray symmetry = cv::noArray(), cv::OutputArray axes = cv::noArray(),
                         cv::OutputArray hysteresis = cv::noArray(), cv::OutputArray panorama = cv::noArray()) = 0;

    virtual PipelineParams getParams() const = 0;
    virtual void setParams(const PipelineParams& params) = 0;
    // The noise estimate and DPS threshold of the last compute() (defaults before one).
    virtual PipelineStats getLastStats() const = 0;
    virtual cv::Ptr<FrontEnd> getFrontEnd() const = 0;
    virtual void setFrontEnd(const cv::Ptr<FrontEnd>& frontEnd) = 0;
};

// ------------------------------------------------------------------ motion

// Fixed: the reference stays the mean of the reference frames (the paper).
// Running: after each compared frame, reference <- (1 - rate) * reference + rate * signature.
enum class ReferenceUpdate { Fixed, Running };

// The error vector a compared frame gives (docs/signatures.md, "Error options").
// Paper: (reference - s)^2. ZScore: (reference - s)^2 / max(variance, variance_floor),
// the reference's per-column variance. SignatureDifference: (s - s_prev)^2, the
// previous frame's signature. SymmetryDifference: sum over rows of |S - S_prev|,
// the previous frame's dense symmetry image.
enum class MotionError { Paper, ZScore, SignatureDifference, SymmetryDifference };

namespace detail {
inline constexpr std::pair<ReferenceUpdate, const char*> kReferenceUpdateNames[] = {
    {ReferenceUpdate::Fixed, "fixed"}, {ReferenceUpdate::Running, "running"}};
inline constexpr std::pair<MotionError, const char*> kMotionErrorNames[] = {
    {MotionError::Paper, "paper"},
    {MotionError::ZScore, "zscore"},
    {MotionError::SignatureDifference, "signature_difference"},
    {MotionError::SymmetryDifference, "symmetry_difference"}};
}  // namespace detail

struct MotionParams {
    int referenceFrames = 1;
    ReferenceUpdate update = ReferenceUpdate::Fixed;
    double updateRate = 0.05;
    int smoothing = 0;
    int roiWidth = 32;
    MotionError error = MotionError::Paper;
    double varianceFloor = 1.0;
    int peaks = 1;
    int peakSeparation = 0;  // 0: roiWidth
    bool tracker = false;    // feed the ROIs to a BearingTracker (MotionResult::tracks)
    double frameRate = 15.0;  // frames per second: the tracker's dt = 1 / frameRate
    // The decision (docs/decision.md, "The symmetry detector's decision"):
    // made once the reference holds at least 3 signatures; the names and
    // defaults of FusedMotionParams.
    double falseAlarmRate = 0.01;
    double sigmaFloor = 0.3;
    double noiseFloor = 0.25;
    int window = 60;
    double adaptRate = 0.05;
    int holdoff = 5;
    bool confirm = true;
    int confirmRadius = 64;

    static constexpr const char* kTypeName = "MotionParams";
    static constexpr const char* kNodeName = "motion";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.referenceFrames, "reference_frames", accept::atLeast(0),
          "n: the first n frames form the reference; 0: only frames given to add_reference");
        v(s.update, "update", detail::kReferenceUpdateNames,
          "fixed: the mean of the reference frames (the paper); running: ref = (1-rate) ref + rate s");
        v(s.updateRate, "update_rate", accept::aboveUpTo(0, 1), "weight of the newest signature under running");
        v(s.smoothing, "smoothing", accept::atLeast(0),
          "the ROI is the argmax of the error's circular mean over 2*smoothing+1 columns; 0: the raw error");
        v(s.roiWidth, "roi_width", accept::atLeast(1), "ROI width in columns (at most the panorama width)");
        v(s.error, "error", detail::kMotionErrorNames,
          "paper: (ref - s)^2; zscore: (ref - s)^2 / max(variance, variance_floor); signature_difference: "
          "(s - s_prev)^2; symmetry_difference: column sums of |S - S_prev|");
        v(s.varianceFloor, "variance_floor", accept::aboveUpTo(0, kMaxVarianceFloor),
          "zscore: the smallest variance divided by (1: one signature unit squared)");
        v(s.peaks, "peaks", accept::atLeast(1), "how many ROIs: the strongest separated peaks of the score");
        v(s.peakSeparation, "peak_separation", accept::atLeast(0),
          "least circular distance in columns between ROI centres; 0: roi_width (ROIs do not overlap)");
        v(s.tracker, "tracker",
          "feed the ROIs to a BearingTracker each compared frame (MotionResult.tracks; its parameters are the "
          "node 'tracker')");
        v(s.frameRate, "frame_rate", accept::above(0),
          "frames per second of the sequence: the tracker's dt = 1 / frame_rate seconds (at most its 1e6)");
        v(s.falseAlarmRate, "false_alarm_rate", accept::aboveUpTo(0, 0.5),
          "decision (reference of >= 3 signatures): the one-sided tail of the Student-t prediction bound the "
          "evidence must exceed");
        v(s.sigmaFloor, "sigma_floor", accept::aboveUpTo(0, kMaxSigmaFloor), "decision: the least spread (log units) of the null sample");
        v(s.noiseFloor, "noise_floor", accept::between(0, 1),
          "decision: a column's noise level is at least noise_floor times the median over the columns");
        v(s.window, "window", accept::atLeast(2), "decision: null values kept (the newest)");
        v(s.adaptRate, "adapt_rate", accept::between(0, 1),
          "decision: noise level update on still frames: n = (1 - rate) n + rate e; 0: no adaptation");
        v(s.holdoff, "holdoff", accept::atLeast(0),
          "decision: frames after a raw detection before the noise level and null sample adapt again");
        v(s.confirm, "confirm",
          "decision: detected only when the previous compared frame had evidence above the threshold within "
          "confirm_radius columns of the ROI");
        v(s.confirmRadius, "confirm_radius", accept::atLeast(0), "decision: columns (circular) for confirm");
    }
    void validate() const {
        validateFields(*this);
        if (!(1.0 / frameRate <= kMaxTrackerDt))  // the tracker's dt (a subnormal rate: dt would overflow)
            DPSYM_FAIL(cv::Error::StsOutOfRange,
                       "frame_rate must be at least %g (the tracker's dt = 1 / frame_rate is at most %g s), got %g",
                       1.0 / kMaxTrackerDt, kMaxTrackerDt, frameRate);
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The pipeline's parameters plus the nodes "motion" and "tracker" (the
// bearing tracker's parameters, used when motion.tracker is on).
struct MotionDetectorParams {
    PipelineParams pipeline;
    MotionParams motion;
    TrackerParams tracker;

    static constexpr const char* kTypeName = "MotionDetectorParams";
    static constexpr const char* kNodeName = nullptr;  // the pipeline's nodes, "motion" and "tracker", at the root

    void validate() const {
        pipeline.validate();
        motion.validate();
        tracker.validate();
    }
    // Absent nodes and keys keep their values.
    void read(const cv::FileNode& root) {
        pipeline.read(root);
        if (!root["motion"].empty()) detail::readNode(root["motion"], motion, "motion");
        if (!root["tracker"].empty()) detail::readNode(root["tracker"], tracker, "tracker");
    }
    // The keys of its file's root (the pipeline's nodes, motion, tracker).
    static std::vector<std::string> rootKeys() {
        std::vector<std::string> keys = tableKeys(PipelineParams());
        keys.push_back("motion");
        keys.push_back("tracker");
        return keys;
    }
    void write(cv::FileStorage& fs) const {
        pipeline.write(fs);
        detail::writeNode(fs, "motion", motion);
        detail::writeNode(fs, "tracker", tracker);
    }
};

// What one frame gives.
struct MotionResult {
    bool isReference = false;  // the frame went into the reference: error, score and roi are empty
    cv::Mat signature;         // 1xW CV_64F
    cv::Mat error;             // the chosen error (MotionParams::error; paper: (reference_x - signature_x)^2), 1xW CV_64F
    cv::Mat score;             // what the ROI is the argmax of: error, or its circular mean (smoothing > 0)
    MotionRoi roi;             // the strongest peak of score (rois[0])
    std::vector<MotionRoi> rois;  // up to MotionParams::peaks ROIs, motionRois(score, ...); empty for a reference frame
    // MotionParams::tracker on: the tracker's live tracks (confirmed and
    // tentative, by id) after this frame's rois, as BearingTracker::update
    // returns them; empty when the tracker is off and for a reference frame.
    std::vector<BearingTrack> tracks;
    // The frame's noise estimate (NaN unless noise_threshold.factor > 0) and
    // the DPS threshold used on it (pipelineThreshold).
    double noise = std::numeric_limits<double>::quiet_NaN();
    double threshold = 0.0;
    // The decision (docs/decision.md): whether something moved, and how far
    // the evidence stands above the scene's noise, in noise units.
    // FusedMotionDetector: every compared frame (level: the smaller of its two
    // evidences' levels). MotionDetector: every compared frame once its
    // reference holds at least 3 signatures (the error's evidence; "The
    // symmetry detector's decision"); with fewer (the default reference_frames
    // is 1) it gives a score only. Empty / NaN for a reference frame and
    // without a decision.
    std::optional<bool> detected;
    double level = std::numeric_limits<double>::quiet_NaN();
};

// Feeds frames through a SignaturePipeline; the first referenceFrames frames
// (and any passed to addReference) form the reference, the mean of their
// signatures; every later frame yields its error vector and its ROI, and,
// once the reference holds at least 3 signatures, a decision (detected,
// level: docs/decision.md, "The symmetry detector's decision") calibrated on
// the reference signatures (leave one out) or, for the difference errors, on
// the differences between consecutive reference frames.
// Not thread-safe: one object per thread.
class MotionDetector : public cv::Algorithm {
public:
    using Params = MotionDetectorParams;

    static cv::Ptr<MotionDetector> create(const MotionDetectorParams& params = MotionDetectorParams(),
                                          const cv::Ptr<FrontEnd>& frontEnd = cv::Ptr<FrontEnd>());

    // While the reference holds fewer than referenceFrames signatures, the
    // frame's signature is added to it (isReference); otherwise it is compared
    // with the reference (an empty reference is an error) by the chosen error
    // (MotionParams::error; the difference options compare with the previous
    // frame instead), and under Running blended into it afterwards. With
    // MotionParams::tracker, the rois of a compared frame then update the
    // detector's BearingTracker (measurements {bearing, error}, dt = 1 /
    // frame_rate) and tracks holds its tracks; when the detector decides, only
    // a detected frame's rois (otherwise an update without measurements). The intermediates are the
    // pipeline's. One stream: the first frame (apply or addReference) after
    // creation, resetReference or setParams fixes the frame size and type;
    // a frame of another size or type is an error (StsUnmatchedSizes) naming
    // both, never a "motion" caused by the format alone.
    virtual MotionResult apply(cv::InputArray frame, cv::OutputArray symmetry = cv::noArray(),
                               cv::OutputArray axes = cv::noArray(), cv::OutputArray hysteresis = cv::noArray(),
                               cv::OutputArray panorama = cv::noArray()) = 0;

    // Adds a frame (through the pipeline) or a signature to the reference.
    virtual void addReference(cv::InputArray frame) = 0;
    virtual void addReferenceSignature(cv::InputArray signature) = 0;
    // A reference added after the decision was calibrated recalibrates it at
    // the next compared frame (from every reference signature since the
    // last reset; the adaptation starts again).
    // Empties the reference (and forgets the previous frame of the difference
    // options, the decision's calibration, and deletes the tracker's tracks):
    // the next referenceFrames frames form a new one.
    virtual void resetReference() = 0;
    // A copy of the reference signature (empty while there is none).
    virtual cv::Mat getReference() const = 0;
    virtual int getReferenceCount() const = 0;

    virtual MotionDetectorParams getParams() const = 0;
    // New parameters also empty the reference (its signatures came from the old
    // ones), forget the previous frame and the decision's calibration and delete the tracker's tracks (the
    // tracker takes the new TrackerParams).
    virtual void setParams(const MotionDetectorParams& params) = 0;
    // A new pipeline with the detector's pipeline parameters and front end (the
    // same front end object): a copy, so changing it leaves the detector as it
    // is; change the detector's parameters with setParams.
    virtual cv::Ptr<SignaturePipeline> getPipeline() const = 0;
};

}  // namespace dpsym

// The motion detector's implementation uses the decision's evidence
// (decision.hpp), which needs the declarations above: decision.hpp includes
// both implementations, decision_impl.hpp first.
#include "decision.hpp"

#endif
