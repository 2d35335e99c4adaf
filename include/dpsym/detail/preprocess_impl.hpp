// Implementation of preprocess.hpp: the masked equalisation and the mirror
// rim estimate (Hough, then a least-squares fit, then an edge-support test).
// Included at the end of preprocess.hpp (and includes it, so it reads on its own).
#ifndef DPSYM_DETAIL_PREPROCESS_IMPL_HPP
#define DPSYM_DETAIL_PREPROCESS_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../preprocess.hpp"
#include "errors.hpp"

namespace dpsym {

namespace detail {

// LUT of histogram equalisation over the pixels of `mask`: with h the
// histogram, i0 its first non-empty bin, N the pixel count,
// lut[i] = floor((cdf(i) - h[i0]) * 255 / (N - h[i0]) + 0.5) for i >= i0, 0
// below; when the region holds one value only (or nothing), the identity.
// cv::equalizeHist has the same formula but evaluates it in float
// (scale = 255.f / (N - h[i0])) and rounds with cvRound, half to even; this
// one is exact (double over integer counts) and rounds half up. Without a mask
// the two differ by at most 1 level and only where the exact value is k + 0.5
// (for even k cvRound gives k: 42.5 is 43 here, 42 there) or within float
// rounding of it.
inline cv::Mat equalizationLut(const cv::Mat& gray, const cv::Mat& mask) {
    cv::Mat hist;
    const int channels[] = {0}, histSize[] = {256};
    const float range[] = {0, 256};
    const float* ranges[] = {range};
    cv::calcHist(&gray, 1, channels, mask, hist, 1, histSize, ranges);
    cv::Mat lut(1, 256, CV_8UC1);
    uchar* l = lut.ptr<uchar>();
    const float* h = hist.ptr<float>();
    double total = 0;
    for (int i = 0; i < 256; ++i) total += h[i];
    int i0 = 0;
    while (i0 < 256 && h[i0] == 0) ++i0;
    if (i0 == 256 || h[i0] == total) {  // empty region or a single value: leave as is
        for (int i = 0; i < 256; ++i) l[i] = static_cast<uchar>(i);
        return lut;
    }
    const double denom = total - h[i0];
    double sum = 0;  // cdf(i) - h[i0], exact: counts
    for (int i = 0; i < 256; ++i) {
        if (i > i0) sum += h[i];
        l[i] = i <= i0 ? 0 : static_cast<uchar>(std::min(255.0, std::floor(sum * 255.0 / denom + 0.5)));
    }
    return lut;
}

// The images preprocessMasked writes on its way. A front end keeps them
// between frames, so a frame of the last one's size is written into the same
// memory (new every frame, a 640x480 frame's steps cost page faults whenever
// the allocator had handed their memory back to the system); notMask is
// ~mask, made at the first use (its owner clears it with the mask).
struct PreprocessWork {
    cv::Mat grey, extracted, median, equalised, table, notMask;
};

// Equalisation of a single-channel `img` over `mask` (not empty) into `out`
// (not sharing memory with img): img outside the mask, the LUT of
// equalizationLut inside; `table` holds LUT(img).
inline void equalizeMaskedInto(const cv::Mat& img, const cv::Mat& mask, cv::Mat& out, cv::Mat& table) {
    cv::LUT(img, equalizationLut(img, mask), table);
    img.copyTo(out);
    table.copyTo(out, mask);
}

// The equalisation step of preprocessMasked (params.equalization), on its
// input `cur` (the frame after grey, extraction and median), into out.
inline void equalizeStep(const cv::Mat& cur, cv::Mat& out, const PreprocessParams& params, const cv::Mat& mask,
                         PreprocessWork* work = nullptr) {
    if (params.equalization == Equalization::Clahe)
        claheMasked(cur, mask, out, params.claheClip, params.claheTiles);
    else if (work && cur.channels() == 1 && !mask.empty() && out.data != cur.data)
        equalizeMaskedInto(cur, mask, out, work->table);
    else
        equalizeHistMasked(cur, mask, out);
}

// The pre-processing steps of `img` with the region's mask given (CV_8UC1,
// img's size; may be empty when neither extraction nor equalisation is on),
// params validated, each step written into its image of `work`: the result
// is one of them, or img itself when every step is off.
inline cv::Mat preprocessSteps(const cv::Mat& img, const PreprocessParams& params, const cv::Mat& mask,
                               PreprocessWork& w) {
    cv::Mat cur;
    if (params.grayscale && img.channels() == 3) {
        cv::cvtColor(img, w.grey, cv::COLOR_BGR2GRAY);
        cur = w.grey;
    } else {
        cur = img;
    }
    if (params.extractRegion) {
        w.extracted.create(cur.size(), cur.type());
        w.extracted.setTo(cv::Scalar::all(0));
        cur.copyTo(w.extracted, mask);
        cur = w.extracted;
    }
    if (params.median) {
        cv::medianBlur(cur, w.median, params.medianKsize);
        if (params.extractRegion) {  // the median spreads into the outside
            if (w.notMask.empty()) cv::bitwise_not(mask, w.notMask);
            w.median.setTo(cv::Scalar::all(0), w.notMask);
        }
        cur = w.median;
    }
    if (params.equalize) {
        equalizeStep(cur, w.equalised, params, mask, &w);
        cur = w.equalised;
    }
    return cur;
}

// preprocessFrame with the region's mask given (see preprocessSteps).
inline void preprocessMasked(const cv::Mat& img, cv::OutputArray dst, const PreprocessParams& params,
                             const cv::Mat& mask) {
    PreprocessWork work;
    preprocessSteps(img, params, mask, work).copyTo(dst);  // every step off: a copy (into img itself: left)
}


// A rim estimate needs this many of its 360 rays on the image (a quarter) ...
constexpr int kRimMinRays = 90;
// ... and this share of them on its edge.
constexpr double kRimMinSupport = 0.5;

// Share of the circle (cx, cy, r) that is an edge: of the rays (one per
// degree) whose window r +- max(8, 0.06 r) lies on the image, those along
// which the radial gradient |g . u| (gx, gy: CV_32F) peaks within 1.5 pixels
// of r. Near 1 for a mirror rim (0.87 on the sample image), about 3 / window
// (0.1 to 0.25) for noise or texture. `rays`: the number of rays on the image.
inline double rimSupport(const cv::Mat& gx, const cv::Mat& gy, double cx, double cy, double r, int& rays) {
    const double half = std::max(8.0, 0.06 * r);
    const auto radial = [&](double x, double y, double ux, double uy, float& v) {
        const int x0 = cvFloor(x), y0 = cvFloor(y);
        if (x0 < 0 || y0 < 0 || x0 + 1 >= gx.cols || y0 + 1 >= gx.rows) return false;
        const double fx = x - x0, fy = y - y0;
        const auto at = [&](const cv::Mat& m) {
            const float* a = m.ptr<float>(y0) + x0;
            const float* b = m.ptr<float>(y0 + 1) + x0;
            return (1 - fy) * ((1 - fx) * a[0] + fx * a[1]) + fy * ((1 - fx) * b[0] + fx * b[1]);
        };
        v = static_cast<float>(std::abs(at(gx) * ux + at(gy) * uy));
        return true;
    };
    int hits = 0;
    rays = 0;
    for (int s = 0; s < 360; ++s) {
        const double t = (s + 0.5) * kPi / 180, ux = std::cos(t), uy = std::sin(t);
        float best = -1.f, v = 0.f;
        double where = 0;
        bool onImage = true;
        for (double d = -half; d <= half; d += 0.5) {
            if (!(onImage = radial(cx + (r + d) * ux, cy + (r + d) * uy, ux, uy, v))) break;
            if (v > best) {
                best = v;
                where = d;
            }
        }
        if (!onImage) continue;
        ++rays;
        if (std::abs(where) <= 1.5) ++hits;
    }
    return rays > 0 ? static_cast<double>(hits) / rays : 0.0;
}

}  // namespace detail

inline void extractMirrorRegion(cv::InputArray src, cv::OutputArray dst, const MirrorRegion& region, double fill) {
    const cv::Mat img = src.getMat();
    detail::checkImage(img, "src");
    region.validate(img.size());
    detail::checkFinite(fill, "fill");
    cv::Mat out(img.size(), img.type(), cv::Scalar::all(fill));
    img.copyTo(out, region.mask(img.size()));
    out.copyTo(dst);
}

namespace detail {
// A BGR image equalised through its luma: `equalise` the Y plane of YCrCb,
// back to BGR, and only the pixels of the mask (all when empty) change.
template <class Equalise>
void onLuma(const cv::Mat& img, const cv::Mat& m, cv::OutputArray dst, Equalise&& equalise) {
    cv::Mat ycc, planes[3];
    cv::cvtColor(img, ycc, cv::COLOR_BGR2YCrCb);
    cv::split(ycc, planes);
    equalise(planes[0]);
    cv::merge(planes, 3, ycc);
    cv::Mat eq;
    cv::cvtColor(ycc, eq, cv::COLOR_YCrCb2BGR);
    cv::Mat out = img.clone();
    eq.copyTo(out, m.empty() ? cv::Mat(img.size(), CV_8UC1, cv::Scalar(255)) : m);
    out.copyTo(dst);
}
}  // namespace detail

inline void equalizeHistMasked(cv::InputArray src, cv::InputArray mask, cv::OutputArray dst) {
    const cv::Mat img = src.getMat();
    detail::check8UImage(img, "src");
    cv::Mat m = mask.getMat();
    detail::checkOptionalMask(m, img);
    if (img.channels() == 3)
        return detail::onLuma(img, m, dst, [&](cv::Mat& y) { equalizeHistMasked(y, m, y); });
    cv::Mat out, table;
    if (m.empty())
        cv::LUT(img, detail::equalizationLut(img, m), out);
    else
        detail::equalizeMaskedInto(img, m, out, table);
    out.copyTo(dst);
}

inline void claheMasked(cv::InputArray src, cv::InputArray mask, cv::OutputArray dst, double clip, int tiles) {
    const cv::Mat img = src.getMat();
    detail::check8UImage(img, "src");
    const cv::Mat m = mask.getMat();
    detail::checkOptionalMask(m, img);
    if (!(clip > 0 && clip <= kMaxClaheClip))
        DPSYM_FAIL(cv::Error::StsOutOfRange, "clahe_clip must be in (0, %g], got %g", kMaxClaheClip, clip);
    if (tiles < 1 || tiles > 64) DPSYM_FAIL(cv::Error::StsOutOfRange, "clahe_tiles must be in [1, 64], got %d", tiles);
    if (img.channels() == 3)
        return detail::onLuma(img, m, dst, [&](cv::Mat& y) { claheMasked(y, m, y, clip, tiles); });
    const cv::Rect box = m.empty() ? cv::Rect(0, 0, img.cols, img.rows) : cv::boundingRect(m);
    if (box.empty()) {  // nothing inside: nothing to equalise
        img.copyTo(dst);
        return;
    }
    cv::Mat crop = img(box).clone();
    if (!m.empty()) {
        const cv::Mat inside = m(box);
        const double mean = cv::mean(crop, inside)[0];
        crop.setTo(cv::Scalar(std::floor(mean + 0.5)), inside == 0);
    }
    cv::Mat eq;
    cv::createCLAHE(clip, cv::Size(tiles, tiles))->apply(crop, eq);
    cv::Mat out = img.clone();
    if (m.empty())
        eq.copyTo(out);
    else
        eq.copyTo(out(box), m(box));
    out.copyTo(dst);
}

inline double estimateNoise(cv::InputArray image) {
    const cv::Mat img = image.getMat();
    detail::checkImage(img, "image");
    if (img.depth() != CV_8U && img.depth() != CV_16U && img.depth() != CV_32F)
        DPSYM_FAIL(cv::Error::StsUnsupportedFormat, "image has type %s: expected CV_8U, CV_16U or CV_32F",
                   cv::typeToString(img.type()).c_str());
    if (img.cols < 2)
        DPSYM_FAIL(cv::Error::StsBadSize, "image is %dx%d: the noise estimate needs at least 2 columns", img.cols,
                   img.rows);
    cv::Mat f;
    img.convertTo(f, CV_64F);  // exact for every accepted depth
    const int cn = f.channels();
    std::vector<double> d;
    d.reserve(static_cast<size_t>(f.rows) * (f.cols - 1) * cn);
    for (int y = 0; y < f.rows; ++y) {
        const double* p = f.ptr<double>(y);
        for (int i = 0; i < (f.cols - 1) * cn; ++i) d.push_back(std::abs(p[i + cn] - p[i]));
    }
    const size_t k = (d.size() - 1) / 2;
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    return d[k] / (0.6745 * std::sqrt(2.0));
}

inline void preprocessFrame(cv::InputArray src, cv::OutputArray dst, const PreprocessParams& params,
                            const MirrorRegion& region) {
    params.validate();
    const cv::Mat img = src.getMat();
    detail::check8UImage(img, "frame");
    cv::Mat mask;
    if (params.needsRegion()) {
        region.validate(img.size());
        mask = region.mask(img.size());
    }
    detail::preprocessMasked(img, dst, params, mask);
}

inline MirrorRegion estimateMirrorRegion(cv::InputArray image, double minRadius, double maxRadius) {
    const cv::Mat img = image.getMat();
    detail::check8UImage(img, "image");
    cv::Mat gray;
    if (img.channels() == 3)
        cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    else
        gray = img;
    const int shortSide = std::min(gray.cols, gray.rows), longSide = std::max(gray.cols, gray.rows);
    if (shortSide < 16)
        DPSYM_FAIL(cv::Error::StsBadSize, "image is %dx%d: too small to find a mirror", gray.cols, gray.rows);
    if (minRadius == 0) minRadius = 0.25 * shortSide;
    if (maxRadius == 0) maxRadius = 0.75 * longSide;
    detail::checkPositive(minRadius, "min_radius");
    detail::checkPositive(maxRadius, "max_radius");
    if (maxRadius <= minRadius)
        DPSYM_FAIL(cv::Error::StsBadArg, "max_radius (%g) must be larger than min_radius (%g)", maxRadius, minRadius);

    // Coarse: Hough on a copy of at most 400 pixels per side.
    const double scale = std::min(1.0, 400.0 / longSide);
    cv::Mat small;
    cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::medianBlur(small, small, 5);
    std::vector<cv::Vec3f> circles;
    for (double acc : {40.0, 30.0, 20.0, 12.0}) {
        cv::HoughCircles(small, circles, cv::HOUGH_GRADIENT, 1.0, longSide * scale, 100.0, acc,
                         std::max(1, cvRound(minRadius * scale)), cvRound(maxRadius * scale));
        circles.erase(std::remove_if(circles.begin(), circles.end(),
                                     [&](const cv::Vec3f& c) {
                                         return c[0] < 0 || c[1] < 0 || c[0] >= small.cols || c[1] >= small.rows;
                                     }),
                      circles.end());
        if (!circles.empty()) break;
    }
    if (circles.empty())
        DPSYM_FAIL(cv::Error::StsError, "no mirror rim found in the %dx%d image (radius %g..%g)", gray.cols,
                   gray.rows, minRadius, maxRadius);
    double cx = circles[0][0] / scale, cy = circles[0][1] / scale, r = circles[0][2] / scale;
    cx += 0.5 / scale - 0.5;  // pixel centres of the reduced copy in full-resolution coordinates
    cy += 0.5 / scale - 0.5;

    // Fine: least-squares circle (Kasa) through the strong radial edges near it.
    cv::Mat blur, gx, gy;
    cv::GaussianBlur(gray, blur, cv::Size(5, 5), 1.2);
    cv::Sobel(blur, gx, CV_32F, 1, 0, 3);
    cv::Sobel(blur, gy, CV_32F, 0, 1, 3);
    cv::Mat mag;
    cv::magnitude(gx, gy, mag);
    for (double band : {0.04, 0.015}) {
        // per ray (1-degree sectors) the strongest radial edge within the band
        const int nSector = 360;
        std::vector<float> best(nSector, 0.f);
        std::vector<cv::Point2d> where(nSector);
        const double lo = r * (1 - band), hi = r * (1 + band);
        const int y0 = std::max(0, cvFloor(cy - hi)), y1 = std::min(gray.rows - 1, cvCeil(cy + hi));
        for (int y = y0; y <= y1; ++y) {
            const float* m = mag.ptr<float>(y);
            const float* ex = gx.ptr<float>(y);
            const float* ey = gy.ptr<float>(y);
            for (int x = 0; x < gray.cols; ++x) {
                const double dx = x - cx, dy = y - cy, d = std::hypot(dx, dy);
                if (d < lo || d > hi || m[x] <= 0) continue;
                if (std::abs(ex[x] * dx + ey[x] * dy) < 0.9 * m[x] * d) continue;  // not along the radius
                int s = static_cast<int>((std::atan2(dy, dx) + detail::kPi) / (2 * detail::kPi) * nSector);
                s = std::min(std::max(s, 0), nSector - 1);
                if (m[x] > best[s]) {
                    best[s] = m[x];
                    where[s] = cv::Point2d(x, y);
                }
            }
        }
        std::vector<float> strengths;
        for (float b : best)
            if (b > 0) strengths.push_back(b);
        if (strengths.size() < 20) break;
        std::nth_element(strengths.begin(), strengths.begin() + strengths.size() / 2, strengths.end());
        const float median = strengths[strengths.size() / 2];
        // Kasa fit: x^2 + y^2 + D x + E y + F = 0 over the rays with a strong edge
        cv::Matx33d A = cv::Matx33d::zeros();
        cv::Vec3d rhs(0, 0, 0);
        int n = 0;
        for (int s = 0; s < nSector; ++s) {
            if (best[s] < 0.5f * median) continue;
            const double x = where[s].x - cx, y = where[s].y - cy;  // centred for conditioning
            const cv::Vec3d v(x, y, 1.0);
            A += v * v.t();
            rhs += -(x * x + y * y) * v;
            ++n;
        }
        if (n < 20) break;
        cv::Vec3d sol;
        if (!cv::solve(A, rhs, sol, cv::DECOMP_CHOLESKY)) break;
        const double ncx = cx - sol[0] / 2, ncy = cy - sol[1] / 2;
        const double nr2 = sol[0] * sol[0] / 4 + sol[1] * sol[1] / 4 - sol[2];
        if (!(nr2 > 0)) break;
        cx = ncx;
        cy = ncy;
        r = std::sqrt(nr2);
    }
    // Support: a rim is an edge along most of its visible length, noise and
    // texture are not (their circle gets about 0.2).
    int rays = 0;
    const double support = detail::rimSupport(gx, gy, cx, cy, r, rays);
    if (rays < detail::kRimMinRays || support < detail::kRimMinSupport)
        DPSYM_FAIL(cv::Error::StsError,
                   "no mirror rim found in the %dx%d image (radius %g..%g): the best circle (%g, %g, r=%g) is "
                   "an edge on %d of its %d rays on the image; a rim has at least %d rays on the image, "
                   "%g%% of them on the edge",
                   gray.cols, gray.rows, minRadius, maxRadius, cx, cy, r, cvRound(support * rays), rays,
                   detail::kRimMinRays, 100 * detail::kRimMinSupport);
    MirrorRegion region;
    region.centre = cv::Point2d(cx, cy);
    region.innerRadius = 0.0;
    region.outerRadius = r;
    if (!(cx >= 0 && cx < gray.cols && cy >= 0 && cy < gray.rows && r > 0))
        DPSYM_FAIL(cv::Error::StsError, "the mirror rim estimate (%g, %g, r=%g) is off the image", cx, cy, r);
    return region;
}

}  // namespace dpsym

#endif
