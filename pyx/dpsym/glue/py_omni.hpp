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
#include "py_view.hpp"

namespace dpsym_py {

// ---- models and parameters

// Points: n x 3 directions / world points or n x 2 image / panorama points, doubles.

// n points of `dim` doubles each to n points of 2 doubles through f(const double*) -> cv::Point2d.
template <typename F>
void toPoints2d(const double* in, int dim, double* out, size_t n, F f) {
    for (size_t i = 0; i < n; ++i) {
        const cv::Point2d q = f(in + dim * i);
        out[2 * i] = q.x;
        out[2 * i + 1] = q.y;
    }
}

// Projects n points (3 doubles each) to image points with a model that has
// validate() and project(cv::Vec3d).
template <typename Model>
void projectPoints(const Model& m, const double* in, double* out, size_t n) {
    m.validate();
    toPoints2d(in, 3, out, n, [&m](const double* p) { return m.project(cv::Vec3d(p)); });
}
inline void unifiedUnproject(const dpsym::UnifiedModel& u, const double* in, double* out, size_t n) {
    u.validate();
    for (size_t i = 0; i < n; ++i) {
        const cv::Vec3d d = u.unproject(cv::Point2d(in[2 * i], in[2 * i + 1]));
        const double len = cv::norm(d);
        for (int k = 0; k < 3; ++k) out[3 * i + k] = d[k] / len;
    }
}
// out: uint8, the mask's size.
inline void regionMask(const dpsym::MirrorRegion& r, View& out) {
    copyInto(r.mask(cv::Size(out.cols, out.rows)), out, "mask");
}

// ---- remapper

struct Remapper {
    cv::Ptr<dpsym::PanoramaRemapper> p;

    dpsym::PanoramaRemapper& get() const { return initialised(p, "dpsym.PanoramaRemapper"); }

    void create(const dpsym::MirrorModel& model, int width, int height, const dpsym::PanoramaParams& params,
                bool hasRegion, const dpsym::MirrorRegion& region) {
        p = dpsym::PanoramaRemapper::create(model, cv::Size(width, height), params,
                                            hasRegion ? std::optional<dpsym::MirrorRegion>(region) : std::nullopt);
    }
    // Every output is params.height x params.width. dst: the frame's type.
    void remap(const View& src, View& dst) const {
        cv::Mat out = dst.mat();
        get().remap(src.mat(), out);
        checkNotMoved(out, dst, "panorama");
    }
    // float32 tables.
    void maps(View& mx, View& my) const {
        cv::Mat x = mx.mat(), y = my.mat();
        get().maps(x, y);
        checkNotMoved(x, mx, "map_x");
        checkNotMoved(y, my, "map_y");
    }
    // int16 (x, y) pairs and uint16; m2 is left untouched for nearest (no second table).
    void fixedMaps(View& m1, View& m2) const {
        cv::Mat a, b;
        get().fixedMaps(a, b);
        copyInto(a, m1, "map1");
        if (!b.empty()) copyInto(b, m2, "map2");
    }
    // uint8.
    void validMask(View& out) const { copyInto(get().validMask(), out, "valid_mask"); }
    void toImage(const double* in, double* out, size_t n) const {
        const dpsym::PanoramaRemapper& r = get();
        toPoints2d(in, 2, out, n, [&r](const double* p) { return r.toImage(cv::Point2d(p[0], p[1])); });
    }
    void toPanorama(const double* in, double* out, size_t n) const {
        const dpsym::PanoramaRemapper& r = get();
        toPoints2d(in, 2, out, n, [&r](const double* p) { return r.toPanorama(cv::Point2d(p[0], p[1])); });
    }
    dpsym::MirrorRegion footprint() const { return get().footprint(); }
    dpsym::MirrorModel model() const { return get().getModel(); }
    dpsym::PanoramaParams params() const { return get().getParams(); }
    int imageWidth() const { return get().getImageSize().width; }
    int imageHeight() const { return get().getImageSize().height; }
    bool hasRegion() const { return get().getRegion().has_value(); }
    dpsym::MirrorRegion region() const { return get().getRegion().value_or(dpsym::MirrorRegion()); }
};

// ---- pre-processing (dst: the frame's size; preprocess: its channels or grey)

inline void preprocess(const View& src, const dpsym::PreprocessParams& params, const dpsym::MirrorRegion& region,
                       View& dst) {
    cv::Mat out = dst.mat();
    dpsym::preprocessFrame(src.mat(), out, params, region);
    checkNotMoved(out, dst, "output");
}
inline void extractRegion(const View& src, const dpsym::MirrorRegion& region, double fill, View& dst) {
    cv::Mat out = dst.mat();
    dpsym::extractMirrorRegion(src.mat(), out, region, fill);
    checkNotMoved(out, dst, "output");
}
// mask: a View without data = the whole image.
inline void equalizeMasked(const View& src, const View& mask, View& dst) {
    cv::Mat out = dst.mat();
    dpsym::equalizeHistMasked(src.mat(), mask.mat(), out);
    checkNotMoved(out, dst, "output");
}
inline dpsym::MirrorRegion estimateRegion(const View& src, double minRadius, double maxRadius) {
    return dpsym::estimateMirrorRegion(src.mat(), minRadius, maxRadius);
}

// ---- front end

struct FrontEnd {
    cv::Ptr<dpsym::OmniFrontEnd> p;

    dpsym::OmniFrontEnd& get() const { return initialised(p, "dpsym.OmniFrontEnd"); }

    void create(const dpsym::OmniFrontEndParams& params) { p = dpsym::OmniFrontEnd::create(params); }
    // Channels of the panorama of a frame with `channels` channels.
    int outputChannels(int channels) const { return get().getParams().preprocess.grayscale ? 1 : channels; }
    // dst: the panorama's size, outputChannels() channels of the frame's depth.
    void apply(const View& src, View& dst) const {
        cv::Mat out = dst.mat();
        get().apply(src.mat(), out);
        checkNotMoved(out, dst, "panorama");
    }
    // dst and plain: as apply's dst; plain: the panorama without equalisation.
    void applyWithPlain(const View& src, View& dst, View& plain) const {
        cv::Mat out = dst.mat(), outPlain = plain.mat();
        get().applyWithPlain(src.mat(), out, outPlain);
        checkNotMoved(out, dst, "panorama");
        checkNotMoved(outPlain, plain, "plain panorama");
    }
    // dst: the frame's size, outputChannels() channels.
    void preprocess(const View& src, View& dst) const {
        cv::Mat out = dst.mat();
        get().preprocess(src.mat(), out);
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
