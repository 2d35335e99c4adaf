// The matching costs and the saturation cut (docs/costs.md) against the
// plain-loop reference (reference_dps.hpp, refSymmetryCost), bit for bit, on
// every kernel this machine has: each cost x masks x borders x orientations
// x depths x channels x weights, thresholds around the 16-bit bound; census
// mirrored correctly; census invariant to a strictly increasing map of the
// intensities; the kernel choice; parameters (errors, files).
#include <gtest/gtest.h>

#include <limits>

#include <opencv2/core.hpp>

#include <dpsym/symmetry.hpp>

#include "reference_dps.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using dpsym::Border;
using dpsym::MaskType;
using dpsym::MatchingCost;
using dpsym::Orientation;
using dpsym::SymmetryParams;
using dpsym::detail::Kernel;

using dpsym_test::KernelEnv;

struct Result {
    cv::Mat S, PL, PR, cost;
};

Result compute(const cv::Mat& img, const SymmetryParams& p, const std::string& kernel) {
    KernelEnv env(kernel);
    Result r;
    dpsym::computeSymmetry(img, r.S, p, r.PL, r.PR, r.cost);
    return r;
}

Result reference(const cv::Mat& img, const SymmetryParams& p, const cv::Mat& costImage = cv::Mat()) {
    cv::Mat S, PL, PR, cost;
    dpsym_test::refSymmetryCost(img, p, S, PL, PR, cost, costImage);
    Result r;
    S.convertTo(r.S, CV_16U);
    PL.convertTo(r.PL, CV_16U);
    PR.convertTo(r.PR, CV_16U);
    cost.convertTo(r.cost, CV_32F);
    return r;
}

int differences(const Result& a, const Result& b) {
    return cv::countNonZero(a.PL != b.PL) + cv::countNonZero(a.PR != b.PR) + cv::countNonZero(a.S != b.S) +
           cv::countNonZero(a.cost != b.cost);
}

const char* costName(MatchingCost c) { return dpsym::detail::enumName(dpsym::detail::kCostNames, c); }

std::string describe(const cv::Mat& img, const SymmetryParams& p) {
    return cv::format("%dx%d %s cost=%s e=%g s=%g sigma=%g h=%d sat=%d@%g T=%g w=(%g,%g,%g) mask=%d band=%d "
                      "sector=%g R=%d %s %s",
                      img.rows, img.cols, cv::typeToString(img.type()).c_str(), costName(p.cost), p.logEpsilon,
                      p.logScale, p.normalizeSigma, p.censusRadius, p.endAtSaturation, p.saturationLevel,
                      p.threshold, p.w1, p.w2, p.w3, static_cast<int>(p.mask), p.band, p.sector, p.maxRadius,
                      p.border == Border::Wrap ? "wrap" : "clip",
                      p.orientation == Orientation::Vertical ? "vertical" : "horizontal");
}

// Random pixels with mirrored runs along rows and columns (long paths), a few
// at the top level (clipped) and ties (census).
cv::Mat randomImage(cv::RNG& rng, int rows, int cols, int type, double hi) {
    cv::Mat img(rows, cols, type);
    rng.fill(img, cv::RNG::UNIFORM, 0, hi);
    if (img.depth() == CV_32F && rng.uniform(0, 2)) img -= hi / 4;  // negative pixels too
    if (rng.uniform(0, 2)) {  // coarse levels: many ties
        img.convertTo(img, CV_32F, 1.0 / 16);
        img.convertTo(img, type, 16);
    }
    for (int y = 0; y < rows; ++y) {
        const int c = rng.uniform(0, cols), len = rng.uniform(0, cols / 2 + 1);
        for (int i = 1; i <= len && c - i >= 0 && c + i < cols; ++i)
            img.row(y).col(c - i).copyTo(img.row(y).col(c + i));
    }
    if (rows > 2) {
        const int c = rng.uniform(0, rows);
        for (int i = 1; c - i >= 0 && c + i < rows; ++i) img.row(c - i).copyTo(img.row(c + i));
    }
    return img;
}

cv::Mat randomCustomMask(cv::RNG& rng, int R) {
    cv::Mat M(R + 1, R + 1, CV_8UC1);
    const int b = rng.uniform(0, 4);
    const double density = rng.uniform(0.4, 1.0);
    for (int l = 0; l <= R; ++l)
        for (int r = 0; r <= R; ++r)
            M.at<uchar>(l, r) = std::abs(l - r) <= b && rng.uniform(0.0, 1.0) < density ? 1 : 0;
    return M;
}

// A random parameter set of `cost` for an image of `type`.
SymmetryParams randomParams(cv::RNG& rng, MatchingCost cost, int type, int run) {
    SymmetryParams p;
    p.cost = cost;
    p.mask = static_cast<MaskType>(rng.uniform(0, 4));
    p.band = rng.uniform(0, 4);
    p.sector = rng.uniform(0.0, 1.0);
    p.maxRadius = rng.uniform(0, 9);
    if (p.mask == MaskType::Custom) p.customMask = randomCustomMask(rng, p.maxRadius);
    p.border = rng.uniform(0, 2) ? Border::Wrap : Border::Clip;
    p.orientation = rng.uniform(0, 2) ? Orientation::Horizontal : Orientation::Vertical;
    const double weights[][3] = {{1, 1, 1}, {2, 1, 3}, {0, 1, 1}, {0.3, 0.7, 1.1}, {0.5, 0.5, 0.5}};
    const auto& w = weights[rng.uniform(0, 5)];
    p.w1 = w[0];
    p.w2 = w[1];
    p.w3 = w[2];
    p.logEpsilon = rng.uniform(0, 2) ? 4.0 : rng.uniform(0.5, 20.0);
    p.logScale = rng.uniform(0, 2) ? 32.0 : rng.uniform(4.0, 60.0);
    p.normalizeSigma = rng.uniform(0.5, 4.0);
    p.censusRadius = rng.uniform(1, 3);
    p.endAtSaturation = rng.uniform(0, 2);
    const int depth = CV_MAT_DEPTH(type);
    p.saturationLevel = depth == CV_8U ? rng.uniform(200, 256) : depth == CV_16U ? 3500 : 50.0;
    // thresholds: small (early stops), and around the 16-bit bound T + max(w) t_max < 32767
    const int cn = CV_MAT_CN(type);
    const double tmax = (cost == MatchingCost::Census ? 1.0 : 255.0) *
                        dpsym::detail::costChannels(p, cn);
    const double wmax = std::max({p.w1, p.w2, p.w3});
    switch (run % 4) {
        case 0: p.threshold = cost == MatchingCost::Census ? rng.uniform(0, 12) : rng.uniform(0, 60); break;
        case 1: p.threshold = rng.uniform(0, 400); break;
        case 2: p.threshold = std::max(0.0, dpsym::detail::kCost16Limit - wmax * tmax - rng.uniform(0, 2)); break;
        default: p.threshold = std::max(0.0, dpsym::detail::kCost16Limit - wmax * tmax + rng.uniform(-1, 2)); break;
    }
    return p;
}

using CostCase = std::tuple<MatchingCost, int /*type*/>;
class CostsVsReference : public ::testing::TestWithParam<CostCase> {};

TEST_P(CostsVsReference, BitExactOnEveryKernel) {
    const MatchingCost cost = std::get<0>(GetParam());
    const int type = std::get<1>(GetParam());
    cv::RNG rng(0xc057 + static_cast<int>(cost) * 31 + type);
    const int depth = CV_MAT_DEPTH(type);
    const double hi = depth == CV_8U ? 256 : depth == CV_16U ? 4096 : 64;
    const std::vector<std::string> kernels = dpsym::availableKernels();
    for (int run = 0; run < 60; ++run) {
        const int rows = rng.uniform(1, 6), cols = rng.uniform(1, 40);
        const cv::Mat img = randomImage(rng, rows, cols, type, run % 2 ? hi : hi / 8);
        const SymmetryParams p = randomParams(rng, cost, type, run);
        cv::Mat costImage;
        if (cost == MatchingCost::Normalized) dpsym::computeCostImage(img, costImage, p);
        const Result want = reference(img, p, costImage);
        for (const std::string& k : kernels) {
            const Result got = compute(img, p, k);
            ASSERT_EQ(differences(got, want), 0) << k << " " << describe(img, p);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(All, CostsVsReference,
                         ::testing::Combine(::testing::Values(MatchingCost::Absolute, MatchingCost::Log,
                                                              MatchingCost::Normalized, MatchingCost::Census),
                                            ::testing::Values(CV_8UC1, CV_8UC3, CV_16UC1, CV_32FC1, CV_32FC3)));

// A row mirror-symmetric about its centre column: census with mirrored
// windows sees every pair as equal (S = 2n at the centre, cost 0); the same
// bits compared unmirrored differ.
TEST(Costs, CensusComparesMirroredWindows) {
    cv::RNG rng(7);
    const int W = 41, c = W / 2;
    cv::Mat img(9, W, CV_8UC1);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    for (int i = 1; i <= c; ++i) img.col(c - i).copyTo(img.col(c + i));
    SymmetryParams p;
    p.cost = MatchingCost::Census;
    p.threshold = 0;
    p.maxRadius = c;
    for (int h = 1; h <= dpsym::kMaxCensusRadius; ++h) {
        p.censusRadius = h;
        for (const std::string& k : dpsym::availableKernels()) {
            const Result r = compute(img, p, k);
            for (int y = 0; y < img.rows; ++y) {
                EXPECT_EQ(r.S.at<ushort>(y, c), 2 * c) << k << " h=" << h << " y=" << y;
                EXPECT_EQ(r.cost.at<float>(y, c), 0.0f) << k << " h=" << h << " y=" << y;
            }
        }
        // unmirrored, the centre pixel's own window is asymmetric, and pairs differ
        cv::Mat q;
        dpsym::computeCostImage(img, q, p);
        const int K = q.channels();
        int differing = 0;
        for (int i = 0; i <= c; ++i)
            for (int b = 0; b < K; ++b)
                differing += q.ptr<uchar>(4)[(c - i) * K + b] != q.ptr<uchar>(4)[(c + i) * K + b];
        EXPECT_GT(differing, 0) << "h=" << h;
    }
    // a horizontal mirror (rows mirrored) under orientation horizontal
    cv::Mat t = img.t();
    p.orientation = Orientation::Horizontal;
    p.censusRadius = 2;
    const Result r = compute(t, p, "auto");
    for (int x = 0; x < t.cols; ++x) EXPECT_EQ(r.S.at<ushort>(c, x), 2 * c) << x;
}

// Census compares only the order of intensities: any strictly increasing map
// leaves S, PL, PR and the cost unchanged.
TEST(Costs, CensusIsInvariantToAStrictlyIncreasingMap) {
    cv::RNG rng(11);
    for (int run = 0; run < 20; ++run) {
        const cv::Mat img = randomImage(rng, rng.uniform(1, 8), rng.uniform(2, 60), CV_8UC1, 256);
        std::vector<int> v(256);
        for (int& x : v) x = rng.uniform(1, 200);
        cv::Mat lut(1, 256, CV_16U);
        int acc = 0;
        for (int i = 0; i < 256; ++i) lut.at<ushort>(i) = static_cast<ushort>(acc += v[static_cast<size_t>(i)]);
        cv::Mat mapped(img.size(), CV_16UC1);
        for (int y = 0; y < img.rows; ++y)
            for (int x = 0; x < img.cols; ++x) mapped.at<ushort>(y, x) = lut.at<ushort>(img.at<uchar>(y, x));
        SymmetryParams p = randomParams(rng, MatchingCost::Census, CV_8UC1, run);
        p.endAtSaturation = false;
        EXPECT_EQ(differences(compute(img, p, "auto"), compute(mapped, p, "auto")), 0) << describe(img, p);
    }
}

// Saturation: a clipped pixel has S = 0, and no pattern reaches past one.
TEST(Costs, ClippedPixelsEndPaths) {
    cv::Mat img(1, 21, CV_8UC1, cv::Scalar(255));  // flat and clipped: symmetric without the option
    img.colRange(12, 21).setTo(100);
    SymmetryParams p;
    p.maxRadius = 10;
    p.threshold = 0;
    Result off = compute(img, p, "auto");
    EXPECT_EQ(off.S.at<ushort>(0, 5), 10);
    p.endAtSaturation = true;
    for (const std::string& k : dpsym::availableKernels()) {
        const Result on = compute(img, p, k);
        for (int x = 0; x < 12; ++x) EXPECT_EQ(on.S.at<ushort>(0, x), 0) << k << " x=" << x;
        EXPECT_EQ(on.S.at<ushort>(0, 16), 8) << k;  // the border's radius 4: 12..20, all 100
        EXPECT_EQ(on.S.at<ushort>(0, 12), 0) << k;  // L_1 = I[11] is clipped: n = 0
        EXPECT_EQ(on.S.at<ushort>(0, 13), 2) << k;  // L_2 = I[11]: n = 1
        EXPECT_EQ(on.S.at<ushort>(0, 14), 4) << k;
    }
    p.saturationLevel = 256;  // nothing reaches it
    EXPECT_EQ(differences(compute(img, p, "auto"), off), 0);
}

TEST(Costs, DefaultsAreTheAbsoluteDifference) {
    const SymmetryParams p;
    EXPECT_EQ(p.cost, MatchingCost::Absolute);
    EXPECT_FALSE(p.endAtSaturation);
    cv::RNG rng(3);
    const cv::Mat img = randomImage(rng, 4, 50, CV_8UC3, 256);
    cv::Mat q;
    dpsym::computeCostImage(img, q, p);
    EXPECT_EQ(cv::norm(q, img, cv::NORM_INF), 0.0);
    EXPECT_NE(q.data, img.data);  // a copy
}

TEST(Costs, CostImageShapes) {
    cv::Mat img(5, 7, CV_16UC3, cv::Scalar(1000, 2000, 3));
    SymmetryParams p;
    cv::Mat q;
    p.cost = MatchingCost::Log;
    dpsym::computeCostImage(img, q, p);
    EXPECT_EQ(q.type(), CV_8UC3);
    p.cost = MatchingCost::Census;
    p.censusRadius = 2;
    p.orientation = Orientation::Horizontal;
    dpsym::computeCostImage(img, q, p);
    EXPECT_EQ(q.type(), CV_MAKETYPE(CV_8U, 72));
    EXPECT_EQ(q.size(), img.size());
    p.cost = MatchingCost::Normalized;
    dpsym::computeCostImage(img, q, p);
    EXPECT_EQ(q.type(), CV_8UC3);
    EXPECT_EQ(q.at<cv::Vec3b>(2, 3), cv::Vec3b(128, 128, 128));  // a constant image: its own mean
}

// The log levels of the defaults are never within 1e-9 of a rounding tie, so
// no math library's last-bit difference can change a level.
TEST(Costs, LogLevelsOfTheDefaultsHaveNoNearTies) {
    const SymmetryParams p;
    for (int i = 0; i < 65536; ++i) {
        const double v = p.logScale * (std::log(i + p.logEpsilon) - std::log(p.logEpsilon));
        EXPECT_GT(std::abs(v - std::floor(v) - 0.5), 1e-9) << i;
    }
}

TEST(Costs, TheFastKernelAppliesToEveryCost) {
    KernelEnv env("auto");
    if (dpsym::availableKernels().size() < 2) GTEST_SKIP();
    SymmetryParams p;
    for (MatchingCost c : {MatchingCost::Log, MatchingCost::Normalized, MatchingCost::Census}) {
        p.cost = c;
        for (int depth : {CV_8U, CV_16U, CV_32F})
            EXPECT_EQ(dpsym::detail::chooseKernel(p, depth, 1), Kernel::Lockstep16);
    }
    // census: t_max is K cn, not 255 K cn
    p.cost = MatchingCost::Census;
    p.censusRadius = 3;  // K = 48
    p.w1 = p.w2 = p.w3 = 2;
    p.threshold = dpsym::detail::kCost16Limit - 2 * 48 * 3;
    EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepDouble);
    p.threshold -= 1;
    EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::Lockstep16);
    p.cost = MatchingCost::Log;
    EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepDouble);
}

TEST(Costs, BadParametersAreErrors) {
    SymmetryParams p;
    p.logEpsilon = 0;
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "log_epsilon");
    p = SymmetryParams();
    p.logScale = -1;
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "log_scale");
    p = SymmetryParams();
    p.normalizeSigma = 0;
    p.validate();  // only checked where it matters
    p.cost = MatchingCost::Normalized;
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "normalize_sigma");
    // at most kMaxNormalizeSigma: fuzz_symmetry found 1e247, whose 3 sigma overflowed an int
    p.normalizeSigma = dpsym::kMaxNormalizeSigma;
    p.validate();
    for (double s : {1000.5, 1e247, std::numeric_limits<double>::infinity()}) {
        p.normalizeSigma = s;
        dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange,
                                  "normalize_sigma must be in [0.5, 1000]");
    }
    p = SymmetryParams();
    p.censusRadius = 0;
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "census_radius");
    p.censusRadius = 4;
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "census_radius");
    p = SymmetryParams();
    p.saturationLevel = std::nan("");
    dpsym_test::expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "saturation_level");
    cv::FileStorage fs("%YAML:1.0\nsymmetry:\n  cost: hamming\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
    SymmetryParams q;
    dpsym_test::expectCvError([&] { q.read(fs["symmetry"]); }, cv::Error::StsBadArg, "'census'");
}

TEST(Costs, ParameterFilesRoundTrip) {
    SymmetryParams p;
    p.cost = MatchingCost::Normalized;
    p.logEpsilon = 2.5;
    p.logScale = 20;
    p.normalizeSigma = 4;
    p.censusRadius = 2;
    p.endAtSaturation = true;
    p.saturationLevel = 250;
    const std::string text = dpsym_test::yamlNode("symmetry", p);
    EXPECT_NE(text.find("cost: normalized"), std::string::npos) << text;
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    SymmetryParams q;
    q.read(fs["symmetry"]);
    EXPECT_EQ(q.cost, p.cost);
    EXPECT_EQ(q.logEpsilon, p.logEpsilon);
    EXPECT_EQ(q.logScale, p.logScale);
    EXPECT_EQ(q.normalizeSigma, p.normalizeSigma);
    EXPECT_EQ(q.censusRadius, p.censusRadius);
    EXPECT_EQ(q.endAtSaturation, p.endAtSaturation);
    EXPECT_EQ(q.saturationLevel, p.saturationLevel);
}

}  // namespace
