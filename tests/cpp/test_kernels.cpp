// The lockstep kernels (detail/dps_lockstep.hpp) against the scalar
// reference kernel, bit for bit: every mask (custom masks also against the
// plain-loop reference), both borders, both orientations, 1 and 3 channels,
// every depth, integral and non-integral weights, thresholds at and around
// the 16-bit saturation bound; the choice of kernel; and memory that follows
// the mask, not max_radius^2.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/symmetry.hpp>

#include "reference_dps.hpp"
#include "test_util.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace {

using dpsym::Border;
using dpsym::MaskType;
using dpsym::Orientation;
using dpsym::SymmetryParams;
using dpsym::detail::Kernel;

using dpsym_test::KernelEnv;

struct Result {
    cv::Mat S, PL, PR, cost;
};

Result compute(const cv::Mat& img, const SymmetryParams& p, const char* kernel) {
    KernelEnv env(kernel);
    Result r;
    dpsym::computeSymmetry(img, r.S, p, r.PL, r.PR, r.cost);
    return r;
}

int differences(const Result& a, const Result& b) {
    // cost compared bit for bit (no NaN can occur)
    return cv::countNonZero(a.PL != b.PL) + cv::countNonZero(a.PR != b.PR) + cv::countNonZero(a.cost != b.cost);
}

std::string describe(const cv::Mat& img, const SymmetryParams& p) {
    return cv::format("%dx%d %s T=%g w=(%g,%g,%g) mask=%d band=%d sector=%g R=%d %s %s", img.rows, img.cols,
                      cv::typeToString(img.type()).c_str(), p.threshold, p.w1, p.w2, p.w3, static_cast<int>(p.mask),
                      p.band, p.sector, p.maxRadius, p.border == Border::Wrap ? "wrap" : "clip",
                      p.orientation == Orientation::Vertical ? "vertical" : "horizontal");
}

// Smooth random rows with a few mirrored runs: long paths and early stops both.
cv::Mat randomImage(cv::RNG& rng, int rows, int cols, int type, double hi) {
    cv::Mat img(rows, cols, type);
    rng.fill(img, cv::RNG::UNIFORM, 0, hi);
    if (img.depth() == CV_32F) img -= hi / 3;  // negative pixels too
    for (int y = 0; y < rows; ++y) {
        const int c = rng.uniform(0, cols), len = rng.uniform(0, cols / 2 + 1);
        for (int i = 1; i <= len && c - i >= 0 && c + i < cols; ++i) img.row(y).col(c - i).copyTo(img.row(y).col(c + i));
    }
    return img;
}

TEST(Kernels, TheFastKernelIsChosenWhereItApplies) {
    SymmetryParams p;
    {
        KernelEnv env(nullptr);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::Lockstep16);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::Lockstep16);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_16U, 1), Kernel::LockstepDouble);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_32F, 3), Kernel::LockstepDouble);
        p.w2 = 0.5;  // not integral
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepDouble);
        p.w2 = 2;
        p.threshold = dpsym::detail::kCost16Limit - 2 * 255 * 3;  // T + max(w) * 255 * cn = the limit: past it
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepDouble);
        p.threshold -= 1;
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::Lockstep16);
        p.threshold = std::numeric_limits<double>::infinity();
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepDouble);
        // custom masks: the 16-bit mode where no cell can saturate (2 n max(w) 255 cn < 32767) or
        // where every valid cell has a valid successor; the double mode otherwise
        p = SymmetryParams();
        p.mask = MaskType::Custom;
        p.maxRadius = 200;
        p.customMask = cv::Mat::ones(201, 201, CV_8UC1);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::Lockstep16);  // successors everywhere
        p.customMask = cv::Mat::eye(201, 201, CV_8UC1);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::Lockstep16);  // the diagonal
        p.customMask.at<uchar>(150, 150) = 0;  // (149, 149) has no successor
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepDouble);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, 150), Kernel::LockstepDouble);  // B_149 is before n
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, 149), Kernel::Lockstep16);     // its last step
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, 64), Kernel::Lockstep16);  // 2 * 64 * 255 < 32767
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3, 64), Kernel::Lockstep16);  // still (a) there
        p.customMask.at<uchar>(50, 50) = 0;
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, 64), Kernel::Lockstep16);   // (b)
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, 65), Kernel::LockstepDouble);  // 2 * 65 * 255 > 32767
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3, 64), Kernel::LockstepDouble);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_16U, 1, 10), Kernel::LockstepDouble);
    }
    KernelEnv forced("scalar");
    EXPECT_EQ(dpsym::detail::chooseKernel(SymmetryParams(), CV_8U, 1), Kernel::Scalar);
}

TEST(Kernels, AnUnknownKernelNameIsAnError) {
    KernelEnv env("simd512");
    cv::Mat img(1, 8, CV_8UC1, cv::Scalar(1)), S;
    dpsym_test::expectCvError([&] { dpsym::computeSymmetry(img, S, SymmetryParams()); }, cv::Error::StsBadArg,
                              "DPSYM_KERNEL must be 'scalar' or 'auto'");
}

TEST(Kernels, EveryWidthThisMachineHasIsListedAndRuns) {
    const std::vector<std::string> k = dpsym::availableKernels();
    ASSERT_GE(k.size(), 2u);  // the reference and the 128-bit lanes, on x86_64 and aarch64 alike
    EXPECT_EQ(k[0], "scalar");
    EXPECT_EQ(k[1], "simd128");
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    EXPECT_EQ(std::find(k.begin(), k.end(), "avx2") != k.end(), static_cast<bool>(__builtin_cpu_supports("avx2")));
#endif
    for (const char* missing : {"avx2", "avx512"}) {
        if (std::find(k.begin(), k.end(), missing) != k.end()) continue;
        KernelEnv env(missing);  // asked for but not there: an error, not a silent fallback
        cv::Mat img(1, 8, CV_8UC1, cv::Scalar(1)), S;
        dpsym_test::expectCvError([&] { dpsym::computeSymmetry(img, S, SymmetryParams()); }, cv::Error::StsBadArg,
                                  "not available on this CPU or build");
    }
}

// A random custom mask, (R+1)^2, of one of several shapes (values 1..255 for
// valid cells; (0,0) is valid whatever it holds).
cv::Mat randomCustomMask(cv::RNG& rng, int R) {
    const int shape = rng.uniform(0, 9);
    const double density = rng.uniform(0.3, 1.0);
    const int b = rng.uniform(0, 4), cut = rng.uniform(0, R + 2);
    cv::Mat M(R + 1, R + 1, CV_8UC1);
    for (int l = 0; l <= R; ++l)
        for (int r = 0; r <= R; ++r) {
            bool v = false;
            switch (shape) {
                case 0: v = rng.uniform(0.0, 1.0) < density; break;                                    // holes anywhere
                case 1: v = std::abs(l - r) <= b && rng.uniform(0.0, 1.0) < density; break;           // band, holes
                case 2: v = l < r || rng.uniform(0.0, 1.0) < 0.05; break;                             // ends on (j, k)
                case 3: v = l > r; break;                                                              // ends on (k, j)
                case 4: v = l == 0 || (l == r && l < cut); break;            // an edge path, the diagonal dies
                case 5: v = (l + r) % 2 == 0 && rng.uniform(0.0, 1.0) < density; break;  // diagonal moves only
                case 6: v = std::max(l, r) < cut && std::abs(l - r) <= b; break;  // every step from `cut` unreachable
                case 7: v = std::abs(l - r) <= b || (std::abs(l - r) > b + 1 && rng.uniform(0.0, 1.0) < 0.3); break;
                default: v = rng.uniform(0.0, 1.0) < 0.02; break;  // nearly empty
            }
            M.at<uchar>(l, r) = v ? static_cast<uchar>(rng.uniform(1, 256)) : 0;
        }
    if (rng.uniform(0, 2)) M.at<uchar>(0, 0) = 0;
    return M;
}

// The plain-loop reference's answer in the library's types (cost as float).
Result reference(const cv::Mat& img, const SymmetryParams& p) {
    cv::Mat S, PL, PR, cost;
    dpsym_test::refSymmetry(img, p, S, PL, PR, cost);
    Result r;
    PL.convertTo(r.PL, CV_16U);
    PR.convertTo(r.PR, CV_16U);
    S.convertTo(r.S, CV_16U);
    cost.convertTo(r.cost, CV_32F);
    return r;
}

using KernelCase = std::tuple<int /*type*/, MaskType, Border, Orientation>;
class LockstepVsScalar : public ::testing::TestWithParam<KernelCase> {};

TEST_P(LockstepVsScalar, BitExact) {
    const int type = std::get<0>(GetParam());
    const MaskType mask = std::get<1>(GetParam());
    const Border border = std::get<2>(GetParam());
    const Orientation orient = std::get<3>(GetParam());
    cv::RNG rng(0x10c5 + type * 97 + static_cast<int>(mask) * 13 + static_cast<int>(border) * 5 +
                static_cast<int>(orient));
    const double weights[][3] = {{1, 1, 1}, {2, 1, 3}, {0, 1, 1}, {0.3, 0.7, 1.1}, {0.7, 0.7, 0.7}, {1.0 / 3, 1, 2}};
    const int cn = CV_MAT_CN(type);
    const double hi = CV_MAT_DEPTH(type) == CV_8U ? 256 : CV_MAT_DEPTH(type) == CV_16U ? 4096 : 64;
    const int runs = mask == MaskType::Custom ? 40 : 16;  // many mask shapes
    for (int run = 0; run < runs; ++run) {
        const int rows = rng.uniform(1, 5), cols = rng.uniform(1, 70);
        const double range = run % 3 == 0 ? hi : run % 3 == 1 ? hi / 16 : 4;
        const cv::Mat img = randomImage(rng, rows, cols, type, range);
        SymmetryParams p;
        const int wi = rng.uniform(0, 6);
        p.w1 = weights[wi][0];
        p.w2 = weights[wi][1];
        p.w3 = weights[wi][2];
        const double tRange = std::max(2.0, range * cn);
        p.threshold = run % 5 == 0 ? 0 : std::floor(rng.uniform(0.0, tRange * 4)) / (run % 2 ? 1 : 4);
        p.mask = mask;
        p.band = rng.uniform(0, 5);
        p.sector = 0.1 * rng.uniform(0, 15);
        p.maxRadius = rng.uniform(0, 40);
        p.border = border;
        p.orientation = orient;
        if (mask == MaskType::Custom) p.customMask = randomCustomMask(rng, p.maxRadius);
        SCOPED_TRACE(describe(img, p));
        const Result ref = compute(img, p, "scalar");
        if (mask == MaskType::Custom) {
            EXPECT_EQ(differences(ref, reference(img, p)), 0) << "scalar vs plain loops";
        }
        for (const std::string& k : dpsym::availableKernels()) {
            SCOPED_TRACE("kernel " + k);
            EXPECT_EQ(differences(ref, compute(img, p, k.c_str())), 0);
        }
    }
}

std::string kernelCaseName(const ::testing::TestParamInfo<KernelCase>& info) {
    const int type = std::get<0>(info.param);
    std::string s = cv::typeToString(type).substr(3);
    const MaskType m = std::get<1>(info.param);
    s += m == MaskType::None ? "_None" : m == MaskType::Band ? "_Band" : m == MaskType::Sector ? "_Sector" : "_Custom";
    s += std::get<2>(info.param) == Border::Wrap ? "_Wrap" : "_Clip";
    s += std::get<3>(info.param) == Orientation::Horizontal ? "_Horizontal" : "_Vertical";
    return s;
}

INSTANTIATE_TEST_SUITE_P(AllKinds, LockstepVsScalar,
                         ::testing::Combine(::testing::Values(CV_8UC1, CV_8UC3, CV_16UC1, CV_32FC1, CV_32FC3),
                                            ::testing::Values(MaskType::None, MaskType::Band, MaskType::Sector,
                                                              MaskType::Custom),
                                            ::testing::Values(Border::Clip, Border::Wrap),
                                            ::testing::Values(Orientation::Vertical, Orientation::Horizontal)),
                         kernelCaseName);

// The band kernel (lockstepBandBlock: the band mask, band 1..kBandKernelMax,
// the 16-bit mode, equal weights, one channel) against the scalar kernel, bit for bit, on every width:
// bands 0 to past the limit, radii below the band, 0 and 1, rows narrower
// than the lanes, both borders, 1 and 3 channels, absolute, log and census
// costs (census reads a mirrored right plane), equal and unequal weights,
// thresholds at and around the 16-bit bound, per-pixel radii
// (end_at_saturation), random, constant and mirror-symmetric rows.
cv::Mat bandTestImage(cv::RNG& rng, int kind, int rows, int cols, int cn, double hi) {
    cv::Mat img(rows, cols, CV_MAKETYPE(CV_8U, cn));
    switch (kind) {
        case 0: img.setTo(cv::Scalar::all(rng.uniform(0, 256))); break;  // constant: every path runs to n
        case 1:  // each row a palindrome about a random centre, plus a little noise
            rng.fill(img, cv::RNG::UNIFORM, 0, hi);
            for (int y = 0; y < rows; ++y) {
                const int c = rng.uniform(0, cols);
                for (int i = 1; c - i >= 0 && c + i < cols; ++i) img.row(y).col(c - i).copyTo(img.row(y).col(c + i));
            }
            break;
        default: img = randomImage(rng, rows, cols, img.type(), hi); break;
    }
    return img;
}

TEST(Kernels, BandKernelIsBitExact) {
    ASSERT_EQ(dpsym::detail::kBandKernelMax, 2);
    cv::RNG rng(0xba4d);
    const double weights[][3] = {{1, 1, 1}, {2, 2, 2}, {0, 0, 0}, {2, 1, 3}, {0, 1, 1}, {1, 3, 0}};
    int banded = 0;  // runs on the 16-bit band kernel
    for (int band = 0; band <= 6; ++band)
        for (int run = 0; run < 48; ++run) {
            SymmetryParams p;
            p.mask = MaskType::Band;
            p.band = band;
            const int cn = run % 4 == 3 ? 3 : 1;
            p.cost = run % 6 == 5 ? dpsym::MatchingCost::Census : run % 6 == 4 ? dpsym::MatchingCost::Log
                                                                               : dpsym::MatchingCost::Absolute;
            const double* w = weights[run % 6 < 3 ? rng.uniform(0, 3) : rng.uniform(0, 6)];
            p.w1 = w[0];
            p.w2 = w[1];
            p.w3 = w[2];
            // radii: below the band, 0, 1, the band, just past it, long
            const int radii[] = {std::max(band - 1, 0), 0, 1, band, band + 1, rng.uniform(0, 50)};
            p.maxRadius = radii[run % 6];
            p.border = run % 2 ? Border::Wrap : Border::Clip;
            p.orientation = run % 5 == 4 ? Orientation::Horizontal : Orientation::Vertical;
            p.endAtSaturation = run % 7 == 6;
            p.saturationLevel = rng.uniform(100, 256);
            const int cols = run % 3 == 0 ? rng.uniform(1, 12) : rng.uniform(1, 140);  // narrower than the lanes too
            const double hi = run % 3 == 1 ? 256 : run % 3 == 2 ? 12 : 4;
            const cv::Mat img = bandTestImage(rng, run % 8 == 0 ? 0 : run % 8 < 3 ? 1 : 2, rng.uniform(1, 5), cols, cn, hi);
            // the 16-bit bound: T + max(w) t_max < 32767 (the 16-bit mode, the band kernel) or = (the double
            // mode); else a random threshold, or 0
            const double wmax = std::max({p.w1, p.w2, p.w3});
            const int costCn = dpsym::detail::costChannels(p, cn);
            const double tmax = (p.cost == dpsym::MatchingCost::Census ? 1.0 : 255.0) * costCn;
            const int tKind = run % 5;
            p.threshold = tKind == 0 ? dpsym::detail::kCost16Limit - wmax * tmax - 1
                          : tKind == 1 ? dpsym::detail::kCost16Limit - wmax * tmax
                          : tKind == 2 ? 0
                                       : std::floor(rng.uniform(0.0, hi * cn * 3));
            SCOPED_TRACE(describe(img, p) + cv::format(" cost=%d cn=%d run=%d", static_cast<int>(p.cost), cn, run));
            const Result ref = compute(img, p, "scalar");
            for (const std::string& k : dpsym::availableKernels()) {
                SCOPED_TRACE("kernel " + k);
                EXPECT_EQ(differences(ref, compute(img, p, k.c_str())), 0);
            }
            KernelEnv env("simd128");
            if (band >= 1 && band <= dpsym::detail::kBandKernelMax && cn == 1 && p.w1 == p.w2 && p.w2 == p.w3 &&
                dpsym::detail::chooseKernel(p, CV_8U, cn) == Kernel::Lockstep16)
                ++banded;
        }
    EXPECT_GT(banded, 30) << "runs of bands 1..2 (one channel, equal weights) should take the band kernel";
}

// Around the bound of the 16-bit path: costs near its limit, thresholds just
// inside it (the 16-bit kernel runs) and just outside (the double one runs).
TEST(Kernels, SaturationBoundIsExact) {
    cv::RNG rng(65535);
    double costMax = 0;  // of the 16-bit runs
    for (int run = 0; run < 40; ++run) {
        const int cn = run % 2 ? 3 : 1;
        cv::Mat img(2, 240, CV_MAKETYPE(CV_8U, cn));
        rng.fill(img, cv::RNG::UNIFORM, 0, 256);  // large differences: costs grow fast
        SymmetryParams p;
        p.w1 = p.w2 = p.w3 = 20;
        p.threshold = dpsym::detail::kCost16Limit - 20.0 * 255 * cn - rng.uniform(0, 3);  // 0..2 to spare, or past
        p.mask = run % 3 == 0 ? MaskType::None : run % 3 == 1 ? MaskType::Band : MaskType::Custom;
        p.band = rng.uniform(1, 4);
        p.maxRadius = 119;
        if (p.mask == MaskType::Custom) {  // random holes, but every valid cell keeps its diagonal successor
            cv::Mat& M = p.customMask;
            M.create(120, 120, CV_8UC1);
            rng.fill(M, cv::RNG::UNIFORM, 0, 4);
            M = M == 0;
            M.at<uchar>(0, 0) = 1;
            for (int l = 0; l < 119; ++l)
                for (int r = 0; r < 119; ++r)
                    if (M.at<uchar>(l, r)) M.at<uchar>(l + 1, r + 1) = 1;
        }
        p.border = run % 4 < 2 ? Border::Clip : Border::Wrap;
        SCOPED_TRACE(describe(img, p));
        const Kernel k = dpsym::detail::chooseKernel(p, CV_8U, cn);
        EXPECT_EQ(k, p.threshold + 20.0 * 255 * cn < dpsym::detail::kCost16Limit ? Kernel::Lockstep16
                                                                                 : Kernel::LockstepDouble);
        const Result ref = compute(img, p, "scalar");
        for (const std::string& name : dpsym::availableKernels()) {
            SCOPED_TRACE("kernel " + name);
            EXPECT_EQ(differences(ref, compute(img, p, name.c_str())), 0);
        }
        double m = 0;
        cv::minMaxLoc(ref.cost, nullptr, &m);
        if (k == Kernel::Lockstep16) costMax = std::max(costMax, m);
    }
    EXPECT_GT(costMax, 30000) << "the 16-bit runs should reach costs near the bound";
}

// A custom mask without condition (a) of the 16-bit mode: the diagonal
// (cost 0 on this row) ends at step E = 128, after which only the edge path
// (0, r) goes on, its cost 255 r past the 16-bit limit (32767) at step 129.
// The scalar kernel returns (0, 129) with that cost (Pe > T); saturating
// lanes would take the step for unreachable and keep (128, 128). The double
// mode must run.
TEST(Kernels, CustomMaskPastTheSaturationBound) {
    const int R = 400, c = 400, E = dpsym::detail::kCost16Limit / 255;  // 255 E <= limit < 255 (E + 1)
    ASSERT_EQ(E, 128);
    cv::Mat img(1, 2 * c + 1, CV_8UC1, cv::Scalar(255));
    img.at<uchar>(0, c) = 0;
    SymmetryParams p;
    p.mask = MaskType::Custom;
    p.maxRadius = R;
    p.customMask = cv::Mat::zeros(R + 1, R + 1, CV_8UC1);
    p.customMask.row(0).setTo(1);
    p.customMask(cv::Rect(0, 0, E + 1, E + 1)).diag().setTo(1);
    SCOPED_TRACE(describe(img, p));
    EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1, R), Kernel::LockstepDouble);
    const Result ref = compute(img, p, "scalar");
    ASSERT_EQ(ref.PL.at<ushort>(0, c), 0);
    ASSERT_EQ(ref.PR.at<ushort>(0, c), E + 1);
    EXPECT_EQ(ref.cost.at<float>(0, c), 255.0f * (E + 1));
    for (const std::string& k : dpsym::availableKernels()) {
        SCOPED_TRACE("kernel " + k);
        EXPECT_EQ(differences(ref, compute(img, p, k.c_str())), 0);
    }
#if DPSYM_HAVE_LOCKSTEP
    // the hazard is real: the 16-bit mode forced on this mask gets the centre wrong
    Result i16;
    i16.PL.create(img.size(), CV_16UC1);
    i16.PR.create(img.size(), CV_16UC1);
    i16.cost.create(img.size(), CV_32FC1);
    dpsym::detail::lockstepRows(dpsym::detail::costRows(img, p), p, Kernel::Lockstep16, dpsym::detail::Simd::V128,
                                nullptr, i16.PL, i16.PR, i16.cost);
    EXPECT_EQ(i16.PL.at<ushort>(0, c), E);
    EXPECT_GT(differences(ref, i16), 0);
#endif
}

TEST(Kernels, NarrowRowsAndLanesPastTheRow) {
    cv::RNG rng(7);
    for (int W = 1; W <= 19; ++W)
        for (Border b : {Border::Clip, Border::Wrap}) {
            cv::Mat img(3, W, CV_8UC1);
            rng.fill(img, cv::RNG::UNIFORM, 0, 5);
            SymmetryParams p;
            p.threshold = 6;
            p.mask = MaskType::None;
            p.maxRadius = 30;
            p.border = b;
            SCOPED_TRACE(describe(img, p));
            for (const std::string& k : dpsym::availableKernels()) {
                SCOPED_TRACE("kernel " + k);
                p.w1 = 1;
                EXPECT_EQ(differences(compute(img, p, "scalar"), compute(img, p, k.c_str())), 0);
                p.w1 = 0.75;  // the double lanes
                EXPECT_EQ(differences(compute(img, p, "scalar"), compute(img, p, k.c_str())), 0);
            }
        }
}

// max_radius 20000 on a 1 x 40001 row: the lockstep kernel holds the band it
// uses, the scalar kernel the steps it reaches; neither a (R+1)^2 table.
// Measured as the peak resident size of a child: this program run again with
// DPSYM_TEST_MEMORY_CHILD set, which computes that image and exits before
// the tests start (a fork of a threaded process could not run OpenCV's pool).
// With DPSYM_TEST_MEMORY_CUSTOM set, a custom mask instead: the band |l-r| <= 2
// as a 6001 x 6001 matrix (36 MB) on a row that is a palindrome around its
// centre, so that the centre's path runs to step 6000 (the scalar kernel
// once kept a (k+1)^2 table of doubles, 288 MB there).
constexpr int kCustomRadius = 6000;
const bool kMemoryChild = [] {
    const char* kernel = std::getenv("DPSYM_TEST_MEMORY_CHILD");
    if (!kernel) return false;
    setenv("DPSYM_KERNEL", kernel, 1);
    const bool custom = std::getenv("DPSYM_TEST_MEMORY_CUSTOM") != nullptr;
    const int R = custom ? kCustomRadius : 20000;
    cv::Mat img(1, 2 * R + 1, CV_8UC1), S;
    cv::RNG rng(1);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    SymmetryParams p;
    p.maxRadius = R;
    if (custom) {
        for (int i = 1; i <= R; ++i) img.at<uchar>(0, R + i) = img.at<uchar>(0, R - i);
        p.mask = MaskType::Custom;
        p.customMask = cv::Mat::zeros(R + 1, R + 1, CV_8UC1);
        for (int l = 0; l <= R; ++l)
            for (int r = std::max(0, l - 2); r <= std::min(R, l + 2); ++r) p.customMask.at<uchar>(l, r) = 1;
    }
    cv::Mat PL;
    dpsym::computeSymmetry(img, S, p, PL);
    std::_Exit(S.cols == 2 * R + 1 && (!custom || PL.at<ushort>(0, R) == R) ? 0 : 1);
}();

long peakChildRssKb(const char* kernel, bool custom) {
    const pid_t pid = fork();
    if (pid == 0) {
        setenv("DPSYM_TEST_MEMORY_CHILD", kernel, 1);
        if (custom) setenv("DPSYM_TEST_MEMORY_CUSTOM", "1", 1);
        execl("/proc/self/exe", "test_kernels", static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    rusage u{};
    wait4(pid, &status, 0, &u);  // this child's own usage
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    return u.ru_maxrss;  // kB
}

TEST(Kernels, MemoryFollowsTheMaskNotTheRadius) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer's shadow memory inflates the resident size";
#endif
    for (const char* kernel : {"auto", "scalar"}) {
        const long kb = peakChildRssKb(kernel, false);
        ASSERT_GT(kb, 0) << kernel << ": the child failed";
        EXPECT_LT(kb, 100 * 1024) << kernel << ": peak resident " << kb << " kB";
    }
}

// A custom mask: its own (R+1)^2 bytes, and nothing of that order per thread.
TEST(Kernels, CustomMaskMemoryIsTheMaskItself) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer's shadow memory inflates the resident size";
#endif
    const long maskKb = static_cast<long>(kCustomRadius + 1) * (kCustomRadius + 1) / 1024;
    for (const char* kernel : {"auto", "scalar"}) {
        const long kb = peakChildRssKb(kernel, true);
        ASSERT_GT(kb, 0) << kernel << ": the child failed";
        EXPECT_LT(kb, maskKb + 64 * 1024) << kernel << ": peak resident " << kb << " kB, mask " << maskKb << " kB";
    }
}

}  // namespace
