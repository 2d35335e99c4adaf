// Implementation of panorama.hpp: the remap tables and the point conversions.
// Included at the end of panorama.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_PANORAMA_IMPL_HPP
#define DPSYM_DETAIL_PANORAMA_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../panorama.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

inline int cvInterpolation(Interpolation i) {
    switch (i) {
        case Interpolation::Nearest: return cv::INTER_NEAREST;
        case Interpolation::Cubic: return cv::INTER_CUBIC;
        default: return cv::INTER_LINEAR;
    }
}

class PanoramaRemapperImpl final : public PanoramaRemapper {
public:
    PanoramaRemapperImpl(const MirrorModel& model, cv::Size imageSize, const PanoramaParams& params,
                         const std::optional<MirrorRegion>& region)
        : model_(model), image_(imageSize), p_(params), region_(region) {
        model_.validate();
        checkImageSize(image_, "image size", kMaxRemapSide);
        checkCentreInImage(model_.centre(), image_, "model centre");
        p_.validate(model_.hasElevation());
        if (region_) region_->validate(image_);
        if (model_.hasElevation()) {
            unified_ = model_.asUnified();
            const double s = std::sin(p_.minElevation * kDeg), limit = unified_.visibleSinLimit();
            if (s >= limit)
                DPSYM_FAIL(cv::Error::StsOutOfRange,
                           "no elevation of [%g, %g] degrees is visible: the mirror sees only sin(elevation) < "
                           "%s = %g, i.e. below %g degrees; lower min_elevation",
                           p_.minElevation, p_.maxElevation, unified_.xi <= 1 ? "xi" : "1/xi", limit,
                           std::asin(limit) / kDeg);
        }
        build();
    }

    void remap(cv::InputArray frame, cv::OutputArray panorama) const override {
        const cv::Mat src = frame.getMat();
        checkImage(src, "frame");
        checkFrameSize(src, image_, "the remapper");
        cv::remap(src, panorama, map1_, map2_, cvInterpolation(p_.interpolation), cv::BORDER_CONSTANT,
                  cv::Scalar::all(p_.fill));
    }

    void maps(cv::OutputArray mapX, cv::OutputArray mapY) const override {
        mapX_.copyTo(mapX);
        mapY_.copyTo(mapY);
    }
    void fixedMaps(cv::OutputArray map1, cv::OutputArray map2) const override {
        map1_.copyTo(map1);
        if (map2_.empty())
            map2.release();
        else
            map2_.copyTo(map2);
    }
    cv::Mat validMask() const override { return valid_.clone(); }

    cv::Point2d toImage(const cv::Point2d& q) const override {
        const double theta = p_.imageAzimuth(q.x);
        if (!model_.hasElevation()) {
            const double r = p_.radius(q.y, model_.polar);
            return {model_.polar.centre.x + r * std::cos(theta), model_.polar.centre.y + r * std::sin(theta)};
        }
        return unified_.projectAngles(theta, p_.elevation(q.y) * kDeg);
    }

    cv::Point2d toPanorama(const cv::Point2d& pt) const override {
        if (!model_.hasElevation()) {
            const cv::Point2d d = pt - model_.polar.centre;
            return {p_.columnOfImageAzimuth(std::atan2(d.y, d.x)), p_.rowOfRadius(std::hypot(d.x, d.y), model_.polar)};
        }
        const auto [theta, phi] = unified_.unprojectAngles(pt);
        if (!std::isfinite(phi)) return kNoPoint;
        return {p_.columnOfImageAzimuth(theta), p_.rowOfElevation(phi / kDeg)};
    }

    void toImage(cv::InputArray in, cv::OutputArray out) const override {
        convertPoints(in, out, "panorama_points", [this](const cv::Point2d& q) { return toImage(q); });
    }
    void toPanorama(cv::InputArray in, cv::OutputArray out) const override {
        convertPoints(in, out, "image_points", [this](const cv::Point2d& q) { return toPanorama(q); });
    }

    MirrorRegion footprint() const override { return footprint_; }
    MirrorModel getModel() const override { return model_; }
    PanoramaParams getParams() const override { return p_; }
    cv::Size getImageSize() const override { return image_; }
    std::optional<MirrorRegion> getRegion() const override { return region_; }

    void write(cv::FileStorage& fs) const override {
        writeFormat(fs);
        fs << "image_width" << image_.width << "image_height" << image_.height;
        fs << "model" << "{";
        model_.write(fs);
        fs << "}" << "panorama" << "{";
        p_.write(fs);
        fs << "}";
        if (region_) {
            fs << "region" << "{";
            region_->write(fs);
            fs << "}";
        }
    }
    cv::String getDefaultName() const override { return "dpsym.PanoramaRemapper"; }

private:
    template <typename F>
    static void convertPoints(cv::InputArray in, cv::OutputArray out, const char* name, F f) {
        const cv::Mat src = in.getMat();
        if (src.empty()) {
            out.release();
            return;
        }
        if (src.type() != CV_32FC2 && src.type() != CV_64FC2)
            DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "%s has type %s: expected CV_32FC2 or CV_64FC2 points",
                       name, cv::typeToString(src.type()).c_str());
        cv::Mat pts;
        src.convertTo(pts, CV_64FC2);
        pts = pts.reshape(2, 1).clone();
        cv::Point2d* p = pts.ptr<cv::Point2d>();
        for (size_t i = 0; i < pts.total(); ++i) p[i] = f(p[i]);
        out.create(src.size(), src.type());
        cv::Mat dst = out.getMat();
        pts.reshape(2, src.rows).convertTo(dst, src.type());
    }

    bool usable(const cv::Point2d& pt) const {
        if (!std::isfinite(pt.x) || !std::isfinite(pt.y)) return false;
        if (!(pt.x >= -0.5 && pt.x < image_.width - 0.5 && pt.y >= -0.5 && pt.y < image_.height - 0.5)) return false;
        return !region_ || region_->contains(pt);
    }

    // The tables' memory (float x and y, the validity mask, the fixed-point maps: up to 15 bytes a panorama
    // pixel) could not be had.
    [[noreturn]] void failAllocation(int W, int H) const {
        const double bytes = (p_.interpolation == Interpolation::Nearest ? 13.0 : 15.0) * W * H;
        DPSYM_FAIL(cv::Error::StsNoMem,
                   "out of memory for a %dx%d panorama (width x height): its remap tables take %.1f GB; give a "
                   "smaller width or height",
                   W, H, bytes / 1e9);
    }

    void build() {
        const int W = p_.width, H = p_.height;
        try {
            mapX_.create(H, W, CV_32FC1);
            mapY_.create(H, W, CV_32FC1);
            valid_.create(H, W, CV_8UC1);
            map1_.create(H, W, CV_16SC2);  // convertMaps below writes into these
            if (p_.interpolation != Interpolation::Nearest) map2_.create(H, W, CV_16UC1);
        } catch (const std::bad_alloc&) {
            failAllocation(W, H);
        } catch (const cv::Exception& e) {
            if (e.code != cv::Error::StsNoMem) throw;
            failAllocation(W, H);
        }
        std::vector<double> theta(W);
        for (int x = 0; x < W; ++x) theta[x] = p_.imageAzimuth(x);
        const cv::Point2d c = model_.centre();
        double rmin = std::numeric_limits<double>::infinity(), rmax = 0;
        int count = 0;
        for (int y = 0; y < H; ++y) {
            float* mx = mapX_.ptr<float>(y);
            float* my = mapY_.ptr<float>(y);
            uchar* ok = valid_.ptr<uchar>(y);
            const double phi = model_.hasElevation() ? p_.elevation(y) * kDeg : 0.0;
            const double r = model_.hasElevation() ? 0.0 : p_.radius(y, model_.polar);
            for (int x = 0; x < W; ++x) {
                const cv::Point2d pt = model_.hasElevation()
                                           ? unified_.projectAngles(theta[x], phi)
                                           : cv::Point2d(c.x + r * std::cos(theta[x]), c.y + r * std::sin(theta[x]));
                if (usable(pt)) {
                    mx[x] = static_cast<float>(pt.x);
                    my[x] = static_cast<float>(pt.y);
                    ok[x] = 255;
                    const double d = std::hypot(pt.x - c.x, pt.y - c.y);
                    rmin = std::min(rmin, d);
                    rmax = std::max(rmax, d);
                    ++count;
                } else {
                    mx[x] = my[x] = kOutsideMap;
                    ok[x] = 0;
                }
            }
        }
        if (count == 0)
            DPSYM_FAIL(cv::Error::StsBadArg,
                       "no pixel of the %dx%d panorama sees the %dx%d image%s: check the model, the elevation "
                       "range and the region",
                       W, H, image_.width, image_.height, region_ ? " inside the mirror region" : "");
        footprint_.centre = c;
        footprint_.innerRadius = std::max(0.0, std::floor(rmin) - 1.0);
        footprint_.outerRadius = std::ceil(rmax) + 1.0;
        cv::convertMaps(mapX_, mapY_, map1_, map2_, CV_16SC2, p_.interpolation == Interpolation::Nearest);
    }

    MirrorModel model_;
    UnifiedModel unified_;  // the model of directions (not for a polar unwrap)
    cv::Size image_;
    PanoramaParams p_;
    std::optional<MirrorRegion> region_;
    cv::Mat mapX_, mapY_, map1_, map2_, valid_;
    MirrorRegion footprint_;
};

}  // namespace detail

inline cv::Ptr<PanoramaRemapper> PanoramaRemapper::create(const MirrorModel& model, cv::Size imageSize,
                                                          const PanoramaParams& params,
                                                          const std::optional<MirrorRegion>& region) {
    return cv::makePtr<detail::PanoramaRemapperImpl>(model, imageSize, params, region);
}

}  // namespace dpsym

#endif
