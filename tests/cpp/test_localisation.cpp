// Unit tests of the place map (dpsym/localisation.hpp, docs/localisation.md):
// the descriptor against plain band sums, scores and shifts against a
// plain-loop O(W^2) circular correlation and Fourier signature written from
// the documented definitions, the heading of rolled descriptors (whole and
// fractional columns, across the seam), the coarse ranking, save/load and
// bad input.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds localisation.hpp

#include "test_util.hpp"

#include <cmath>
#include <algorithm>
#include <array>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using dpsym::LocalisationParams;
using dpsym::PlaceDescriptor;
using dpsym::PlaceMap;
using dpsym::PlaceMatch;
using dpsym::PlacePose;
using dpsym_test::expectCvError;

const double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------- references

// Zero mean per row, unit Frobenius norm.
std::vector<std::vector<double>> refNormalise(const cv::Mat& d) {
    std::vector<std::vector<double>> out(d.rows, std::vector<double>(d.cols));
    double ss = 0;
    for (int r = 0; r < d.rows; ++r) {
        double mean = 0;
        for (int x = 0; x < d.cols; ++x) mean += d.at<double>(r, x);
        mean /= d.cols;
        for (int x = 0; x < d.cols; ++x) {
            out[r][x] = d.at<double>(r, x) - mean;
            ss += out[r][x] * out[r][x];
        }
    }
    for (auto& row : out)
        for (double& v : row) v = ss > 0 ? v / std::sqrt(ss) : 0.0;
    return out;
}

// c(s) = sum_b sum_x q_b(x) m_b((x - s) mod W), s = 0..W-1.
std::vector<double> refCorrelation(const cv::Mat& q, const cv::Mat& m) {
    const auto a = refNormalise(q), b = refNormalise(m);
    const int W = q.cols;
    std::vector<double> c(W, 0.0);
    for (int s = 0; s < W; ++s)
        for (size_t r = 0; r < a.size(); ++r)
            for (int x = 0; x < W; ++x) c[s] += a[r][x] * b[r][((x - s) % W + W) % W];
    return c;
}

struct RefResult {
    double score, shift;
};

// The peak (first of the largest), parabolic offset, shift wrapped to [-W/2, W/2).
RefResult refCorrelate(const cv::Mat& q, const cv::Mat& m) {
    const std::vector<double> c = refCorrelation(q, m);
    const int W = q.cols;
    int d = 0;
    for (int x = 1; x < W; ++x)
        if (c[x] > c[d]) d = x;
    const double a = c[(d + W - 1) % W], b = c[d], e = c[(d + 1) % W];
    const double den = a - 2 * b + e;
    double s = d + (den < 0 ? 0.5 * (a - e) / den : 0.0);
    while (s >= W / 2.0) s -= W;
    while (s < -W / 2.0) s += W;
    return {b, s};
}

std::complex<double> refDft(const cv::Mat& d, int row, int k) {
    std::complex<double> z = 0;
    for (int x = 0; x < d.cols; ++x) z += d.at<double>(row, x) * std::polar(1.0, -2 * kPi * k * x / d.cols);
    return z;
}

RefResult refFourier(const cv::Mat& q, const cv::Mat& m, int K) {
    double l1 = 0;
    std::complex<double> z1 = 0;
    for (int b = 0; b < q.rows; ++b) {
        for (int k = 0; k < K; ++k) l1 += std::abs(std::abs(refDft(q, b, k)) - std::abs(refDft(m, b, k)));
        z1 += refDft(q, b, 1) * std::conj(refDft(m, b, 1));
    }
    double s = -std::arg(z1) * q.cols / (2 * kPi);
    while (s >= q.cols / 2.0) s -= q.cols;
    while (s < -q.cols / 2.0) s += q.cols;
    return {-l1 / q.cols, s};
}

// ---------------------------------------------------------------- helpers

// A smooth random periodic descriptor: a few harmonics per band, so that a
// fractional roll (by the DFT shift theorem) is exact.
cv::Mat randomDescriptor(cv::RNG& rng, int bands, int W, int harmonics = 12) {
    cv::Mat d(bands, W, CV_64F, cv::Scalar(0));
    for (int b = 0; b < bands; ++b)
        for (int h = 1; h <= harmonics; ++h) {
            const double amp = rng.uniform(0.2, 1.0) / h, ph = rng.uniform(0.0, 2 * kPi);
            for (int x = 0; x < W; ++x) d.at<double>(b, x) += amp * std::cos(2 * kPi * h * x / W + ph);
        }
    return d + 5.0;
}

// d rolled by s columns (any real s): out(x) = d(x - s), band-limited interpolation.
cv::Mat rolled(const cv::Mat& d, double s) {
    cv::Mat F, out;
    cv::dft(d, F, cv::DFT_ROWS | cv::DFT_COMPLEX_OUTPUT);
    const int W = d.cols;
    for (int b = 0; b < d.rows; ++b)
        for (int k = 0; k < W; ++k) {
            const int kk = k <= W / 2 ? k : k - W;
            std::complex<double> z(F.at<cv::Vec2d>(b, k)[0], F.at<cv::Vec2d>(b, k)[1]);
            z *= std::polar(1.0, -2 * kPi * kk * s / W);
            F.at<cv::Vec2d>(b, k) = cv::Vec2d(z.real(), z.imag());
        }
    cv::dft(F, out, cv::DFT_INVERSE | cv::DFT_ROWS | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    return out;
}

cv::Mat rolledWhole(const cv::Mat& d, int s) {
    cv::Mat out(d.size(), CV_64F);
    const int W = d.cols;
    for (int b = 0; b < d.rows; ++b)
        for (int x = 0; x < W; ++x) out.at<double>(b, x) = d.at<double>(b, ((x - s) % W + W) % W);
    return out;
}

LocalisationParams params(PlaceDescriptor d, int bands = 1, int candidates = 0) {
    LocalisationParams p;
    p.descriptor = d;
    p.bands = bands;
    p.candidates = candidates;
    return p;
}

std::string tempPath(const char* name) { return testing::TempDir() + name; }

// ---------------------------------------------------------------- descriptor

TEST(PlaceDescriptor, BandSumsAndMeans) {
    cv::RNG rng(3);
    cv::Mat img(10, 7, CV_16U);
    rng.fill(img, cv::RNG::UNIFORM, 0, 1000);
    for (int B : {1, 3, 10}) {
        for (PlaceDescriptor kind : {PlaceDescriptor::Axes, PlaceDescriptor::ColumnMeans}) {
            cv::Mat d;
            dpsym::placeDescriptor(img, d, params(kind, B));
            ASSERT_EQ(d.rows, B);
            ASSERT_EQ(d.cols, 7);
            ASSERT_EQ(d.type(), CV_64F);
            for (int b = 0; b < B; ++b) {
                const int r0 = b * 10 / B, r1 = (b + 1) * 10 / B;
                for (int x = 0; x < 7; ++x) {
                    double s = 0;
                    for (int y = r0; y < r1; ++y) s += img.at<unsigned short>(y, x);
                    if (kind == PlaceDescriptor::ColumnMeans) s /= (r1 - r0);
                    EXPECT_EQ(d.at<double>(b, x), s) << B << " " << b << " " << x;
                }
            }
        }
    }
    cv::Mat d;
    expectCvError([&] { dpsym::placeDescriptor(img, d, params(PlaceDescriptor::Axes, 11)); },
                  cv::Error::StsBadSize, "bands = 11");
    expectCvError([&] { dpsym::placeDescriptor(cv::Mat(4, 4, CV_64F), d, params(PlaceDescriptor::Axes)); },
                  {cv::Error::StsUnsupportedFormat}, {"image"}, "float64 image");
}

// The multi-cue descriptor by its definition: S band sums and grey band means,
// each row less its mean, scaled to norm sqrt(w/B) and sqrt((1-w)/B).
cv::Mat refMulti(const cv::Mat& S, const cv::Mat& G, int B, double w) {
    cv::Mat out(2 * B, S.cols, CV_64F);
    for (int r = 0; r < 2 * B; ++r) {
        const cv::Mat& img = r < B ? S : G;
        const int b = r % B, r0 = b * img.rows / B, r1 = (b + 1) * img.rows / B;
        std::vector<double> v(S.cols, 0.0);
        for (int x = 0; x < S.cols; ++x) {
            for (int y = r0; y < r1; ++y) v[x] += img.at<float>(y, x);
            if (r >= B) v[x] /= (r1 - r0);
        }
        double mean = 0, ss = 0;
        for (double x : v) mean += x / S.cols;
        for (double& x : v) ss += (x - mean) * (x - mean);
        for (int x = 0; x < S.cols; ++x)
            out.at<double>(r, x) = ss > 0 ? (v[x] - mean) / std::sqrt(ss) * std::sqrt((r < B ? w : 1 - w) / B) : 0.0;
    }
    return out;
}

// the normalised circular correlation of two rows at shift s
double refRowCorrelation(const cv::Mat& a, const cv::Mat& b, int s) {
    const int W = a.cols;
    double ma = 0, mb = 0;
    for (int x = 0; x < W; ++x) ma += a.at<double>(x) / W, mb += b.at<double>(x) / W;
    double c = 0, na = 0, nb = 0;
    for (int x = 0; x < W; ++x) {
        const double u = a.at<double>(x) - ma, v = b.at<double>(((x - s) % W + W) % W) - mb;
        c += u * v;
        na += u * u;
        nb += (b.at<double>(x) - mb) * (b.at<double>(x) - mb);
    }
    return c / std::sqrt(na * nb);
}

TEST(PlaceDescriptor, MultiIsBothCuesAtTheirWeights) {
    cv::RNG rng(5);
    for (double w : {0.0, 0.3, 0.5, 1.0}) {
        for (int B : {1, 2, 4}) {
            cv::Mat S(12, 40, CV_32F), G(12, 40, CV_32F);
            rng.fill(S, cv::RNG::UNIFORM, 0.0, 50.0);
            rng.fill(G, cv::RNG::UNIFORM, 0.0, 255.0);
            LocalisationParams p = params(PlaceDescriptor::Multi, B);
            p.symmetryWeight = w;
            cv::Mat d;
            dpsym::placeDescriptor(S, G, d, p);
            ASSERT_EQ(d.size(), cv::Size(40, 2 * B));
            EXPECT_EQ(dpsym::descriptorRows(p), 2 * B);
            const cv::Mat want = refMulti(S, G, B, w);
            EXPECT_LT(cv::norm(d, want, cv::NORM_INF), 1e-13) << w << " " << B;
            // a cue's scale does not matter: S x 1024 (a larger radius, more rows) gives the same descriptor
            cv::Mat d2;
            dpsym::placeDescriptor(S * 1024, G, d2, p);
            EXPECT_LT(cv::norm(d, d2, cv::NORM_INF), 1e-13);
        }
    }
}

TEST(PlaceMap, MultiScoresAreTheWeightedMeanOfTheBandCorrelations) {
    cv::RNG rng(9);
    const int B = 2, W = 36;
    const double w = 0.3;
    LocalisationParams p = params(PlaceDescriptor::Multi, B);
    p.symmetryWeight = w;
    auto map = PlaceMap::create(p);
    std::vector<cv::Mat> placesS, placesG;
    for (int i = 0; i < 4; ++i) {
        cv::Mat S(8, W, CV_32F), G(8, W, CV_32F), d;
        rng.fill(S, cv::RNG::UNIFORM, 0.0, 30.0);
        rng.fill(G, cv::RNG::UNIFORM, 0.0, 255.0);
        dpsym::placeDescriptor(S, G, d, p);
        map->add(d, "p" + std::to_string(i));
        placesS.push_back(S);
        placesG.push_back(G);
    }
    cv::Mat qS(8, W, CV_32F), qG(8, W, CV_32F), q;
    rng.fill(qS, cv::RNG::UNIFORM, 0.0, 30.0);
    rng.fill(qG, cv::RNG::UNIFORM, 0.0, 255.0);
    dpsym::placeDescriptor(qS, qG, q, p);
    cv::Mat score, shift;
    map->scores(q, score, shift);
    LocalisationParams sums = params(PlaceDescriptor::Symmetry, B), means = params(PlaceDescriptor::ColumnMeans, B);
    cv::Mat aS, aG;
    dpsym::placeDescriptor(qS, aS, sums);
    dpsym::placeDescriptor(qG, aG, means);
    for (int i = 0; i < 4; ++i) {
        cv::Mat bS, bG;
        dpsym::placeDescriptor(placesS[i], bS, sums);
        dpsym::placeDescriptor(placesG[i], bG, means);
        double best = -2;
        for (int s = 0; s < W; ++s) {
            double c = 0;
            for (int b = 0; b < B; ++b)
                c += w / B * refRowCorrelation(aS.row(b), bS.row(b), s) +
                     (1 - w) / B * refRowCorrelation(aG.row(b), bG.row(b), s);
            best = std::max(best, c);
        }
        EXPECT_NEAR(score.at<double>(i), best, 1e-12) << i;
    }
    // a rolled copy of a place is that place, at its shift
    cv::Mat rS, rG, r;
    cv::hconcat(placesS[2].colRange(W - 5, W), placesS[2].colRange(0, W - 5), rS);
    cv::hconcat(placesG[2].colRange(W - 5, W), placesG[2].colRange(0, W - 5), rG);
    dpsym::placeDescriptor(rS, rG, r, p);
    const std::vector<PlaceMatch> m = map->locate(r, 1);
    EXPECT_EQ(m[0].index, 2);
    EXPECT_NEAR(m[0].score, 1.0, 1e-12);
    EXPECT_NEAR(m[0].shift, 5.0, 1e-9);
    // saved and loaded: 2B rows a place, the weight kept
    const std::string path = tempPath("dpsym_multi_map.yml");
    map->save(path);
    auto back = PlaceMap::load(path);
    EXPECT_EQ(back->getParams().descriptor, PlaceDescriptor::Multi);
    EXPECT_EQ(back->getParams().symmetryWeight, 0.3);
    EXPECT_EQ(cv::norm(back->descriptor(1), map->descriptor(1), cv::NORM_INF), 0.0);
    std::remove(path.c_str());
}

TEST(PlaceDescriptor, MultiErrorsNameWhatIsWrong) {
    cv::Mat S(8, 20, CV_32F, cv::Scalar(1)), G(8, 20, CV_32F, cv::Scalar(2)), d;
    expectCvError([&] { dpsym::placeDescriptor(S, d, params(PlaceDescriptor::Multi, 2)); }, cv::Error::StsBadArg,
                  "the multi descriptor is made of S and the grey panorama");
    expectCvError([&] { dpsym::placeDescriptor(S, G, d, params(PlaceDescriptor::Symmetry, 2)); },
                  cv::Error::StsBadArg, "placeDescriptor(symmetry, grey, ...) makes the multi descriptor");
    expectCvError([&] { dpsym::placeDescriptor(S, G.colRange(0, 19), d, params(PlaceDescriptor::Multi, 2)); },
                  cv::Error::StsUnmatchedSizes, "symmetry is 20x8 and grey 19x8");
    LocalisationParams p = params(PlaceDescriptor::Multi, 2);
    p.symmetryWeight = 1.5;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "symmetry_weight must be in [0, 1]");
    // a multi map takes 2 x bands rows only
    auto map = PlaceMap::create(params(PlaceDescriptor::Multi, 2));
    expectCvError([&] { map->add(cv::Mat(2, 20, CV_64F, cv::Scalar(0)), "x"); }, cv::Error::StsBadSize,
                  "descriptor has 2 rows: this map's descriptors have 2 x bands (multi) = 4 rows");
    // flat bands are zeros, not NaN
    dpsym::placeDescriptor(S, G, d, params(PlaceDescriptor::Multi, 2));
    EXPECT_EQ(cv::countNonZero(d != 0), 0);
}

// The three-cue descriptor (symmetry_cue both) by its definition: H band
// sums, S band sums, grey band means, each row less its mean, at the norms
// sqrt(w a / B), sqrt(w (1 - a) / B), sqrt((1 - w) / B).
cv::Mat refMulti3(const cv::Mat& H, const cv::Mat& S, const cv::Mat& G, int B, double w, double a) {
    cv::Mat out(3 * B, S.cols, CV_64F);
    const cv::Mat* imgs[3] = {&H, &S, &G};
    const double share[3] = {w * a, w * (1 - a), 1 - w};
    for (int r = 0; r < 3 * B; ++r) {
        const cv::Mat& img = *imgs[r / B];
        const int b = r % B, r0 = b * img.rows / B, r1 = (b + 1) * img.rows / B;
        std::vector<double> v(S.cols, 0.0);
        for (int x = 0; x < S.cols; ++x) {
            for (int y = r0; y < r1; ++y) v[x] += img.at<float>(y, x);
            if (r >= 2 * B) v[x] /= (r1 - r0);
        }
        double mean = 0, ss = 0;
        for (double x : v) mean += x / S.cols;
        for (double& x : v) ss += (x - mean) * (x - mean);
        for (int x = 0; x < S.cols; ++x)
            out.at<double>(r, x) = ss > 0 ? (v[x] - mean) / std::sqrt(ss) * std::sqrt(share[r / B] / B) : 0.0;
    }
    return out;
}

TEST(PlaceDescriptor, BothCuesAreHThenSThenGreyAtTheirShares) {
    cv::RNG rng(15);
    for (double w : {0.0, 0.4, 0.9, 1.0}) {
        for (double a : {0.0, 0.5, 0.9, 1.0}) {
            for (int B : {1, 3, 4}) {
                cv::Mat H(12, 30, CV_32F), S(12, 30, CV_32F), G(12, 30, CV_32F);
                rng.fill(H, cv::RNG::UNIFORM, 0.0, 90.0);
                rng.fill(S, cv::RNG::UNIFORM, 0.0, 50.0);
                rng.fill(G, cv::RNG::UNIFORM, 0.0, 255.0);
                LocalisationParams p = params(PlaceDescriptor::Multi, B);
                p.symmetryCue = dpsym::MultiCue::Both;
                p.symmetryWeight = w;
                p.axesShare = a;
                cv::Mat d;
                dpsym::placeDescriptor(H, S, G, d, p);
                ASSERT_EQ(d.size(), cv::Size(30, 3 * B));
                EXPECT_EQ(dpsym::descriptorRows(p), 3 * B);
                EXPECT_LT(cv::norm(d, refMulti3(H, S, G, B, w, a), cv::NORM_INF), 1e-13) << w << " " << a << " " << B;
            }
        }
    }
}

TEST(PlaceDescriptor, TheFourImageOverloadGivesTheTwoCueDescriptorsToo) {
    // symmetry_cue symmetry / axes through the general overload: what the two-image one gives, the unused image
    // ignored (empty or not)
    cv::RNG rng(16);
    cv::Mat H(10, 24, CV_32F), S(10, 24, CV_32F), G(10, 24, CV_32F);
    rng.fill(H, cv::RNG::UNIFORM, 0.0, 90.0);
    rng.fill(S, cv::RNG::UNIFORM, 0.0, 50.0);
    rng.fill(G, cv::RNG::UNIFORM, 0.0, 255.0);
    LocalisationParams p = params(PlaceDescriptor::Multi, 2);
    p.symmetryWeight = 0.3;
    cv::Mat d4, d4empty, d2;
    dpsym::placeDescriptor(H, S, G, d4, p);
    dpsym::placeDescriptor(cv::noArray(), S, G, d4empty, p);
    EXPECT_LT(cv::norm(d4, refMulti(S, G, 2, 0.3), cv::NORM_INF), 1e-13);
    EXPECT_EQ(cv::norm(d4, d4empty, cv::NORM_INF), 0.0);
    p.symmetryCue = dpsym::MultiCue::Axes;
    dpsym::placeDescriptor(H, S, G, d4, p);
    dpsym::placeDescriptor(H, G, d2, p);
    EXPECT_LT(cv::norm(d4, refMulti(H, G, 2, 0.3), cv::NORM_INF), 1e-13);
    EXPECT_EQ(cv::norm(d4, d2, cv::NORM_INF), 0.0);
}

TEST(PlaceMap, BothCuesScoreTheWeightedMeanOfTheirBandCorrelations) {
    cv::RNG rng(17);
    const int B = 2, W = 30;
    const double w = 0.8, a = 0.7;
    LocalisationParams p = params(PlaceDescriptor::Multi, B);
    p.symmetryCue = dpsym::MultiCue::Both;
    p.symmetryWeight = w;
    p.axesShare = a;
    auto map = PlaceMap::create(p);
    std::vector<std::array<cv::Mat, 3>> places;
    auto random3 = [&] {
        std::array<cv::Mat, 3> m = {cv::Mat(6, W, CV_32F), cv::Mat(6, W, CV_32F), cv::Mat(6, W, CV_32F)};
        rng.fill(m[0], cv::RNG::UNIFORM, 0.0, 90.0);
        rng.fill(m[1], cv::RNG::UNIFORM, 0.0, 30.0);
        rng.fill(m[2], cv::RNG::UNIFORM, 0.0, 255.0);
        return m;
    };
    for (int i = 0; i < 3; ++i) {
        places.push_back(random3());
        cv::Mat d;
        dpsym::placeDescriptor(places[i][0], places[i][1], places[i][2], d, p);
        map->add(d, "p" + std::to_string(i));
    }
    const std::array<cv::Mat, 3> q = random3();
    cv::Mat qd, score, shift;
    dpsym::placeDescriptor(q[0], q[1], q[2], qd, p);
    map->scores(qd, score, shift);
    LocalisationParams sums = params(PlaceDescriptor::Symmetry, B), means = params(PlaceDescriptor::ColumnMeans, B);
    const double share[3] = {w * a, w * (1 - a), 1 - w};
    for (int i = 0; i < 3; ++i) {
        cv::Mat qa[3], pa[3];
        for (int c = 0; c < 3; ++c) {
            dpsym::placeDescriptor(q[c], qa[c], c < 2 ? sums : means);
            dpsym::placeDescriptor(places[i][c], pa[c], c < 2 ? sums : means);
        }
        double best = -2;
        for (int s = 0; s < W; ++s) {
            double c = 0;
            for (int k = 0; k < 3; ++k)
                for (int b = 0; b < B; ++b) c += share[k] / B * refRowCorrelation(qa[k].row(b), pa[k].row(b), s);
            best = std::max(best, c);
        }
        EXPECT_NEAR(score.at<double>(i), best, 1e-12) << i;
    }
    // saved and loaded, the cue and the share come back
    const std::string path = tempPath("dpsym_both_cues.yml");
    map->save(path);
    auto back = PlaceMap::load(path);
    std::remove(path.c_str());
    EXPECT_EQ(back->getParams().symmetryCue, dpsym::MultiCue::Both);
    EXPECT_EQ(back->getParams().axesShare, a);
    cv::Mat score2, shift2;
    back->scores(qd, score2, shift2);
    EXPECT_EQ(cv::norm(score, score2, cv::NORM_INF), 0.0);
}

TEST(PlaceDescriptor, BothCuesErrorsNameWhatIsWrong) {
    cv::Mat H(8, 20, CV_32F, cv::Scalar(1)), S(8, 20, CV_32F, cv::Scalar(1)), G(8, 20, CV_32F, cv::Scalar(2)), d;
    LocalisationParams p = params(PlaceDescriptor::Multi, 2);
    p.symmetryCue = dpsym::MultiCue::Both;
    expectCvError([&] { dpsym::placeDescriptor(S, G, d, p); }, cv::Error::StsBadArg,
                  "symmetry_cue both takes H and S: placeDescriptor(axes, symmetry, grey");
    expectCvError([&] { dpsym::placeDescriptor(cv::noArray(), S, G, d, p); }, {cv::Error::StsBadArg},
                  {"axes"}, "empty");
    expectCvError([&] { dpsym::placeDescriptor(H.colRange(0, 19), S, G, d, p); }, cv::Error::StsUnmatchedSizes,
                  "axes is 19x8 and grey 20x8");
    expectCvError([&] { dpsym::placeDescriptor(H, S.rowRange(0, 7), G, d, p); }, cv::Error::StsUnmatchedSizes,
                  "symmetry is 20x7 and grey 20x8");
    expectCvError([&] { dpsym::placeDescriptor(H, S, G, d, params(PlaceDescriptor::Axes, 2)); },
                  cv::Error::StsBadArg, "placeDescriptor(axes, symmetry, grey, ...) makes the multi descriptor");
    p.axesShare = -0.01;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "axes_share must be in [0, 1]");
    p.axesShare = 0.5;
    auto map = PlaceMap::create(p);
    expectCvError([&] { map->add(cv::Mat(4, 20, CV_64F, cv::Scalar(0)), "x"); }, cv::Error::StsBadSize,
                  "descriptor has 4 rows: this map's descriptors have 3 x bands (multi, both cues) = 6 rows");
}

// ---------------------------------------------------------------- scores

TEST(PlaceMap, ScoresMatchPlainCorrelation) {
    cv::RNG rng(11);
    for (int W : {16, 17, 64}) {
        for (int B : {1, 3}) {
            auto map = PlaceMap::create(params(PlaceDescriptor::Symmetry, B));
            std::vector<cv::Mat> places;
            for (int i = 0; i < 6; ++i) {
                cv::Mat d(B, W, CV_64F);
                rng.fill(d, cv::RNG::UNIFORM, -3.0, 7.0);
                places.push_back(d);
                EXPECT_EQ(map->add(d, "p" + std::to_string(i)), i);
            }
            cv::Mat q(B, W, CV_64F);
            rng.fill(q, cv::RNG::UNIFORM, -3.0, 7.0);
            cv::Mat score, shift;
            map->scores(q, score, shift);
            for (int i = 0; i < 6; ++i) {
                const RefResult r = refCorrelate(q, places[i]);
                EXPECT_NEAR(score.at<double>(i), r.score, 1e-12) << W << " " << B << " " << i;
                EXPECT_NEAR(shift.at<double>(i), r.shift, 1e-9) << W << " " << B << " " << i;
            }
            // locate ranks by score, ties to the smaller index
            const std::vector<PlaceMatch> m = map->locate(q, 10);
            ASSERT_EQ(m.size(), 6u);
            for (size_t j = 1; j < m.size(); ++j) EXPECT_GE(m[j - 1].score, m[j].score);
            for (const PlaceMatch& x : m) {
                EXPECT_EQ(x.label, "p" + std::to_string(x.index));
                EXPECT_DOUBLE_EQ(x.score, score.at<double>(x.index));
            }
        }
    }
}

TEST(PlaceMap, FourierMatchesPlainDft) {
    cv::RNG rng(5);
    const int W = 40, B = 2, K = 7;
    LocalisationParams p = params(PlaceDescriptor::Fourier, B);
    p.fourierCoefficients = K;
    auto map = PlaceMap::create(p);
    std::vector<cv::Mat> places;
    for (int i = 0; i < 5; ++i) {
        places.push_back(randomDescriptor(rng, B, W));
        map->add(places.back(), "f");
    }
    const cv::Mat q = rolled(places[2], 3.4);
    cv::Mat score, shift;
    map->scores(q, score, shift);
    for (int i = 0; i < 5; ++i) {
        const RefResult r = refFourier(q, places[i], K);
        EXPECT_NEAR(score.at<double>(i), r.score, 1e-9 * (1 + std::abs(r.score)));
        EXPECT_NEAR(shift.at<double>(i), r.shift, 1e-9);
    }
    const std::vector<PlaceMatch> m = map->locate(q, 1);
    EXPECT_EQ(m[0].index, 2);
    EXPECT_NEAR(m[0].shift, 3.4, 1e-9);  // a pure roll: the first harmonic's phase is exact
}

// ---------------------------------------------------------------- heading

TEST(PlaceMap, WholeColumnRollsGiveTheirShiftAndHeading) {
    cv::RNG rng(7);
    const int W = 360;
    for (PlaceDescriptor kind : {PlaceDescriptor::Axes, PlaceDescriptor::Symmetry, PlaceDescriptor::ColumnMeans,
                                 PlaceDescriptor::Fourier}) {
        auto map = PlaceMap::create(params(kind, 2, 4));
        std::vector<cv::Mat> places;
        for (int i = 0; i < 8; ++i) {
            cv::Mat d(2, W, CV_64F);
            rng.fill(d, cv::RNG::UNIFORM, 0.0, 10.0);
            places.push_back(d);
            map->add(d, "place" + std::to_string(i), PlacePose{double(i), -double(i), 10.0 * i});
        }
        // the seam: shifts near +-W/2, and rolls that move columns across column 0
        for (int s : {0, 1, -1, 5, 90, -90, 179, -180, 177, -177}) {
            const int i = (s + 400) % 8;
            const std::vector<PlaceMatch> m = map->locate(rolledWhole(places[i], s), 3);
            ASSERT_FALSE(m.empty());
            EXPECT_EQ(m[0].index, i) << dpsym::detail::enumName(dpsym::detail::kPlaceDescriptorNames, kind);
            if (kind == PlaceDescriptor::Fourier) {  // white-ish noise is not a pure first harmonic
                EXPECT_NEAR(m[0].shift, s, 1e-6);
            } else {
                EXPECT_NEAR(m[0].score, 1.0, 1e-12);
                EXPECT_NEAR(m[0].shift, s, 1e-9);
            }
            EXPECT_NEAR(m[0].heading, dpsym::wrapBearing(-s * 360.0 / W), 1e-6);
            ASSERT_TRUE(m[0].pose.has_value());
            EXPECT_EQ(m[0].pose->heading, 10.0 * i);
        }
    }
}

TEST(ShiftHeading, WrappedMinusShiftInDegreesAndErrors) {
    EXPECT_EQ(dpsym::shiftHeading(0.0, 360), 0.0);
    EXPECT_EQ(dpsym::shiftHeading(90.0, 360), -90.0);
    EXPECT_EQ(dpsym::shiftHeading(-90.0, 360), 90.0);
    EXPECT_EQ(dpsym::shiftHeading(180.0, 360), -180.0);   // -180 is in [-180, 180), +180 is not
    EXPECT_EQ(dpsym::shiftHeading(-180.0, 360), -180.0);
    EXPECT_EQ(dpsym::shiftHeading(1.0, 4), -90.0);
    EXPECT_EQ(dpsym::shiftHeading(1000.5, 10), -18.0);  // -36018 = -100 * 360 - 18
    EXPECT_THROW(dpsym::shiftHeading(1.0, 0), cv::Exception);
    EXPECT_THROW(dpsym::shiftHeading(std::nan(""), 8), cv::Exception);
    EXPECT_THROW(dpsym::shiftHeading(INFINITY, 8), cv::Exception);
}

TEST(PlaceMap, FractionalRollsWithinATenthOfAColumn) {
    cv::RNG rng(9);
    const int W = 256;
    auto map = PlaceMap::create(params(PlaceDescriptor::Axes, 1));
    std::vector<cv::Mat> places;
    for (int i = 0; i < 4; ++i) {
        places.push_back(randomDescriptor(rng, 1, W, 6));
        map->add(places.back(), "p");
    }
    // the parabola's vertex is within 0.1 column of the true fractional peak
    // for these smooth descriptors (measured worst case 0.03)
    for (double s : {0.25, 0.5, -0.5, 10.3, -127.6, 127.4, -0.9}) {
        const std::vector<PlaceMatch> m = map->locate(rolled(places[1], s), 1);
        EXPECT_EQ(m[0].index, 1);
        double err = std::fabs(m[0].shift - s);
        err = std::min(err, W - err);
        EXPECT_LT(err, 0.1) << s;
    }
}

// ---------------------------------------------------------------- coarse ranking

TEST(PlaceMap, CoarseRankingKeepsTheTrueMatchAndIsABound) {
    cv::RNG rng(13);
    const int W = 128;
    auto exact = PlaceMap::create(params(PlaceDescriptor::Axes, 1, 0));
    auto fast = PlaceMap::create(params(PlaceDescriptor::Axes, 1, 8));
    std::vector<cv::Mat> places;
    for (int i = 0; i < 200; ++i) {
        places.push_back(randomDescriptor(rng, 1, W));
        exact->add(places.back(), "p");
        fast->add(places.back(), "p");
    }
    for (int i : {0, 57, 199}) {
        cv::Mat noise(1, W, CV_64F);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.05);
        const cv::Mat q = rolledWhole(places[i], 33) + noise;
        const auto a = exact->locate(q, 3), b = fast->locate(q, 3);
        ASSERT_EQ(b.size(), 3u);
        EXPECT_EQ(a[0].index, i);
        EXPECT_EQ(b[0].index, i);
        EXPECT_EQ(a[0].score, b[0].score);
        EXPECT_EQ(a[0].shift, b[0].shift);
    }
    // the coarse rows bound W times the correlation at every shift (spiky
    // descriptors, most of their energy beyond the coefficients compared)
    for (int W2 : {50, 64, 300}) {
        for (int t = 0; t < 20; ++t) {
            cv::Mat a(2, W2, CV_64F, cv::Scalar(0)), b(2, W2, CV_64F, cv::Scalar(0));
            for (int j = 0; j < 30; ++j) {
                a.at<double>(j % 2, rng.uniform(0, W2)) += rng.uniform(0.0, 5.0);
                b.at<double>(j % 2, rng.uniform(0, W2)) += rng.uniform(0.0, 5.0);
            }
            const std::vector<double> c = refCorrelation(a, b);
            const double best = *std::max_element(c.begin(), c.end());
            const int L = dpsym::detail::coarseLength(W2);
            std::vector<float> ra(2 * L), rb(2 * L);
            for (int band = 0; band < 2; ++band) {
                cv::Mat fa, fb, na(1, W2, CV_64F), nb(1, W2, CV_64F);
                const auto an = refNormalise(a), bn = refNormalise(b);
                for (int x = 0; x < W2; ++x) {
                    na.at<double>(x) = an[band][x];
                    nb.at<double>(x) = bn[band][x];
                }
                cv::dft(na, fa);
                cv::dft(nb, fb);
                dpsym::detail::coarseRow(fa.ptr<double>(), W2, ra.data() + band * L);
                dpsym::detail::coarseRow(fb.ptr<double>(), W2, rb.data() + band * L);
            }
            double dot = 0;
            for (int j = 0; j < 2 * L; ++j) dot += double(ra[j]) * rb[j];
            EXPECT_GE(dot / W2 + 1e-5, best) << W2 << " " << t;
        }
    }
    // fewer candidates than k: only the candidates come back
    auto few = PlaceMap::create(params(PlaceDescriptor::Axes, 1, 2));
    for (int i = 0; i < 5; ++i) few->add(places[i], "p");
    EXPECT_EQ(few->locate(places[0], 5).size(), 2u);
}

TEST(PlaceMap, ThePhaseBoundLiesBetweenTheCorrelationAndTheMagnitudeBound) {
    cv::RNG rng(23);
    for (int W : {17, 50, 64, 300}) {
        for (int B : {1, 3, 8}) {
            for (int t = 0; t < 10; ++t) {
                cv::Mat a = randomDescriptor(rng, B, W), b = randomDescriptor(rng, B, W);
                if (t % 2) b = rolledWhole(a, 1 + t) + 0.1 * b;  // near matches too
                const std::vector<double> c = refCorrelation(a, b);
                const double best = *std::max_element(c.begin(), c.end());
                cv::Mat fa, fb;
                cv::dft(dpsym::detail::normalisedDescriptor(a), fa, cv::DFT_ROWS);
                cv::dft(dpsym::detail::normalisedDescriptor(b), fb, cv::DFT_ROWS);
                const int L = dpsym::detail::coarseLength(W);
                std::vector<float> ra(B * L), rb(B * L);
                for (int r = 0; r < B; ++r) {
                    dpsym::detail::coarseRow(fa.ptr<double>(r), W, ra.data() + r * L);
                    dpsym::detail::coarseRow(fb.ptr<double>(r), W, rb.data() + r * L);
                }
                double magnitude = 0;
                for (int j = 0; j < B * L; ++j) magnitude += double(ra[j]) * rb[j];
                const double phase = dpsym::detail::phaseBound(fa.ptr<double>(), fa.step1(), fb.ptr<double>(),
                                                               fb.step1(), B, W, ra.data(), rb.data());
                EXPECT_GE(phase / W + 1e-5, best) << W << " " << B << " " << t;
                EXPECT_LE(phase, magnitude * (1 + 1e-6) + 1e-9) << W << " " << B << " " << t;
                if (B == 1) {
                    EXPECT_NEAR(phase, magnitude, 1e-5 * magnitude + 1e-9);
                }
            }
        }
    }
}

TEST(PlaceMap, TheCoarseBoundsAreTheDotProductsOnAnyNumberOfThreads) {
    // the coarse rows of a map above the size that splits across threads, rows of lengths that leave every
    // remainder of 16; against dot products in long double, and the same bits on one thread and on all
    cv::RNG rng(31);
    const int threads = cv::getNumThreads();
    for (int n : {1, 15, 16, 17, 34 * 3, 34 * 48}) {
        const int N = static_cast<int>(2 * dpsym::detail::kCoarseParallelValues) / n + 1;  // split across threads
        cv::Mat coarse(N, n, CV_32F), q(1, n, CV_32F);
        rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 2.0);
        rng.fill(q, cv::RNG::UNIFORM, 0.0, 2.0);
        std::vector<float> all(N), one(N);
        dpsym::detail::coarseBounds(coarse, q.ptr<float>(), all.data());
        cv::setNumThreads(1);
        dpsym::detail::coarseBounds(coarse, q.ptr<float>(), one.data());
        cv::setNumThreads(threads);
        for (int i = 0; i < N; ++i) {
            long double ref = 0;
            for (int j = 0; j < n; ++j) ref += static_cast<long double>(coarse.at<float>(i, j)) * q.at<float>(j);
            ASSERT_NEAR(all[i], static_cast<double>(ref), 1e-5 * static_cast<double>(ref)) << n << " " << i;
            ASSERT_EQ(all[i], one[i]) << n << " " << i;
        }
    }
}

TEST(PlaceMap, ScoresOfCandidatesOnOneThreadAndOnAllAreTheReference) {
    // 40 places of 8 rows of 300 columns: every candidate's products in one block of 96,000 values, split
    // across threads; the scores against the reference correlation, and the same bits on one thread
    cv::RNG rng(37);
    const int B = 8, W = 300, threads = cv::getNumThreads();
    ASSERT_GE(40.0 * B * W, dpsym::detail::kCorrelateParallelValues);
    auto map = PlaceMap::create(params(PlaceDescriptor::Symmetry, B, 0));
    std::vector<cv::Mat> places;
    for (int i = 0; i < 40; ++i) {
        places.push_back(randomDescriptor(rng, B, W));
        map->add(places.back(), "p");
    }
    const cv::Mat q = rolledWhole(places[17], 71) + 0.05 * randomDescriptor(rng, B, W);
    cv::Mat all, allShift, one, oneShift;
    map->scores(q, all, allShift);
    cv::setNumThreads(1);
    map->scores(q, one, oneShift);
    cv::setNumThreads(threads);
    for (int i = 0; i < 40; ++i) {
        const RefResult ref = refCorrelate(q, places[i]);
        EXPECT_NEAR(all.at<double>(i), ref.score, 1e-9) << i;
        EXPECT_NEAR(allShift.at<double>(i), ref.shift, 1e-6) << i;
        EXPECT_EQ(all.at<double>(i), one.at<double>(i)) << i;
        EXPECT_EQ(allShift.at<double>(i), oneShift.at<double>(i)) << i;
    }
    EXPECT_EQ(map->locate(q, 1)[0].index, 17);
}

TEST(PlaceMap, TheCandidatesOfSeveralRowsAreRankedByTheirCommonShift) {
    // decoys: every row of the true place rolled by its own amount, so each row's magnitudes, and the
    // magnitude bound, are the true place's; only the phases (one shift for every row) tell them apart
    cv::RNG rng(29);
    const int B = 6, W = 96;
    const cv::Mat truth = randomDescriptor(rng, B, W);
    auto exact = PlaceMap::create(params(PlaceDescriptor::Symmetry, B, 0));
    auto fast = PlaceMap::create(params(PlaceDescriptor::Symmetry, B, 2));  // a shortlist of 8 by magnitude
    for (int i = 0; i < 6; ++i) {
        cv::Mat decoy(B, W, CV_64F);
        for (int r = 0; r < B; ++r) rolledWhole(truth.row(r), rng.uniform(0, W)).copyTo(decoy.row(r));
        exact->add(decoy, "decoy");
        fast->add(decoy, "decoy");
    }
    exact->add(truth, "truth");  // index 6: after the decoys, which the magnitude bound ties with it
    fast->add(truth, "truth");
    for (int i = 0; i < 5; ++i) {
        const cv::Mat other = randomDescriptor(rng, B, W, 3);
        exact->add(other, "other");
        fast->add(other, "other");
    }
    const cv::Mat q = rolledWhole(truth, 40);
    const auto a = exact->locate(q, 1), b = fast->locate(q, 1);
    EXPECT_EQ(a[0].index, 6);
    EXPECT_EQ(b[0].index, 6);
    EXPECT_EQ(a[0].score, b[0].score);
    EXPECT_EQ(a[0].shift, b[0].shift);
}

// ---------------------------------------------------------------- files

TEST(PlaceMap, SaveLoadRoundTrip) {
    cv::RNG rng(17);
    for (PlaceDescriptor kind : {PlaceDescriptor::Symmetry, PlaceDescriptor::Fourier}) {
        LocalisationParams p = params(kind, 2, 3);
        p.fourierCoefficients = 5;
        auto map = PlaceMap::create(p);
        for (int i = 0; i < 6; ++i) {
            cv::Mat d(2, 50, CV_64F);
            rng.fill(d, cv::RNG::UNIFORM, -1.0, 1.0);
            if (i % 2)
                map->add(d, "room: " + std::to_string(i) + " \"quoted\"", PlacePose{0.1 * i, 1e-17, -179.5});
            else
                map->add(d, "");
        }
        for (const char* ext : {".yml", ".xml", ".json"}) {
            const std::string path = tempPath((std::string("map") + ext).c_str());
            map->save(path);
            auto back = PlaceMap::load(path);
            EXPECT_EQ(back->size(), 6);
            EXPECT_EQ(back->width(), 50);
            const LocalisationParams q = back->getParams();
            EXPECT_EQ(q.descriptor, kind);
            EXPECT_EQ(q.bands, 2);
            EXPECT_EQ(q.candidates, 3);
            EXPECT_EQ(q.fourierCoefficients, 5);
            for (int i = 0; i < 6; ++i) {
                EXPECT_EQ(back->label(i), map->label(i));
                EXPECT_EQ(cv::norm(back->descriptor(i), map->descriptor(i), cv::NORM_INF), 0.0);
                ASSERT_EQ(back->pose(i).has_value(), map->pose(i).has_value());
                if (map->pose(i)) {
                    EXPECT_EQ(back->pose(i)->x, map->pose(i)->x);
                    EXPECT_EQ(back->pose(i)->y, map->pose(i)->y);
                    EXPECT_EQ(back->pose(i)->heading, map->pose(i)->heading);
                }
            }
            const cv::Mat q0 = map->descriptor(3);
            const auto a = map->locate(q0, 6), b = back->locate(q0, 6);
            ASSERT_EQ(a.size(), b.size());
            for (size_t j = 0; j < a.size(); ++j) {
                EXPECT_EQ(a[j].index, b[j].index);
                EXPECT_EQ(a[j].score, b[j].score);
                EXPECT_EQ(a[j].shift, b[j].shift);
            }
            std::remove(path.c_str());
        }
    }
    // an empty map saves and loads
    const std::string path = tempPath("empty_map.yml");
    PlaceMap::create()->save(path);
    EXPECT_EQ(PlaceMap::load(path)->size(), 0);
    std::remove(path.c_str());
}

void writeText(const std::string& path, const std::string& text) {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(text.c_str(), f);
    std::fclose(f);
}

TEST(PlaceMap, LoadRefusesOtherFiles) {
    const std::string path = tempPath("not_a_map.yml");
    dpsym::saveParams(path, dpsym::TrackerParams());
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {"not a dpsym place map", "TrackerParams"},
                  "parameter file");
    writeText(path,
              "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: 3\n"
              "localisation:\n  descriptor: axes\nplaces:\n  count: 0\n  width: 0\n  labels: []\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {"dpsym_map_format 3", "format 1 to 2"},
                  "map format 3");
    writeText(path,
              "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: 1\n"
              "localisation:\n  descriptor: sift\nplaces:\n  count: 0\n  width: 0\n  labels: []\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsBadArg}, {path.c_str(), "descriptor", "sift"},
                  "descriptor");
    writeText(path,
              "%YAML:1.0\n---\ndpsym_format: 1\ndpsym_params: PlaceMap\ndpsym_map_format: 1\n"
              "localisation:\n  descriptor: axes\nplaces:\n  count: 2\n  width: 4\n  labels: [a]\n");
    expectCvError([&] { PlaceMap::load(path); }, {cv::Error::StsParseError}, {"labels"}, "count mismatch");
    std::remove(path.c_str());
}

// ---------------------------------------------------------------- bad input

TEST(PlaceMap, BadInputIsAClearError) {
    auto map = PlaceMap::create(params(PlaceDescriptor::Axes, 2));
    const cv::Mat d(2, 30, CV_64F, cv::Scalar(1));
    expectCvError([&] { map->locate(d, 1); }, cv::Error::StsError, "empty");
    map->add(d, "a");
    expectCvError([&] { map->add(cv::Mat(2, 31, CV_64F, cv::Scalar(1)), "b"); }, cv::Error::StsUnmatchedSizes,
                  "width 31: this map's places have width 30");
    expectCvError([&] { map->locate(cv::Mat(2, 29, CV_64F, cv::Scalar(1)), 1); }, cv::Error::StsUnmatchedSizes,
                  "width 29");
    expectCvError([&] { map->add(cv::Mat(1, 30, CV_64F, cv::Scalar(1)), "b"); }, cv::Error::StsBadSize, "bands = 2");
    expectCvError([&] { map->add(cv::Mat(2, 30, CV_32F, cv::Scalar(1)), "b"); }, cv::Error::StsUnsupportedFormat,
                  "CV_64FC1");
    cv::Mat nan = d.clone();
    nan.at<double>(1, 4) = std::nan("");
    expectCvError([&] { map->add(nan, "b"); }, cv::Error::StsBadArg, "row 1, column 4");
    expectCvError([&] { map->add(d, "b", PlacePose{0, std::nan(""), 0}); }, cv::Error::StsBadArg, "pose y");
    expectCvError([&] { map->locate(d, 0); }, cv::Error::StsOutOfRange, "k must be >= 1");
    expectCvError([&] { map->label(1); }, cv::Error::StsOutOfRange, "index");
    EXPECT_EQ(map->size(), 1);  // the rejected adds left it as it was

    LocalisationParams p = params(PlaceDescriptor::Fourier);
    p.fourierCoefficients = 17;
    auto f = PlaceMap::create(p);
    expectCvError([&] { f->add(cv::Mat(1, 30, CV_64F, cv::Scalar(1)), "a"); }, cv::Error::StsOutOfRange,
                  "fourier_coefficients must be <= W/2+1 = 16");
    LocalisationParams bad;
    bad.bands = 0;
    expectCvError([&] { PlaceMap::create(bad); }, cv::Error::StsOutOfRange, "bands");
    // a flat descriptor correlates 0 with everything
    auto flat = PlaceMap::create(params(PlaceDescriptor::Axes, 2));
    flat->add(d, "flat");
    EXPECT_EQ(flat->locate(d, 1)[0].score, 0.0);
}

}  // namespace
