// Glue for the omnidirectional front end binding: numpy-backed outputs, the
// remapper and front end held by cv::Ptr (models and parameters go through
// py_params.hpp).
#ifndef DPSYM_PY_OMNI_HPP
#define DPSYM_PY_OMNI_HPP

#include <optional>
#include <string>

#include <dpsym/params.hpp>
#include <dpsym/omni_frontend.hpp>

#include "py_errors.hpp"

namespace dpsym_py {

// ---- models and parameters

// Model points: n x 3 directions / world points or n x 2 image points, doubles.

// Projects n points (3 doubles each) to image points (2 doubles each) with a
// model that has validate() and project(cv::Vec3d).
template <typename Model>
void projectPoints(const Model& m, const double* in, double* out, size_t n) {
    m.validate();
    for (size_t i = 0; i < n; ++i) {
        const cv::Point2d p = m.project(cv::Vec3d(in + 3 * i));
        out[2 * i] = p.x;
        out[2 * i + 1] = p.y;
    }
}
inline void unifiedUnproject(const dpsym::UnifiedModel& u, const double* in, double* out, size_t n) {
    u.validate();
    for (size_t i = 0; i < n; ++i) {
        const cv::Vec3d d = u.unproject(cv::Point2d(in[2 * i], in[2 * i + 1]));
        const double len = cv::norm(d);
        for (int k = 0; k < 3; ++k) out[3 * i + k] = d[k] / len;
    }
}
inline void regionMask(const dpsym::MirrorRegion& r, int rows, int cols, void* out) {
    cv::Mat m = wrap(out, rows, cols, CV_8UC1);
    r.mask(cv::Size(cols, rows)).copyTo(m);
    checkNotMoved(m, out, "mask");
}

// ---- remapper

struct Remapper {
    cv::Ptr<dpsym::PanoramaRemapper> p;

    // Null when the Python object's __init__ did not run (__new__ alone, or a
    // subclass not calling it): a RuntimeError, not a crash.
    dpsym::PanoramaRemapper& get() const {
        if (!p)
            CV_Error(cv::Error::StsError, "dpsym.PanoramaRemapper is not initialised: its __init__ did not run (a "
                                          "subclass's __init__ must call super().__init__())");
        return *p;
    }

    void create(const dpsym::MirrorModel& model, int width, int height, const dpsym::PanoramaParams& params,
                bool hasRegion, const dpsym::MirrorRegion& region) {
        p = dpsym::PanoramaRemapper::create(model, cv::Size(width, height), params,
                                            hasRegion ? std::optional<dpsym::MirrorRegion>(region) : std::nullopt);
    }
    // dst: params.height x params.width, the frame's type.
    void remap(const void* src, int rows, int cols, int type, void* dst) const {
        const cv::Mat frame = wrap(src, rows, cols, type);
        const dpsym::PanoramaParams pp = get().getParams();
        cv::Mat out = wrap(dst, pp.height, pp.width, type);
        get().remap(frame, out);
        checkNotMoved(out, dst, "panorama");
    }
    void maps(void* mx, void* my) const {
        const dpsym::PanoramaParams pp = get().getParams();
        cv::Mat x = wrap(mx, pp.height, pp.width, CV_32FC1), y = wrap(my, pp.height, pp.width, CV_32FC1);
        get().maps(x, y);
        checkNotMoved(x, mx, "map_x");
        checkNotMoved(y, my, "map_y");
    }
    // m2 is left untouched for nearest (no second table).
    void fixedMaps(void* m1, void* m2) const {
        const dpsym::PanoramaParams pp = get().getParams();
        cv::Mat a, b;
        get().fixedMaps(a, b);
        cv::Mat x = wrap(m1, pp.height, pp.width, CV_16SC2);
        a.copyTo(x);
        checkNotMoved(x, m1, "map1");
        if (!b.empty()) {
            cv::Mat y = wrap(m2, pp.height, pp.width, CV_16UC1);
            b.copyTo(y);
            checkNotMoved(y, m2, "map2");
        }
    }
    void validMask(void* out) const {
        const dpsym::PanoramaParams pp = get().getParams();
        cv::Mat m = wrap(out, pp.height, pp.width, CV_8UC1);
        get().validMask().copyTo(m);
        checkNotMoved(m, out, "valid_mask");
    }
    void toImage(const double* in, double* out, size_t n) const {
        const dpsym::PanoramaRemapper& r = get();
        for (size_t i = 0; i < n; ++i) {
            const cv::Point2d q = r.toImage(cv::Point2d(in[2 * i], in[2 * i + 1]));
            out[2 * i] = q.x;
            out[2 * i + 1] = q.y;
        }
    }
    void toPanorama(const double* in, double* out, size_t n) const {
        const dpsym::PanoramaRemapper& r = get();
        for (size_t i = 0; i < n; ++i) {
            const cv::Point2d q = r.toPanorama(cv::Point2d(in[2 * i], in[2 * i + 1]));
            out[2 * i] = q.x;
            out[2 * i + 1] = q.y;
        }
    }
    dpsym::MirrorRegion footprint() const { return get().footprint(); }
    dpsym::MirrorModel model() const { return get().getModel(); }
    dpsym::PanoramaParams params() const { return get().getParams(); }
    int imageWidth() const { return get().getImageSize().width; }
    int imageHeight() const { return get().getImageSize().height; }
    bool hasRegion() const { return get().getRegion().has_value(); }
    dpsym::MirrorRegion region() const { return get().getRegion().value_or(dpsym::MirrorRegion()); }
};

// ---- pre-processing

inline void preprocess(const void* src, int rows, int cols, int type, const dpsym::PreprocessParams& params,
                       const dpsym::MirrorRegion& region, void* dst, int dstType) {
    const cv::Mat frame = wrap(src, rows, cols, type);
    cv::Mat out = wrap(dst, rows, cols, dstType);
    dpsym::preprocessFrame(frame, out, params, region);
    checkNotMoved(out, dst, "output");
}
inline void extractRegion(const void* src, int rows, int cols, int type, const dpsym::MirrorRegion& region,
                          double fill, void* dst) {
    const cv::Mat img = wrap(src, rows, cols, type);
    cv::Mat out = wrap(dst, rows, cols, type);
    dpsym::extractMirrorRegion(img, out, region, fill);
    checkNotMoved(out, dst, "output");
}
// mask: nullptr = the whole image.
inline void equalizeMasked(const void* src, int rows, int cols, int type, const void* mask, int mrows, int mcols,
                           int mtype, void* dst) {
    const cv::Mat img = wrap(src, rows, cols, type);
    const cv::Mat m = mask ? wrap(mask, mrows, mcols, mtype) : cv::Mat();
    cv::Mat out = wrap(dst, rows, cols, type);
    dpsym::equalizeHistMasked(img, m, out);
    checkNotMoved(out, dst, "output");
}
inline dpsym::MirrorRegion estimateRegion(const void* src, int rows, int cols, int type, double minRadius,
                                          double maxRadius) {
    return dpsym::estimateMirrorRegion(wrap(src, rows, cols, type), minRadius, maxRadius);
}

// ---- front end

struct FrontEnd {
    cv::Ptr<dpsym::OmniFrontEnd> p;

    // Null as Remapper::p.
    dpsym::OmniFrontEnd& get() const {
        if (!p)
            CV_Error(cv::Error::StsError, "dpsym.OmniFrontEnd is not initialised: its __init__ did not run (a "
                                          "subclass's __init__ must call super().__init__())");
        return *p;
    }

    void create(const dpsym::OmniFrontEndParams& params) { p = dpsym::OmniFrontEnd::create(params); }
    // Channels of the panorama of a frame with `channels` channels.
    int outputChannels(int channels) const { return get().getParams().preprocess.grayscale ? 1 : channels; }
    void apply(const void* src, int rows, int cols, int type, void* dst, int dstType) const {
        const cv::Mat frame = wrap(src, rows, cols, type);
        const dpsym::PanoramaParams pp = get().getParams().panorama;
        cv::Mat out = wrap(dst, pp.height, pp.width, dstType);
        get().apply(frame, out);
        checkNotMoved(out, dst, "panorama");
    }
    void preprocess(const void* src, int rows, int cols, int type, void* dst, int dstType) const {
        const cv::Mat frame = wrap(src, rows, cols, type);
        cv::Mat out = wrap(dst, rows, cols, dstType);
        get().preprocess(frame, out);
        checkNotMoved(out, dst, "output");
    }
    dpsym::OmniFrontEndParams params() const { return get().getParams(); }
    dpsym::MirrorRegion region() const { return get().getRegion(); }
    Remapper remapper() const {
        Remapper r;
        r.p = get().getRemapper();
        return r;
    }
};

inline void setRegion(dpsym::OmniFrontEndParams& p, bool has, const dpsym::MirrorRegion& r) {
    if (has)
        p.region = r;
    else
        p.region.reset();
}
inline bool hasRegion(const dpsym::OmniFrontEndParams& p) { return p.region.has_value(); }
inline dpsym::MirrorRegion getRegion(const dpsym::OmniFrontEndParams& p) {
    return p.region.value_or(dpsym::MirrorRegion());
}
inline void setImageSize(dpsym::OmniFrontEndParams& p, int w, int h) { p.imageSize = cv::Size(w, h); }
inline int imageWidth(const dpsym::OmniFrontEndParams& p) { return p.imageSize.width; }
inline int imageHeight(const dpsym::OmniFrontEndParams& p) { return p.imageSize.height; }

// The front end's file: its "frontend" node (detail/storage.hpp).
inline void saveFrontEnd(const std::string& path, const dpsym::OmniFrontEndParams& p) {
    dpsym::saveParams(path, p);
}
inline void loadFrontEnd(const std::string& path, dpsym::OmniFrontEndParams& p) {
    dpsym::loadParams(path, p);
}

}  // namespace dpsym_py

#endif
