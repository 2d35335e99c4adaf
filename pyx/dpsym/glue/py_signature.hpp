// Glue for the axes, hysteresis, signature, pipeline and motion bindings:
// numpy-backed outputs and the motion detector's state (the parameters go
// through py_params.hpp).
#ifndef DPSYM_PY_SIGNATURE_HPP
#define DPSYM_PY_SIGNATURE_HPP

#include <mutex>
#include <string>
#include <vector>

#include <dpsym/axes.hpp>
#include <dpsym/params.hpp>
#include <dpsym/hysteresis.hpp>
#include <dpsym/pipeline.hpp>
#include <dpsym/signature.hpp>

#include "py_errors.hpp"

namespace dpsym_py {

inline dpsym::Border borderFromName(const std::string& name) {
    return dpsym::detail::enumFromName(dpsym::detail::kBorderNames, name, "border");
}

// ------------------------------------------------------------ stages

inline cv::Mat rowVector(const double* data, int n) { return wrap(data, 1, n, CV_64FC1); }
// A copy of a 1xW CV_64F row (empty for an empty matrix).
inline std::vector<double> toVector(const cv::Mat& row) {
    return row.empty() ? std::vector<double>() : std::vector<double>(row.ptr<double>(), row.ptr<double>() + row.cols);
}

inline void rowMaxima(const void* src, int rows, int cols, int type, int radius, const std::string& border,
                      void* dst) {
    const cv::Mat S = wrap(src, rows, cols, type);
    cv::Mat N = wrap(dst, rows, cols, type);
    dpsym::rowMaxima(S, N, radius, borderFromName(border));
    checkNotMoved(N, dst, "N");
}

inline void hysteresis(const void* src, int rows, int cols, int type, double low, double high,
                       const std::string& border, bool binary, void* dst) {
    const cv::Mat N = wrap(src, rows, cols, type);
    cv::Mat H = wrap(dst, rows, cols, binary ? CV_8UC1 : type);
    dpsym::hysteresis(N, H, low, high, borderFromName(border), binary);
    checkNotMoved(H, dst, "H");
}

inline void signature(const void* src, int rows, int cols, int type, double* out) {
    cv::Mat s = rowVector(out, cols);
    dpsym::computeSignature(wrap(src, rows, cols, type), s);
    checkNotMoved(s, out, "signature");
}

inline void signatureError(const double* ref, int nref, const double* sig, int nsig, double* out) {
    cv::Mat e = rowVector(out, nsig);
    dpsym::signatureError(rowVector(ref, nref), rowVector(sig, nsig), e);
    checkNotMoved(e, out, "error");
}

inline void smoothError(const double* e, int n, int radius, double* out) {
    cv::Mat s = rowVector(out, n);
    dpsym::smoothError(rowVector(e, n), s, radius);
    checkNotMoved(s, out, "smoothed");
}

inline dpsym::MotionRoi motionRoi(const double* e, int n, int width, int smoothing, double* score) {
    cv::Mat s = rowVector(score, n);
    const dpsym::MotionRoi roi = dpsym::motionRoi(rowVector(e, n), width, smoothing, s);
    checkNotMoved(s, score, "score");
    return roi;
}

inline void columnBearings(const double* u, long long n, int width, double* out) {
    for (long long i = 0; i < n; ++i) out[i] = dpsym::columnBearing(u[i], width);
}

// ------------------------------------------------------------ reference

// The Python ReferenceSignature calls these with the GIL held (they take
// O(W)): the GIL serialises them.
inline void referenceAdd(dpsym::ReferenceSignature& r, const double* s, int n) { r.add(rowVector(s, n)); }
inline void referenceBlend(dpsym::ReferenceSignature& r, const double* s, int n, double rate) {
    r.blend(rowVector(s, n), rate);
}
// A copy of the mean (empty while the reference is empty).
inline std::vector<double> referenceMean(const dpsym::ReferenceSignature& r) {
    return r.empty() ? std::vector<double>() : toVector(r.mean());
}

// ------------------------------------------------------------ parameter files

// The one file of a pipeline and its motion detector (nodes symmetry, axes,
// hysteresis, motion).
inline void saveDetectorParams(const std::string& path, const dpsym::MotionDetectorParams& p) {
    dpsym::saveParams(path, p);
}

// ------------------------------------------------------------ pipeline

// The pipeline on a panorama, outputs into preallocated numpy arrays (any of
// S, N, H may be null when not wanted; H is CV_8U when binary, else CV_16U).
inline void pipelineCompute(const dpsym::PipelineParams& p, const void* src, int rows, int cols, int type,
                            double* sig, void* S, void* N, void* H) {
    const cv::Mat pano = wrap(src, rows, cols, type);
    dpsym::detail::checkImage(pano, "panorama");
    cv::Mat s = rowVector(sig, cols);
    cv::Mat sm, nm, hm;
    if (S) sm = wrap(S, rows, cols, CV_16UC1);
    if (N) nm = wrap(N, rows, cols, CV_16UC1);
    if (H) hm = wrap(H, rows, cols, p.hysteresis.binary ? CV_8UC1 : CV_16UC1);
    dpsym::panoramaSignature(pano, s, p, S ? cv::_OutputArray(sm) : cv::_OutputArray(cv::noArray()),
                             N ? cv::_OutputArray(nm) : cv::_OutputArray(cv::noArray()),
                             H ? cv::_OutputArray(hm) : cv::_OutputArray(cv::noArray()));
    checkNotMoved(s, sig, "signature");
    if (S) checkNotMoved(sm, S, "symmetry");
    if (N) checkNotMoved(nm, N, "axes");
    if (H) checkNotMoved(hm, H, "hysteresis");
}

// ------------------------------------------------------------ motion detector

// The C++ detector behind a Python MotionDetector; a mutex serialises calls
// from Python threads (they run without the GIL). Until create() (the
// Python __init__) every call fails.
class MotionHandle {
public:
    void create(const dpsym::MotionDetectorParams& p) {
        std::lock_guard<std::mutex> lock(m_);
        det_ = dpsym::MotionDetector::create(p);
    }

    // The frame is a panorama (any front end ran in Python). sig, err, score
    // hold `cols` doubles; err and score are left untouched for a reference frame.
    void apply(const void* src, int rows, int cols, int type, double* sig, double* err, double* score,
               dpsym::MotionRoi& roi, bool& isReference) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat frame = wrap(src, rows, cols, type);
        dpsym::detail::checkImage(frame, "frame");
        const dpsym::MotionResult r = detector().apply(frame);
        copyRow(r.signature, sig, cols);
        isReference = r.isReference;
        if (!r.isReference) {
            copyRow(r.error, err, cols);
            copyRow(r.score, score, cols);
            roi = r.roi;
        }
    }

    void addReference(const void* src, int rows, int cols, int type) {
        std::lock_guard<std::mutex> lock(m_);
        const cv::Mat frame = wrap(src, rows, cols, type);
        dpsym::detail::checkImage(frame, "frame");
        detector().addReference(frame);
    }
    void addReferenceSignature(const double* s, int n) {
        std::lock_guard<std::mutex> lock(m_);
        detector().addReferenceSignature(rowVector(s, n));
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
    dpsym::MotionDetector& detector() const {
        if (!det_)
            CV_Error(cv::Error::StsError,
                     "dpsym.MotionDetector is not initialised: its __init__ did not run (a subclass's "
                     "__init__ must call super().__init__())");
        return *det_;
    }

    static void copyRow(const cv::Mat& m, double* out, int n) {
        if (m.type() != CV_64FC1 || m.rows != 1 || m.cols != n)
            CV_Error_(cv::Error::StsInternal, ("unexpected result of %dx%d, expected 1x%d", m.rows, m.cols, n));
        std::copy(m.ptr<double>(), m.ptr<double>() + n, out);
    }

    std::mutex m_;
    cv::Ptr<dpsym::MotionDetector> det_;
};

}  // namespace dpsym_py

#endif
