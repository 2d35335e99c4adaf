// The matching costs of docs/costs.md: each is a transform of the pattern
// image (the image with patterns along its rows) into the image the DPS
// kernel compares, plus a right-side channel permutation (census: the
// mirrored code), plus the saturation cut of the effective radius.
// Included by symmetry_impl.hpp.
#ifndef DPSYM_DETAIL_COSTS_IMPL_HPP
#define DPSYM_DETAIL_COSTS_IMPL_HPP

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../symmetry.hpp"

namespace dpsym {
namespace detail {

// The census window's offsets (a along the pattern, b across), in bit order:
// b = -h..h, then a = -h..h, without (0, 0).
inline std::vector<cv::Point> censusOffsets(int h) {
    std::vector<cv::Point> o;
    for (int b = -h; b <= h; ++b)
        for (int a = -h; a <= h; ++a)
            if (a || b) o.emplace_back(a, b);
    return o;
}

// Channels of the cost image for an input of `cn` channels.
inline int costChannels(const SymmetryParams& p, int cn) {
    if (p.cost != MatchingCost::Census) return cn;
    const int side = 2 * p.censusRadius + 1;
    return (side * side - 1) * cn;
}

// Right channel c reads channel perm[c]: the identity, or for census the bit
// of the mirrored offset (-a, b) of the same input channel.
inline std::vector<int> rightChannels(const SymmetryParams& p, int cn) {
    std::vector<int> perm(static_cast<size_t>(costChannels(p, cn)));
    std::iota(perm.begin(), perm.end(), 0);
    if (p.cost != MatchingCost::Census) return perm;
    const std::vector<cv::Point> o = censusOffsets(p.censusRadius);
    const int K = static_cast<int>(o.size());
    for (int k = 0; k < K; ++k) {
        const int m = static_cast<int>(std::find(o.begin(), o.end(), cv::Point(-o[k].x, o[k].y)) - o.begin());
        for (int c = 0; c < cn; ++c) perm[static_cast<size_t>(c * K + k)] = c * K + m;
    }
    return perm;
}

// q(I) = floor(scale * (log(max(I, 0) + e) - log(e)) + 0.5), clamped to [0, 255].
inline uchar logLevel(double I, double e, double scale) {
    const double v = std::floor(scale * (std::log(std::max(I, 0.0) + e) - std::log(e)) + 0.5);
    return static_cast<uchar>(std::min(std::max(v, 0.0), 255.0));
}

inline cv::Mat logImage(const cv::Mat& src, const SymmetryParams& p) {
    cv::Mat q;
    if (src.depth() == CV_8U) {  // 256 levels: one table
        cv::Mat lut(1, 256, CV_8U);
        for (int i = 0; i < 256; ++i) lut.at<uchar>(i) = logLevel(i, p.logEpsilon, p.logScale);
        cv::LUT(src, lut, q);
        return q;
    }
    cv::Mat d;
    src.convertTo(d, CV_64F);  // exact for 16U and 32F
    q.create(src.size(), CV_MAKETYPE(CV_8U, src.channels()));
    for (int y = 0; y < src.rows; ++y) {
        const double* in = d.ptr<double>(y);
        uchar* out = q.ptr<uchar>(y);
        for (int i = 0; i < src.cols * src.channels(); ++i) out[i] = logLevel(in[i], p.logEpsilon, p.logScale);
    }
    return q;
}

// The Gaussian of 2r + 1 taps (r = ceil(3 sigma); cv::getGaussianKernel's
// weights, in double) wrapped onto a circle of W columns: tap k adds to the
// offset d = k mod W taken in [-h, h], h = W / 2 (for an even W, d = +h;
// -h stays 0). A circular blur of a row with these 2h + 1 <= W + 1 taps is
// the blur with the whole Gaussian of the row repeated around the circle
// (docs/costs.md section 3), at a cost bounded by W per pixel however wide
// the Gaussian is. CV_64F, 1 x (2h + 1).
inline cv::Mat wrappedGaussianTaps(int W, double sigma) {
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    const cv::Mat g = cv::getGaussianKernel(2 * radius + 1, sigma, CV_64F);
    const int h = W / 2;
    cv::Mat taps(1, 2 * h + 1, CV_64F, cv::Scalar(0));
    for (int k = -radius; k <= radius; ++k) {
        int d = ((k % W) + W) % W;  // in [0, W)
        if (d > h) d -= W;          // in [-h, h]; an even W's d = h stays +h
        taps.at<double>(h + d) += g.at<double>(radius + k);
    }
    return taps;
}

// log(max(I, 0) + e) minus its Gaussian mean, in float32: 128 + scale * that,
// rounded (saturate_cast) into 8 bits. Along the rows the blur wraps under
// border wrap (circular: the row tiled, blurred, cropped; a Gaussian wider
// than the row, 2r + 1 > W, is wrapped onto the row's W columns first,
// wrappedGaussianTaps), else reflects (101); across the rows it reflects (101).
inline cv::Mat normalizedImage(const cv::Mat& src, const SymmetryParams& p) {
    cv::Mat g;
    src.convertTo(g, CV_32F);
    cv::max(g, 0.0, g);
    g += cv::Scalar::all(p.logEpsilon);
    cv::log(g, g);
    const int radius = static_cast<int>(std::ceil(3.0 * p.normalizeSigma));
    const cv::Size ksize(2 * radius + 1, 2 * radius + 1);
    cv::Mat mean;
    const int W = g.cols;
    if (p.border == Border::Wrap && W > 0 && 2 * radius + 1 > W) {
        const cv::Mat taps = wrappedGaussianTaps(W, p.normalizeSigma);
        const int h = W / 2;  // < W: three copies of the row hold the pad
        cv::Mat tiled, kx, blurred;
        cv::repeat(g, 1, 3, tiled);
        const cv::Mat padded = tiled(cv::Rect(W - h, 0, W + 2 * h, g.rows)).clone();
        taps.convertTo(kx, CV_32F);
        const cv::Mat ky = cv::getGaussianKernel(2 * radius + 1, p.normalizeSigma, CV_32F);
        cv::sepFilter2D(padded, blurred, CV_32F, kx, ky, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT_101);
        mean = blurred(cv::Rect(h, 0, W, g.rows));
    } else if (p.border == Border::Wrap) {  // 2r + 1 <= W: one copy each side holds the pad
        const int reps = (radius + W - 1) / std::max(W, 1);
        cv::Mat tiled;
        cv::repeat(g, 1, 2 * reps + 1, tiled);
        const cv::Rect keep(reps * W - radius, 0, W + 2 * radius, g.rows);
        cv::Mat padded = tiled(keep).clone(), blurred;
        cv::GaussianBlur(padded, blurred, ksize, p.normalizeSigma, p.normalizeSigma, cv::BORDER_REFLECT_101);
        mean = blurred(cv::Rect(radius, 0, W, g.rows));
    } else {
        cv::GaussianBlur(g, mean, ksize, p.normalizeSigma, p.normalizeSigma, cv::BORDER_REFLECT_101);
    }
    cv::Mat q;
    cv::Mat(g - mean).convertTo(q, CV_8U, p.logScale, 128.0);
    return q;
}

// Census of each channel: bit (a, b) = P(y + b, x + a) < P(y, x), b clamped
// to the image, a modulo W under wrap, else clamped. One 0/1 channel per bit,
// channel c * K + k for bit k of input channel c. One comparison of whole
// planes per offset, against P padded by h (replicated; circular along the
// rows under wrap).
inline cv::Mat censusImage(const cv::Mat& src, const SymmetryParams& p) {
    const std::vector<cv::Point> o = censusOffsets(p.censusRadius);
    const int h = p.censusRadius, W = src.cols, H = src.rows;
    std::vector<cv::Mat> planes, bits;
    cv::split(src, planes);
    for (const cv::Mat& plane : planes) {
        cv::Mat tall, padded;
        cv::copyMakeBorder(plane, tall, h, h, 0, 0, cv::BORDER_REPLICATE);
        if (p.border == Border::Wrap) {  // column j of the pad is column (j - h) mod W
            padded.create(H + 2 * h, W + 2 * h, plane.type());
            tall.copyTo(padded.colRange(h, h + W));
            for (int j = 0; j < h; ++j) {
                tall.col(((j - h) % W + W) % W).copyTo(padded.col(j));
                tall.col((W + j) % W).copyTo(padded.col(h + W + j));
            }
        } else {
            cv::copyMakeBorder(tall, padded, 0, 0, h, h, cv::BORDER_REPLICATE);
        }
        for (const cv::Point& d : o) {
            cv::Mat b;
            cv::compare(padded(cv::Rect(h + d.x, h + d.y, W, H)), plane, b, cv::CMP_LT);  // 255 where less
            cv::Mat one;
            cv::bitwise_and(b, cv::Scalar(1), one);
            bits.push_back(one);
        }
    }
    cv::Mat out;
    cv::merge(bits, out);
    return out;
}

// The kernel's image of the pattern image `rows` (patterns along its rows).
inline cv::Mat costImageOfRows(const cv::Mat& rows, const SymmetryParams& p) {
    switch (p.cost) {
        case MatchingCost::Absolute: return rows;
        case MatchingCost::Log: return logImage(rows, p);
        case MatchingCost::Normalized: return normalizedImage(rows, p);
        case MatchingCost::Census: return censusImage(rows, p);
    }
    return rows;
}

// 1 where any channel is >= level (compared as double), else 0; CV_8UC1.
template <class T>
void clippedPixelsT(const cv::Mat& src, double level, cv::Mat& out) {
    const int cn = src.channels();
    for (int y = 0; y < src.rows; ++y) {
        const T* in = src.ptr<T>(y);
        uchar* o = out.ptr<uchar>(y);
        for (int x = 0; x < src.cols; ++x) {
            uchar c = 0;
            for (int k = 0; k < cn; ++k) c |= static_cast<double>(in[x * cn + k]) >= level;
            o[x] = c;
        }
    }
}
inline cv::Mat clippedPixels(const cv::Mat& src, double level) {
    cv::Mat out(src.size(), CV_8UC1);
    switch (src.depth()) {
        case CV_8U: clippedPixelsT<uchar>(src, level, out); break;
        case CV_16U: clippedPixelsT<ushort>(src, level, out); break;
        default: clippedPixelsT<float>(src, level, out); break;
    }
    return out;
}

// Under end_at_saturation, the effective radius of every pixel of `rows`:
// 0 where a channel is >= the level, else min(n, i - 1) for the first i >= 1
// with L_i or R_i saturated (n the border's radius, DPS.md). CV_32SC1. Empty when
// the option is off.
inline cv::Mat saturationRadius(const cv::Mat& rows, const SymmetryParams& p) {
    if (!p.endAtSaturation) return cv::Mat();
    const int W = rows.cols;
    cv::Mat sat1 = clippedPixels(rows, p.saturationLevel);
    const bool wrap = p.border == Border::Wrap;
    const int far = INT_MAX / 4;  // no saturated pixel on that side
    cv::Mat out(rows.size(), CV_32SC1);
    cv::parallel_for_(cv::Range(0, rows.rows), [&](const cv::Range& range) {
        std::vector<int> left(static_cast<size_t>(W)), right(static_cast<size_t>(W));
        for (int y = range.start; y < range.end; ++y) {
            const uchar* s = sat1.ptr<uchar>(y);
            int* n = out.ptr<int>(y);
            auto border = [&](int x) {
                return wrap ? std::min(p.maxRadius, W / 2) : std::min({p.maxRadius, x, W - 1 - x});
            };
            if (std::find(s, s + W, 1) == s + W) {  // nothing clipped: the border's radius
                for (int x = 0; x < W; ++x) n[x] = border(x);
                continue;
            }
            // left[x]: the smallest i >= 1 with s[x - i] (modulo W under wrap); far if none
            int last = far;  // distance from x to the last clipped pixel before it
            for (int pass = wrap ? 0 : 1; pass < 2; ++pass)
                for (int x = 0; x < W; ++x) {
                    last = std::min(last + 1, far);
                    left[static_cast<size_t>(x)] = last;
                    last = s[x] ? 0 : last;
                }
            last = far;
            for (int pass = wrap ? 0 : 1; pass < 2; ++pass)
                for (int x = W - 1; x >= 0; --x) {
                    last = std::min(last + 1, far);
                    right[static_cast<size_t>(x)] = last;
                    last = s[x] ? 0 : last;
                }
            for (int x = 0; x < W; ++x) {
                const int cut = std::min(left[static_cast<size_t>(x)], right[static_cast<size_t>(x)]) - 1;
                n[x] = s[x] ? 0 : std::min(border(x), cut);
            }
        }
    });
    return out;
}

}  // namespace detail
}  // namespace dpsym

#endif
