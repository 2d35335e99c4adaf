// Catadioptric camera models (docs/DPS.md section 6) and the mirror region.
//
//   dpsym::HyperbolicMirror h;                 // a, b (mm), f (px), image centre
//   dpsym::UnifiedModel u = dpsym::toUnified(h);   // xi = 2bc/(b^2+c^2), gamma = f a^2/(b^2+c^2)
//   cv::Point2d p = u.projectAngles(theta, phi);   // image point of azimuth theta, elevation phi
//
// Directions (docs/omnidirectional.md): the image azimuth theta is measured
// at the image centre from the image +x axis towards +y (clockwise on screen),
// the elevation phi is above the horizon (the plane through the viewpoint
// perpendicular to the mirror axis), positive away from the camera. As a unit
// vector in the frame of cv::omnidir (x, y along the image axes, z the optical
// axis): (cos phi cos theta, cos phi sin theta, -sin phi).
#ifndef DPSYM_MIRROR_HPP
#define DPSYM_MIRROR_HPP

#include <cmath>
#include <limits>
#include <utility>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "detail/names.hpp"
#include "params.hpp"

namespace dpsym {

namespace detail {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;  // radians per degree
inline const double kNaN = std::numeric_limits<double>::quiet_NaN();
inline const cv::Point2d kNoPoint(kNaN, kNaN);

}  // namespace detail

// Unit direction of image azimuth theta and elevation phi (radians).
inline cv::Vec3d directionFromAngles(double theta, double phi) {
    return {std::cos(phi) * std::cos(theta), std::cos(phi) * std::sin(theta), -std::sin(phi)};
}

// (theta, phi) of a direction (any length > 0); theta in (-pi, pi].
inline std::pair<double, double> anglesFromDirection(const cv::Vec3d& d) {
    return {std::atan2(d[1], d[0]), std::atan2(-d[2], std::hypot(d[0], d[1]))};
}

namespace detail {
// The fields of an annulus (MirrorRegion, PolarUnwrap), checked together by
// checkAnnulus.
template <class Self, class Visit>
void annulusFields(Self& s, Visit&& v, const char* innerDoc, const char* outerDoc) {
    v(s.centre, fieldName("centre", "cx", "cy"), accept::anything(), "centre of the annulus, pixels");
    v(s.innerRadius, "inner_radius", accept::anything(), innerDoc);
    v(s.outerRadius, "outer_radius", accept::anything(), outerDoc);
}
}  // namespace detail

// The mirror region of the image: the annulus innerRadius <= |p - centre| <=
// outerRadius (pixel units; the pixel (x, y) has its centre at (x, y)).
struct MirrorRegion {
    cv::Point2d centre{320.0, 240.0};
    double innerRadius = 0.0;
    double outerRadius = 200.0;

    static constexpr const char* kTypeName = "MirrorRegion";
    static constexpr const char* kNodeName = "region";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        detail::annulusFields(s, v, ">= 0: the camera's own reflection lies inside it", "> inner_radius: the mirror rim");
    }

    void validate() const { detail::checkAnnulus(centre, innerRadius, outerRadius, "region"); }
    // Also checks that the centre lies on an image of size `image`.
    void validate(cv::Size image) const {
        validate();
        detail::checkCentreInImage(centre, image, "region centre");
    }

    bool contains(const cv::Point2d& p) const {
        const double r = std::hypot(p.x - centre.x, p.y - centre.y);
        return r >= innerRadius && r <= outerRadius;
    }

    // CV_8UC1 image of `size`: 255 on the pixels whose centre lies in the annulus.
    cv::Mat mask(cv::Size size) const {
        cv::Mat m(size, CV_8UC1);
        for (int y = 0; y < size.height; ++y) {
            uchar* row = m.ptr<uchar>(y);
            for (int x = 0; x < size.width; ++x) row[x] = contains(cv::Point2d(x, y)) ? 255 : 0;
        }
        return m;
    }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Hyperboloidal mirror (X^2 + Y^2)/a^2 - Z^2/b^2 = -1 with the camera's
// centre in its second focus (spec section 6, Yamazawa et al.).
struct HyperbolicMirror {
    double a = 30.0;
    double b = 40.0;
    double f = 600.0;
    cv::Point2d centre{320.0, 240.0};

    static constexpr const char* kTypeName = "HyperbolicMirror";
    static constexpr const char* kNodeName = "model";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.a, "a", accept::above(0), "mm: (X^2 + Y^2)/a^2 - Z^2/b^2 = -1");
        v(s.b, "b", accept::above(0), "mm");
        v(s.f, "f", accept::above(0), "focal length of the camera, pixels");
        v(s.centre, fieldName("centre", "u0", "v0"), accept::finite(),
          "(u0, v0): the image centre = the centre of the mirror disc, pixels");
    }

    double c() const { return std::sqrt(a * a + b * b); }
    double xi() const { return 2.0 * b * c() / (b * b + c() * c()); }
    double gamma() const { return f * a * a / (b * b + c() * c()); }

    // Also its derived unified model: a and b so large (or small) that c, xi
    // or gamma is not a finite positive number are refused (1e200 gives NaN).
    void validate() const {
        validateFields(*this);
        const double cc = c(), x = xi(), g = gamma();
        if (!(std::isfinite(cc) && cc > 0 && std::isfinite(x) && x > 0 && std::isfinite(g) && g > 0))
            DPSYM_FAIL(cv::Error::StsOutOfRange,
                       "HyperbolicMirror a=%g, b=%g, f=%g has no finite unified model (c = %g, xi = %g, gamma = %g): "
                       "a and b must be such that a^2 + b^2 and f a^2 stay within the double range",
                       a, b, f, cc, x, g);
    }

    // Image point of the world point P (mm) in the mirror's frame: origin
    // midway between the foci, Z along the mirror axis towards the mirror
    // (mirror focus (0,0,c), camera centre (0,0,-c)), X and Y along the image
    // x and y axes. The spec's formula; NaN where sin(phi) >= xi.
    cv::Point2d project(const cv::Vec3d& P) const {
        const double cc = c(), X = P[0], Y = P[1], Zc = P[2] - cc;
        const double dist = std::sqrt(X * X + Y * Y + Zc * Zc);
        if (!(dist > 0) || !(Zc / dist < xi())) return detail::kNoPoint;
        const double den = (b * b + cc * cc) * Zc - 2.0 * b * cc * dist;
        const double k = f * (b * b - cc * cc) / den;
        return {centre.x + X * k, centre.y + Y * k};
    }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The unified central catadioptric model exactly as cv::omnidir uses it
// (Mei & Rives): a direction X is put on the unit sphere, Xs = X/|X|, projected
// to x = (Xs/(Zs+xi), Ys/(Zs+xi)), distorted by D = (k1, k2, p1, p2) and mapped
// by K = [fx s cx; 0 fy cy; 0 0 1]. A calibration made with
// cv::omnidir::calibrate (K, D, xi) is used as it is.
struct UnifiedModel {
    cv::Matx33d K = cv::Matx33d(200.0, 0.0, 320.0, 0.0, 200.0, 240.0, 0.0, 0.0, 1.0);
    cv::Vec4d D = cv::Vec4d(0.0, 0.0, 0.0, 0.0);
    double xi = 1.0;

    static constexpr const char* kTypeName = "UnifiedModel";
    static constexpr const char* kNodeName = "model";

    // The keys of the cv::omnidir calibration sample, so its output file reads as it is.
    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.K, fieldName("K", "camera_matrix"), accept::anything(), "[fx s cx; 0 fy cy; 0 0 1]");
        v(s.D, fieldName("D", "distortion_coefficients"), accept::anything(), "(k1, k2, p1, p2)");
        v(s.xi, "xi", accept::atLeast(0), "the mirror parameter (1: a parabola, 0: a pinhole)");
    }

    cv::Point2d centre() const { return {K(0, 2), K(1, 2)}; }

    void validate() const {
        for (int i = 0; i < 9; ++i)
            if (!std::isfinite(K.val[i]))
                DPSYM_FAIL(cv::Error::StsBadArg, "K must be finite, K[%d][%d] = %g", i / 3, i % 3, K.val[i]);
        if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1)
            DPSYM_FAIL(cv::Error::StsBadArg,
                       "K must be [fx s cx; 0 fy cy; 0 0 1], got last rows [%g %g %g; %g %g %g]", K(1, 0),
                       K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2));
        detail::checkPositive(K(0, 0), "K fx");
        detail::checkPositive(K(1, 1), "K fy");
        for (int i = 0; i < 4; ++i)
            if (!std::isfinite(D[i])) DPSYM_FAIL(cv::Error::StsBadArg, "D[%d] must be finite, got %g", i, D[i]);
        validateFields(*this);
    }

    // sin of the highest visible elevation: min(xi, 1/xi). Below it Zs + xi > 0
    // (spec: sin(phi) < xi); for xi > 1 the model's image of the sphere folds
    // back at Zs = -1/xi, and only the part before the fold is an image.
    double visibleSinLimit() const { return xi <= 1 ? xi : 1 / xi; }
    // Whether the direction is seen: sin(phi) = -Zs < visibleSinLimit().
    bool visible(const cv::Vec3d& dir) const {
        const double n = cv::norm(dir);
        return n > 0 && -dir[2] / n < visibleSinLimit();
    }

    // Image point of a direction in the model's frame (cv::omnidir::projectPoints
    // with rvec = tvec = 0); NaN where it is not visible.
    cv::Point2d project(const cv::Vec3d& dir) const {
        if (!visible(dir)) return detail::kNoPoint;
        const cv::Vec3d s = dir / cv::norm(dir);
        const double xu = s[0] / (s[2] + xi), yu = s[1] / (s[2] + xi);
        const double r2 = xu * xu + yu * yu, r4 = r2 * r2;
        const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3];
        const double xd = xu * (1 + k1 * r2 + k2 * r4) + 2 * p1 * xu * yu + p2 * (r2 + 2 * xu * xu);
        const double yd = yu * (1 + k1 * r2 + k2 * r4) + p1 * (r2 + 2 * yu * yu) + 2 * p2 * xu * yu;
        return {K(0, 0) * xd + K(0, 1) * yd + K(0, 2), K(1, 1) * yd + K(1, 2)};
    }
    cv::Point2d projectAngles(double theta, double phi) const { return project(directionFromAngles(theta, phi)); }

    // Unit direction of an image point (the inverse of project: distortion
    // removed by Newton's method (cv::omnidir::undistortPoints iterates a
    // fixed point 20 times), then lifted to the sphere as omnidir does, on the
    // visible side of the fold); NaN where the point is not the image of any
    // direction: past the fold of the sphere (possible for xi > 1), or past
    // the radius where the distortion r (1 + k1 r^2 + k2 r^4) stops growing
    // (strong barrel distortion): project() never lands there from the
    // distortion's invertible part, so no direction is returned rather than
    // a wrong one.
    cv::Vec3d unproject(const cv::Point2d& p) const {
        const double yd = (p.y - K(1, 2)) / K(1, 1);
        const double xd = (p.x - K(0, 2) - K(0, 1) * yd) / K(0, 0);
        const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3];
        double xu = xd, yu = yd;
        if (k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0) {
            // Newton on distort(xu, yu) = (xd, yd), from the distorted point
            for (int i = 0; i < 50; ++i) {
                const double r2 = xu * xu + yu * yu, g = 1 + k1 * r2 + k2 * r2 * r2, dg = 2 * k1 + 4 * k2 * r2;
                const double fx = xu * g + 2 * p1 * xu * yu + p2 * (r2 + 2 * xu * xu) - xd;
                const double fy = yu * g + p1 * (r2 + 2 * yu * yu) + 2 * p2 * xu * yu - yd;
                const double jxx = g + xu * xu * dg + 2 * p1 * yu + 6 * p2 * xu;
                const double jxy = xu * yu * dg + 2 * p1 * xu + 2 * p2 * yu;
                const double jyx = xu * yu * dg + 2 * p1 * xu + 2 * p2 * yu;
                const double jyy = g + yu * yu * dg + 6 * p1 * yu + 2 * p2 * xu;
                const double det = jxx * jyy - jxy * jyx;
                if (!(std::abs(det) > 1e-300)) break;
                const double dx = (jyy * fx - jxy * fy) / det, dy = (jxx * fy - jyx * fx) / det;
                xu -= dx;
                yu -= dy;
                if (std::abs(dx) + std::abs(dy) < 1e-15 * (1 + std::abs(xu) + std::abs(yu))) break;
            }
            if (!distortionInverted(xu, yu, xd, yd)) return {detail::kNaN, detail::kNaN, detail::kNaN};
        }
        const double r2 = xu * xu + yu * yu;
        const double disc = 1 + r2 * (1 - xi * xi);
        if (!(disc >= 0)) return {detail::kNaN, detail::kNaN, detail::kNaN};
        const double zs = (-xi * r2 + std::sqrt(disc)) / (r2 + 1);  // omnidir's root of the lifting quadric
        return {xu * (zs + xi), yu * (zs + xi), zs};
    }
    // Whether (xu, yu) is the preimage of (xd, yd) on the invertible part of
    // the distortion: Newton converged there (the residual is rounding only)
    // and the radial distortion grows all the way from the centre to it,
    // d/dr [r (1 + k1 r^2 + k2 r^4)] = 1 + 3 k1 s + 5 k2 s^2 > 0 for s = r^2
    // in [0, xu^2 + yu^2] (a quadratic in s: its ends and its vertex).
    bool distortionInverted(double xu, double yu, double xd, double yd) const {
        const double k1 = D[0], k2 = D[1], p1 = D[2], p2 = D[3];
        const double r2 = xu * xu + yu * yu, g = 1 + k1 * r2 + k2 * r2 * r2;
        const double ex = xu * g + 2 * p1 * xu * yu + p2 * (r2 + 2 * xu * xu) - xd;
        const double ey = yu * g + p1 * (r2 + 2 * yu * yu) + 2 * p2 * xu * yu - yd;
        if (!(std::abs(ex) + std::abs(ey) <= 1e-10 * (1 + std::abs(xd) + std::abs(yd)))) return false;
        auto slope = [&](double s) { return 1 + 3 * k1 * s + 5 * k2 * s * s; };
        if (!(slope(r2) > 0)) return false;
        if (k2 > 0) {
            const double vertex = -3 * k1 / (10 * k2);
            if (vertex > 0 && vertex < r2 && !(slope(vertex) > 0)) return false;
        }
        return true;
    }

    std::pair<double, double> unprojectAngles(const cv::Point2d& p) const {
        const cv::Vec3d d = unproject(p);
        if (!std::isfinite(d[2])) return {detail::kNaN, detail::kNaN};
        return anglesFromDirection(d);
    }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Spec section 6: the hyperboloid as a unified model, K = [gamma 0 u0; 0
// gamma v0; 0 0 1], D = 0, xi = 2bc/(b^2+c^2), gamma = f a^2/(b^2+c^2). Its
// frame has z = -Z of the mirror frame (from the mirror towards the camera).
inline UnifiedModel toUnified(const HyperbolicMirror& h) {
    h.validate();
    UnifiedModel u;
    const double g = h.gamma();
    u.K = cv::Matx33d(g, 0, h.centre.x, 0, g, h.centre.y, 0, 0, 1);
    u.D = cv::Vec4d(0, 0, 0, 0);
    u.xi = h.xi();
    return u;
}

// No calibration: panorama rows are taken linearly in radius, from
// outerRadius (top row's edge) to innerRadius (bottom row's edge).
struct PolarUnwrap {
    cv::Point2d centre{320.0, 240.0};
    double innerRadius = 40.0;
    double outerRadius = 200.0;

    static constexpr const char* kTypeName = "PolarUnwrap";
    static constexpr const char* kNodeName = "model";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        detail::annulusFields(s, v, ">= 0: radius of the bottom edge of the last row",
                              "> inner_radius: radius of the top edge of row 0");
    }

    void validate() const { detail::checkAnnulus(centre, innerRadius, outerRadius, "polar"); }
    static PolarUnwrap fromRegion(const MirrorRegion& r) { return {r.centre, r.innerRadius, r.outerRadius}; }
    MirrorRegion region() const { return {centre, innerRadius, outerRadius}; }

    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

enum class MirrorModelType { Hyperbolic, Unified, Polar };

namespace detail {
inline constexpr std::pair<MirrorModelType, const char*> kMirrorModelNames[] = {
    {MirrorModelType::Hyperbolic, "hyperbolic"}, {MirrorModelType::Unified, "unified"}, {MirrorModelType::Polar, "polar"}};
}  // namespace detail

// One of the three models, as the panorama remapper and the front end take it.
// Implicitly made from each; in a parameter file a node with `type` and the
// fields of that model.
struct MirrorModel {
    MirrorModelType type = MirrorModelType::Unified;
    HyperbolicMirror hyperbolic;  // used when type == Hyperbolic
    UnifiedModel unified;         // used when type == Unified
    PolarUnwrap polar;            // used when type == Polar

    MirrorModel() = default;
    MirrorModel(const HyperbolicMirror& m) : type(MirrorModelType::Hyperbolic), hyperbolic(m) {}  // NOLINT
    MirrorModel(const UnifiedModel& m) : type(MirrorModelType::Unified), unified(m) {}            // NOLINT
    MirrorModel(const PolarUnwrap& m) : type(MirrorModelType::Polar), polar(m) {}                 // NOLINT

    void validate() const {
        switch (type) {
            case MirrorModelType::Hyperbolic: hyperbolic.validate(); break;
            case MirrorModelType::Unified: unified.validate(); break;
            case MirrorModelType::Polar: polar.validate(); break;
            default: DPSYM_FAIL(cv::Error::StsBadArg, "invalid mirror model type %d", static_cast<int>(type));
        }
    }

    // The image centre of the model (u0, v0), K's (cx, cy) or the polar centre.
    cv::Point2d centre() const {
        switch (type) {
            case MirrorModelType::Hyperbolic: return hyperbolic.centre;
            case MirrorModelType::Unified: return unified.centre();
            default: return polar.centre;
        }
    }
    bool hasElevation() const { return type != MirrorModelType::Polar; }
    // The calibrated model of directions (hyperbolic converted); not for Polar.
    UnifiedModel asUnified() const {
        if (type == MirrorModelType::Hyperbolic) return toUnified(hyperbolic);
        if (type == MirrorModelType::Unified) return unified;
        DPSYM_FAIL(cv::Error::StsBadArg, "a polar unwrap has no model of directions");
    }

    // The node holds "type" and the chosen model's keys, nothing else.
    void read(const cv::FileNode& fn) {
        detail::readEnum(fn, "type", detail::kMirrorModelNames, type);
        std::vector<std::string> keys;
        switch (type) {
            case MirrorModelType::Hyperbolic: readFieldValues(hyperbolic, fn), keys = tableKeys(hyperbolic); break;
            case MirrorModelType::Unified: readFieldValues(unified, fn), keys = tableKeys(unified); break;
            default: readFieldValues(polar, fn), keys = tableKeys(polar); break;
        }
        keys.push_back("type");
        checkKeys(fn, keys);
    }
    void write(cv::FileStorage& fs) const {
        fs << "type" << detail::enumName(detail::kMirrorModelNames, type);
        switch (type) {
            case MirrorModelType::Hyperbolic: hyperbolic.write(fs); break;
            case MirrorModelType::Unified: unified.write(fs); break;
            default: polar.write(fs); break;
        }
    }
};

}  // namespace dpsym

#endif
