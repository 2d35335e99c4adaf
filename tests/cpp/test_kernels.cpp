// The lockstep kernels (detail/dps_lockstep.hpp) against the scalar
// reference kernel, bit for bit: every mask they serve, both borders, both
// orientations, 1 and 3 channels, every depth, integral and non-integral
// weights, thresholds at and around the 16-bit saturation bound; the choice
// of kernel; and memory that follows the mask, not max_radius^2.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/symmetry.hpp>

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

// Sets DPSYM_KERNEL for one scope.
struct KernelEnv {
    explicit KernelEnv(const char* value) {
        if (value) setenv("DPSYM_KERNEL", value, 1);
        else unsetenv("DPSYM_KERNEL");
    }
    ~KernelEnv() { unsetenv("DPSYM_KERNEL"); }
};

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
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepU16);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepU16);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_16U, 1), Kernel::LockstepDouble);
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_32F, 3), Kernel::LockstepDouble);
        p.w2 = 0.5;  // not integral
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepDouble);
        p.w2 = 2;
        p.threshold = 65535 - 2 * 255 * 3;  // T + max(w) * 255 * cn = 65535: past the bound
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepDouble);
        p.threshold -= 1;
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 3), Kernel::LockstepU16);
        p.threshold = std::numeric_limits<double>::infinity();
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::LockstepDouble);
        p.mask = MaskType::Custom;
        EXPECT_EQ(dpsym::detail::chooseKernel(p, CV_8U, 1), Kernel::Scalar);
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
    for (int run = 0; run < 16; ++run) {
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
        SCOPED_TRACE(describe(img, p));
        const Result ref = compute(img, p, "scalar");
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
    s += m == MaskType::None ? "_None" : m == MaskType::Band ? "_Band" : "_Sector";
    s += std::get<2>(info.param) == Border::Wrap ? "_Wrap" : "_Clip";
    s += std::get<3>(info.param) == Orientation::Horizontal ? "_Horizontal" : "_Vertical";
    return s;
}

INSTANTIATE_TEST_SUITE_P(AllKinds, LockstepVsScalar,
                         ::testing::Combine(::testing::Values(CV_8UC1, CV_8UC3, CV_16UC1, CV_32FC1, CV_32FC3),
                                            ::testing::Values(MaskType::None, MaskType::Band, MaskType::Sector),
                                            ::testing::Values(Border::Clip, Border::Wrap),
                                            ::testing::Values(Orientation::Vertical, Orientation::Horizontal)),
                         kernelCaseName);

// Around the bound of the 16-bit path: costs near 65535, thresholds just
// inside it (the u16 kernel runs) and just outside (the double one runs).
TEST(Kernels, SaturationBoundIsExact) {
    cv::RNG rng(65535);
    double costMax = 0;  // of the u16 runs
    for (int run = 0; run < 40; ++run) {
        const int cn = run % 2 ? 3 : 1;
        cv::Mat img(2, 240, CV_MAKETYPE(CV_8U, cn));
        rng.fill(img, cv::RNG::UNIFORM, 0, 256);  // large differences: costs grow fast
        SymmetryParams p;
        p.w1 = p.w2 = p.w3 = 40;
        p.threshold = 65535 - 40.0 * 255 * cn - rng.uniform(0, 3);  // u16 path, with 0..2 to spare, or past it
        p.mask = run % 3 == 0 ? MaskType::None : MaskType::Band;
        p.band = rng.uniform(1, 4);
        p.maxRadius = 119;
        p.border = run % 4 < 2 ? Border::Clip : Border::Wrap;
        SCOPED_TRACE(describe(img, p));
        const Kernel k = dpsym::detail::chooseKernel(p, CV_8U, cn);
        EXPECT_EQ(k, p.threshold + 40.0 * 255 * cn < 65535 ? Kernel::LockstepU16 : Kernel::LockstepDouble);
        const Result ref = compute(img, p, "scalar");
        for (const std::string& name : dpsym::availableKernels()) {
            SCOPED_TRACE("kernel " + name);
            EXPECT_EQ(differences(ref, compute(img, p, name.c_str())), 0);
        }
        double m = 0;
        cv::minMaxLoc(ref.cost, nullptr, &m);
        if (k == Kernel::LockstepU16) costMax = std::max(costMax, m);
    }
    EXPECT_GT(costMax, 60000) << "the u16 runs should reach costs near the bound";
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
const bool kMemoryChild = [] {
    const char* kernel = std::getenv("DPSYM_TEST_MEMORY_CHILD");
    if (!kernel) return false;
    setenv("DPSYM_KERNEL", kernel, 1);
    cv::Mat img(1, 40001, CV_8UC1), S;
    cv::RNG rng(1);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    SymmetryParams p;
    p.maxRadius = 20000;
    dpsym::computeSymmetry(img, S, p);
    std::_Exit(S.cols == 40001 ? 0 : 1);
}();

long peakChildRssKb(const char* kernel) {
    const pid_t pid = fork();
    if (pid == 0) {
        setenv("DPSYM_TEST_MEMORY_CHILD", kernel, 1);
        execl("/proc/self/exe", "test_kernels", static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return -1;
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    return u.ru_maxrss;  // the largest child so far, kB
}

TEST(Kernels, MemoryFollowsTheMaskNotTheRadius) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer's shadow memory inflates the resident size";
#endif
    for (const char* kernel : {"auto", "scalar"}) {
        const long kb = peakChildRssKb(kernel);
        ASSERT_GT(kb, 0) << kernel << ": the child failed";
        EXPECT_LT(kb, 100 * 1024) << kernel << ": peak resident " << kb << " kB";
    }
}

}  // namespace
