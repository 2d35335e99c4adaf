// Glue for the axes, hysteresis, signature, pipeline and motion bindings:
// numpy-backed outputs and the motion detector's state (the parameters go
// through py_params.hpp).
#ifndef DPSYM_PY_SIGNATURE_HPP
#define DPSYM_PY_SIGNATURE_HPP

#include <mutex>
#include <string>
#include <vector>

#include <dpsym/axes.hpp>
#include <dpsym/decision.hpp>
#include <dpsym/params.hpp>
#include <dpsym/hysteresis.hpp>
#include <dpsym/intensity.hpp>
#include <dpsym/pipeline.hpp>
#include <dpsym/signature.hpp>
#include <dpsym/tracking.hpp>

#include "py_errors.hpp"
#include "py_interrupt.hpp"
#include "py_view.hpp"

namespace dpsym_py {

inline dpsym::Border borderFromName(const std::string& name) {
    return dpsym::detail::enumFromName(dpsym::detail::kBorderNames, name, "border");
}

// ------------------------------------------------------------ stages

// Signatures, errors and scores are 1-D float64 arrays: Views of 1 x W CV_64FC1.

// A copy of a 1xW CV_64F row (empty for an empty matrix).
inline std::vector<double> toVector(const cv::Mat& row) {
    return row.empty() ? std::vector<double>() : std::vector<double>(row.ptr<double>(), row.ptr<double>() + row.cols);
}

inline void rowMaxima(const View& src, int radius, const std::string& border, View& dst) {
    cv::Mat N = dst.mat();
    dpsym::rowMaxima(src.mat(), N, radius, borderFromName(border));
    checkNotMoved(N, dst, "N");
}

// dst: uint8 when binary, else N's type.
inline void hysteresis(const View& src, double low, double high, const std::string& border, bool binary,
                       View& dst) {
    cv::Mat H = dst.mat();
    dpsym::hysteresis(src.mat(), H, low, high, borderFromName(border), binary);
    checkNotMoved(H, dst, "H");
}

inline void signature(const View& src, View& out) {
    cv::Mat s = out.mat();
    dpsym::computeSignature(src.mat(), s);
    checkNotMoved(s, out, "signature");
}

inline void symmetrySignature(const View& src, double level, View& out) {
    cv::Mat s = out.mat();
    dpsym::symmetrySignature(src.mat(), s, level);
    checkNotMoved(s, out, "signature");
}

inline double estimateNoise(const View& src) { return dpsym::estimateNoise(src.mat()); }

inline void signatureError(const View& ref, const View& sig, View& out) {
    cv::Mat e = out.mat();
    dpsym::signatureError(ref.mat(), sig.mat(), e);
    checkNotMoved(e, out, "error");
}

inline void smoothError(const View& e, int radius, View& out) {
    cv::Mat s = out.mat();
    dpsym::smoothError(e.mat(), s, radius);
    checkNotMoved(s, out, "smoothed");
}

inline dpsym::MotionRoi motionRoi(const View& e, int width, int smoothing, View& score) {
    cv::Mat s = score.mat();
    const dpsym::MotionRoi roi = dpsym::motionRoi(e.mat(), width, smoothing, s);
    checkNotMoved(s, score, "score");
    return roi;
}

inline std::vector<dpsym::MotionRoi> motionRois(const View& score, int width, int k, int separation) {
    return dpsym::motionRois(score.mat(), width, k, separation);
}

inline void columnBearings(const double* u, long long n, int width, double* out) {
    for (long long i = 0; i < n; ++i) out[i] = dpsym::columnBearing(u[i], width);
}

// ------------------------------------------------------------ reference

// The Python ReferenceSignature calls these with the GIL held (they take
// O(W)): the GIL serialises them.
inline void referenceAdd(dpsym::ReferenceSignature& r, const View& s) { r.add(s.mat()); }
inline void referenceBlend(dpsym::ReferenceSignature& r, const View& s, double rate) { r.blend(s.mat(), rate); }
// A copy of the mean (empty while the reference is empty).
inline std::vector<double> referenceMean(const dpsym::ReferenceSignature& r) {
    return r.empty() ? std::vector<double>() : toVector(r.mean());
}

// A copy of the per-column variance (empty while the reference is empty).
inline std::vector<double> referenceVariance(const dpsym::ReferenceSignature& r) {
    return r.empty() ? std::vector<double>() : toVector(r.variance());
}

// ------------------------------------------------------------ parameter files

// The one file of a pipeline and its motion detector (nodes symmetry, axes,
// hysteresis, motion, tracker).
inline void saveDetectorParams(const std::string& path, const dpsym::MotionDetectorParams& p) {
    dpsym::saveParams(path, p);
}

// The detector's parameters of a file, validated; absent nodes and keys keep
// their defaults (MotionDetector.load takes the tracker node from here).
inline dpsym::MotionDetectorParams loadDetectorParams(const std::string& path) {
    dpsym::MotionDetectorParams p;
    dpsym::loadParams(path, p);
    return p;
}

// ------------------------------------------------------------ pipeline

// m (v's mat()) as an output argument, or noArray() when v is not wanted.
inline cv::_OutputArray outputOrNone(cv::Mat& m, const View& v) {
    return v.data ? cv::_OutputArray(m) : cv::_OutputArray(cv::noArray());
}

// The pipeline on a panorama, outputs into preallocated numpy arrays (S, N,
// H are Views without data when not wanted; H is uint8 when binary, else uint16).
// Ctrl-C stops it, as it stops every call below that runs DPS (py_interrupt.hpp).
inline void pipelineCompute(const dpsym::PipelineParams& p, const View& src, View& sig, View& S, View& N,
                            View& H, dpsym::PipelineStats& stats) {
    const cv::Mat pano = src.mat();
    dpsym::detail::checkImage(pano, "panorama");
    cv::Mat s = sig.mat(), sm = S.mat(), nm = N.mat(), hm = H.mat();
    interruptible(dpsCellBound(p.symmetry, pano.rows, pano.cols), [&] {
        dpsym::panoramaSignature(pano, s, p, outputOrNone(sm, S), outputOrNone(nm, N), outputOrNone(hm, H),
                                 &stats);
    });
    checkNotMoved(s, sig, "signature");
    checkNotMoved(sm, S, "symmetry");
    checkNotMoved(nm, N, "axes");
    checkNotMoved(hm, H, "hysteresis");
}

// ------------------------------------------------------------ motion detector

// A detector's 1 x W CV_64F result row copied into its preallocated output.
inline void copyRow(const cv::Mat& m, View& out) {
    if (m.type() != CV_64FC1 || m.rows != 1 || m.cols != out.cols)
        CV_Error_(cv::Error::StsInternal, ("unexpected result of %dx%d, expected 1x%d", m.rows, m.cols, out.cols));
    std::copy(m.ptr<double>(), m.ptr<double>() + out.cols, static_cast<double*>(out.data));
}

// The C++ detector behind a Python MotionDetector; a mutex serialises calls
// from Python threads (they run without the GIL). Until create() (the
// Python __init__) every call fails.
class MotionHandle {
public:
    void create(const dpsym::MotionDetectorParams& p) {
        std::lock_guard<std::mutex> lock(m_);
        det_ = dpsym::MotionDetector::create(p);
        symmetry_ = p.pipeline.symmetry;  // for dpsCellBound, without copying every parameter each frame
    }

    // The frame is a panorama (any front end ran in Python). sig, err, score
    // hold the frame's width of doubles; err, score, roi, rois, tracks,
    // detected (-1: no decision, 0, 1) and level are left untouched for a
    // reference frame.
    void apply(const View& src, View& sig, View& err, View& score, dpsym::MotionRoi& roi,
               std::vector<dpsym::MotionRoi>& rois, std::vector<dpsym::BearingTrack>& tracks, bool& isReference,
               int& detected, double& level, dpsym::PipelineStats& stats) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat f = frame(src);
        dpsym::MotionResult r;
        interruptible(cells(f), [&] { r = detector().apply(f); });
        copyRow(r.signature, sig);
        isReference = r.isReference;
        stats.noise = r.noise;
        stats.threshold = r.threshold;
        if (!r.isReference) {
            copyRow(r.error, err);
            copyRow(r.score, score);
            roi = r.roi;
            rois = r.rois;
            tracks = r.tracks;
            detected = r.detected ? int(*r.detected) : -1;
            level = r.level;
        }
    }

    void addReference(const View& src) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat f = frame(src);
        interruptible(cells(f), [&] { detector().addReference(f); });
    }
    void addReferenceSignature(const View& s) {
        std::lock_guard<std::mutex> lock(m_);
        detector().addReferenceSignature(s.mat());
    }
    void resetReference() {
        std::lock_guard<std::mutex> lock(m_);
        detector().resetReference();
    }
    int referenceCount() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getReferenceCount();
    }
    // A copy of the reference signature (empty while there is none).
    std::vector<double> reference() {
        std::lock_guard<std::mutex> lock(m_);
        return toVector(detector().getReference());
    }
    dpsym::MotionDetectorParams params() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getParams();
    }

private:
    dpsym::MotionDetector& detector() const { return initialised(det_, "dpsym.MotionDetector"); }

    // The frame as a Mat, checked (before the detector is looked up).
    static cv::Mat frame(const View& src) {
        const cv::Mat f = src.mat();
        dpsym::detail::checkImage(f, "frame");
        return f;
    }
    // dpsCellBound of DPS on frame f (the detector's parameters are fixed at create())
    double cells(const cv::Mat& f) const { return dpsCellBound(symmetry_, f.rows, f.cols); }

    std::mutex m_;
    cv::Ptr<dpsym::MotionDetector> det_;
    dpsym::SymmetryParams symmetry_;
};

// ------------------------------------------------------------ fused detector

// What the deciding detectors' handles share: the detector, its mutex
// (calls are serialised, as for MotionHandle), reset and the reference count.
template <class Detector>
class DecisionHandle {
public:
    void reset() {
        std::lock_guard<std::mutex> lock(m_);
        detector().reset();
    }
    int referenceCount() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getReferenceCount();
    }

protected:
    explicit DecisionHandle(const char* name) : name_(name) {}
    Detector& detector() const { return initialised(det_, name_); }
    // A compared frame's decision into the outputs: score (the frame's width
    // of doubles), roi, rois, detected and level.
    static void copyDecision(const dpsym::MotionResult& r, View& score, dpsym::MotionRoi& roi,
                             std::vector<dpsym::MotionRoi>& rois, bool& detected, double& level) {
        copyRow(r.score, score);
        roi = r.roi;
        rois = r.rois;
        detected = r.detected.value_or(false);
        level = r.level;
    }

    std::mutex m_;
    cv::Ptr<Detector> det_;

private:
    const char* name_;
};

// The C++ detector behind a Python FusedMotionDetector (docs/decision.md).
class FusedHandle : public DecisionHandle<dpsym::FusedMotionDetector> {
public:
    FusedHandle() : DecisionHandle("dpsym.FusedMotionDetector") {}
    void create(const dpsym::PipelineParams& pipeline, const dpsym::FusedMotionParams& fused) {
        std::lock_guard<std::mutex> lock(m_);
        det_ = dpsym::FusedMotionDetector::create(pipeline, fused);
        symmetry_ = pipeline.symmetry;
    }

    // pano and plain (empty: pano) are panoramas; sig and score hold the
    // frame's width of doubles; score, roi, rois, detected and level are left
    // untouched for a reference frame.
    void apply(const View& pano, const View& plain, View& sig, View& score, dpsym::MotionRoi& roi,
               std::vector<dpsym::MotionRoi>& rois, bool& isReference, bool& detected, double& level,
               dpsym::PipelineStats& stats) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat p = pano.mat();
        dpsym::detail::checkImage(p, "panorama");
        const cv::Mat q = plain.data ? plain.mat() : cv::Mat();
        dpsym::MotionResult r;
        interruptible(dpsCellBound(symmetry_, p.rows, p.cols), [&] { r = detector().apply(p, q); });
        copyRow(r.signature, sig);
        isReference = r.isReference;
        stats.noise = r.noise;
        stats.threshold = r.threshold;
        if (!r.isReference) copyDecision(r, score, roi, rois, detected, level);
    }
    dpsym::PipelineParams pipelineParams() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getPipelineParams();
    }
    dpsym::FusedMotionParams fusedParams() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getFusedParams();
    }

private:
    dpsym::SymmetryParams symmetry_;
};

// The C++ detector behind a Python IntensityMotionDetector (docs/decision.md,
// "Single-evidence detectors").
class IntensityHandle : public DecisionHandle<dpsym::IntensityMotionDetector> {
public:
    IntensityHandle() : DecisionHandle("dpsym.IntensityMotionDetector") {}
    void create(const dpsym::IntensityMotionParams& params) {
        std::lock_guard<std::mutex> lock(m_);
        det_ = dpsym::IntensityMotionDetector::create(params);
    }
    // pano: a panorama; score holds its width of doubles; score, roi, rois,
    // detected and level are left untouched for a reference frame.
    void apply(const View& pano, View& score, dpsym::MotionRoi& roi, std::vector<dpsym::MotionRoi>& rois,
               bool& isReference, bool& detected, double& level) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat p = pano.mat();
        dpsym::detail::checkImage(p, "panorama");
        const dpsym::MotionResult r = detector().apply(p);
        isReference = r.isReference;
        if (!r.isReference) copyDecision(r, score, roi, rois, detected, level);
    }
    dpsym::IntensityMotionParams params() {
        std::lock_guard<std::mutex> lock(m_);
        return detector().getParams();
    }
};

}  // namespace dpsym_py

#endif
