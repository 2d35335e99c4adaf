// The 360-degree panorama of a catadioptric image: remap tables built once
// for a mirror model and an output geometry, then cv::remap per frame.
//
//   auto r = dpsym::PanoramaRemapper::create(model, cv::Size(640, 480), params);
//   r->remap(frame, panorama);            // params.width x params.height
//   cv::Point2d p = r->toImage({u, v});   // draw a panorama ROI on the raw image
//
// Geometry (docs/omnidirectional.md): the panorama pixel (x, y) has its centre
// at (x, y). Column x looks along the bearing (x + 0.5) * 360 / width - 180
// degrees (spec section 5), the seam at +-180 between the last and the first
// column. Bearing 0 looks along the image azimuth `azimuthOffset` (degrees,
// from the image +x axis towards +y); with `flip` (the default, spec section
// 6: the panorama reads the world left to right) bearing = offset - azimuth,
// without it bearing = azimuth - offset. Row 0 is the highest elevation.
#ifndef DPSYM_PANORAMA_HPP
#define DPSYM_PANORAMA_HPP

#include <cmath>
#include <optional>
#include <utility>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "detail/names.hpp"
#include "mirror.hpp"

namespace dpsym {

// How rows sample the elevation range: equally spaced in elevation, or in
// tan(elevation) (a cylinder around the mirror axis, as
// cv::omnidir::RECTIFY_CYLINDRICAL).
enum class RowMapping { Equiangular, Cylindrical };

enum class Interpolation { Nearest, Linear, Cubic };

namespace detail {
inline constexpr std::pair<RowMapping, const char*> kRowMappingNames[] = {
    {RowMapping::Equiangular, "equiangular"}, {RowMapping::Cylindrical, "cylindrical"}};
inline constexpr std::pair<Interpolation, const char*> kInterpolationNames[] = {
    {Interpolation::Nearest, "nearest"}, {Interpolation::Linear, "linear"}, {Interpolation::Cubic, "cubic"}};

// Largest image and panorama side: cv::remap's fixed-point maps are 16-bit.
constexpr int kMaxRemapSide = 32766;
}  // namespace detail

// Where a map entry of a panorama pixel that sees no mirror points: the
// interpolation of every method reads only the border there, i.e. `fill`.
constexpr float kOutsideMap = -1.0f;

struct PanoramaParams {
    int width = 720;
    int height = 120;
    double minElevation = -40.0;
    double maxElevation = 20.0;
    RowMapping rows = RowMapping::Equiangular;
    double azimuthOffset = 0.0;
    bool flip = true;
    double fill = 0.0;
    Interpolation interpolation = Interpolation::Linear;

    static constexpr const char* kTypeName = "PanoramaParams";
    static constexpr const char* kNodeName = "panorama";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.width, "width", accept::between(1, detail::kMaxRemapSide), "columns = 360 degrees of azimuth");
        v(s.height, "height", accept::between(1, detail::kMaxRemapSide), "rows; row 0 is the highest elevation");
        v(s.minElevation, "min_elevation", accept::anything(), "degrees: the bottom edge of the last row");
        v(s.maxElevation, "max_elevation", accept::anything(), "degrees: the top edge of row 0 (> min_elevation)");
        v(s.rows, "rows", detail::kRowMappingNames,
          "equiangular: equal steps of elevation; cylindrical: equal steps of tan(elevation)");
        v(s.azimuthOffset, "azimuth_offset", accept::finite(), "degrees: the image azimuth at bearing 0");
        v(s.flip, "flip", "bearing = offset - image azimuth: the panorama reads the world left to right");
        v(s.fill, "fill", accept::finite(), "the value of pixels that see no mirror");
        v(s.interpolation, "interpolation", detail::kInterpolationNames, "of the remap");
    }

    // With `elevation` false (a polar unwrap) the elevation fields are unused.
    void validate(bool elevation = true) const {
        validateFields(*this);
        if (!elevation) return;
        detail::checkFinite(minElevation, "min_elevation");
        detail::checkFinite(maxElevation, "max_elevation");
        if (!(minElevation < maxElevation))
            DPSYM_FAIL(cv::Error::StsBadArg, "min_elevation (%g) must be smaller than max_elevation (%g)",
                       minElevation, maxElevation);
        const bool cyl = rows == RowMapping::Cylindrical;
        if (minElevation < -90 || maxElevation > 90 || (cyl && (minElevation <= -90 || maxElevation >= 90)))
            DPSYM_FAIL(cv::Error::StsOutOfRange,
                       "elevation range [%g, %g] must lie in %s degrees for rows '%s'", minElevation,
                       maxElevation, cyl ? "(-90, 90)" : "[-90, 90]",
                       detail::enumName(detail::kRowMappingNames, rows));
    }

    // Bearing (degrees) of the panorama x coordinate: (x + 0.5) * 360 / width - 180.
    double bearing(double x) const { return (x + 0.5) * 360.0 / width - 180.0; }
    // x coordinate of a bearing (degrees), in [-0.5, width - 0.5).
    double column(double bearingDeg) const {
        double x = (bearingDeg + 180.0) * width / 360.0 - 0.5;
        x = std::fmod(x + 0.5, static_cast<double>(width));
        if (x < 0) x += width;
        if (x >= width) x -= width;  // x = -tiny rounds to width above
        return x - 0.5;
    }
    // Image azimuth (radians) seen at the panorama x coordinate.
    double imageAzimuth(double x) const {
        return (azimuthOffset + (flip ? -1.0 : 1.0) * bearing(x)) * detail::kDeg;
    }
    // x coordinate of an image azimuth (radians).
    double columnOfImageAzimuth(double theta) const {
        return column((flip ? -1.0 : 1.0) * (theta / detail::kDeg - azimuthOffset));
    }
    // Elevation (degrees) of the panorama y coordinate.
    double elevation(double y) const {
        const double t = (y + 0.5) / height;
        if (rows == RowMapping::Equiangular) return maxElevation - t * (maxElevation - minElevation);
        const double hi = std::tan(maxElevation * detail::kDeg), lo = std::tan(minElevation * detail::kDeg);
        return std::atan(hi - t * (hi - lo)) / detail::kDeg;
    }
    // y coordinate of an elevation (degrees); outside [-0.5, height - 0.5)
    // when it is outside the range.
    double rowOfElevation(double phiDeg) const {
        if (rows == RowMapping::Equiangular)
            return (maxElevation - phiDeg) / (maxElevation - minElevation) * height - 0.5;
        const double hi = std::tan(maxElevation * detail::kDeg), lo = std::tan(minElevation * detail::kDeg);
        return (hi - std::tan(phiDeg * detail::kDeg)) / (hi - lo) * height - 0.5;
    }
    // Polar unwrap: radius of the y coordinate, linear from outer (top edge)
    // to inner (bottom edge), and back.
    double radius(double y, const PolarUnwrap& m) const {
        return m.outerRadius - (y + 0.5) / height * (m.outerRadius - m.innerRadius);
    }
    double rowOfRadius(double r, const PolarUnwrap& m) const {
        return (m.outerRadius - r) / (m.outerRadius - m.innerRadius) * height - 0.5;
    }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

class PanoramaRemapper : public cv::Algorithm {
public:
    // Builds the tables for frames of `imageSize`. Panorama pixels whose image
    // point is not visible, lies off the image ([-0.5, W-0.5) x [-0.5, H-0.5))
    // or outside `region` (when given) are `fill`.
    static cv::Ptr<PanoramaRemapper> create(const MirrorModel& model, cv::Size imageSize,
                                            const PanoramaParams& params = PanoramaParams(),
                                            const std::optional<MirrorRegion>& region = std::nullopt);

    // frame: imageSize, CV_8U, CV_16U or CV_32F, 1 or 3 channels; panorama:
    // the same type, params.width x params.height.
    virtual void remap(cv::InputArray frame, cv::OutputArray panorama) const = 0;

    // The tables as cv::remap takes them: CV_32FC1 map_x, map_y (image point of
    // each panorama pixel centre, kOutsideMap where it sees no mirror), and the
    // fixed-point CV_16SC2 + CV_16UC1 pair remap() uses (CV_16SC2 and an empty
    // second map for nearest).
    virtual void maps(cv::OutputArray mapX, cv::OutputArray mapY) const = 0;
    virtual void fixedMaps(cv::OutputArray map1, cv::OutputArray map2) const = 0;
    // CV_8UC1, width x height: 255 where the panorama pixel sees the mirror.
    virtual cv::Mat validMask() const = 0;

    // Panorama point (x, y) -> image point; NaN where the direction is not
    // visible. Points off the panorama are extrapolated with the same formulas.
    virtual cv::Point2d toImage(const cv::Point2d& panoramaPoint) const = 0;
    // Image point -> panorama point, x wrapped into [-0.5, width - 0.5); y
    // outside [-0.5, height - 0.5) when the point is outside the elevation (or
    // radius) range; NaN when it is the image of no direction.
    virtual cv::Point2d toPanorama(const cv::Point2d& imagePoint) const = 0;
    // Many points at once: CV_32FC2 or CV_64FC2 (e.g. std::vector<cv::Point2f>);
    // the output has the input's type and shape.
    virtual void toImage(cv::InputArray panoramaPoints, cv::OutputArray imagePoints) const = 0;
    virtual void toPanorama(cv::InputArray imagePoints, cv::OutputArray panoramaPoints) const = 0;

    // The smallest annulus around the model's centre that holds the image
    // points of every valid panorama pixel (the image area the panorama uses).
    virtual MirrorRegion footprint() const = 0;

    virtual MirrorModel getModel() const = 0;
    virtual PanoramaParams getParams() const = 0;
    virtual cv::Size getImageSize() const = 0;
    virtual std::optional<MirrorRegion> getRegion() const = 0;
};

// One-shot: builds the tables for `frame`'s size and remaps it.
inline void remapToPanorama(cv::InputArray frame, cv::OutputArray panorama, const MirrorModel& model,
                            const PanoramaParams& params = PanoramaParams(),
                            const std::optional<MirrorRegion>& region = std::nullopt) {
    PanoramaRemapper::create(model, frame.size(), params, region)->remap(frame, panorama);
}

}  // namespace dpsym

#include "detail/panorama_impl.hpp"

#endif
