// Issue 25, classes 5 and 6: numbers that broke the mathematics silently
// (each parameter has a range in which the result means something, and the
// arithmetic is scaled so that finite inputs give finite results), and a
// cost out of proportion (the normalized cost's wrapped blur is bounded by
// the image width). Every test here failed on the code before the fix.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>

#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using dpsym::MatchingCost;
using dpsym::SymmetryParams;
using dpsym_test::expectCvError;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

cv::Mat noiseImage(int rows, int cols, int seed) {
    cv::Mat img(rows, cols, CV_8UC1);
    cv::RNG rng(seed);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    return img;
}

// ---- class 5: SymmetryParams

TEST(Ranges, AFieldUnusedInThisModeIsStillANumber) {
    SymmetryParams p;  // mask band: sector unused; cost absolute: normalize_sigma unused
    for (double bad : {kNaN, kInf, -kInf}) {
        p = SymmetryParams();
        p.sector = bad;
        expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "sector must be a finite number");
        p = SymmetryParams();
        p.normalizeSigma = bad;
        expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "normalize_sigma must be a finite number");
    }
    // out of its range it is still accepted where unused (the mode decides)
    p = SymmetryParams();
    p.sector = -1;
    p.normalizeSigma = 0;
    p.validate();
}

TEST(Ranges, LogScaleIsWhereLevelsMeanSomething) {
    SymmetryParams p;
    for (double s : {dpsym::kMinLogScale, 32.0, dpsym::kMaxLogScale}) {
        p.logScale = s;
        p.validate();
    }
    for (double s : {1e10, 1000.5, 0.5, 1e-300}) {
        p.logScale = s;
        expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "log_scale must be in [1, 1000]");
    }
    // the example: at 1e10 the normalized cost image of noise was only 0 and 255
    p.cost = MatchingCost::Normalized;
    p.logScale = 1e10;
    cv::Mat q;
    expectCvError([&] { dpsym::computeCostImage(noiseImage(20, 40, 1), q, p); }, cv::Error::StsOutOfRange,
                  "log_scale");
}

TEST(Ranges, LogEpsilonIsWhereFloat32HoldsIt) {
    SymmetryParams p;
    for (double e : {dpsym::kMinLogEpsilon, 4.0, dpsym::kMaxLogEpsilon}) {
        p.logEpsilon = e;
        p.validate();
    }
    for (double e : {1e-300, 1e-7, 2e6, 1e300}) {
        p.logEpsilon = e;
        expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "log_epsilon must be in [1e-06, 1e+06]");
    }
}

TEST(Ranges, ASigmaTooSmallToAverageIsRefused) {
    SymmetryParams p;
    p.cost = MatchingCost::Normalized;
    p.normalizeSigma = 0.2;  // the example: every pixel 128, all perfectly symmetric
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "normalize_sigma must be in [0.5, 1000]");
    p.normalizeSigma = dpsym::kMinNormalizeSigma;
    p.validate();
    // at the smallest sigma, noise is not flat
    cv::Mat q;
    dpsym::computeCostImage(noiseImage(20, 40, 2), q, p);
    std::vector<int> levels(256, 0);
    for (int y = 0; y < q.rows; ++y)
        for (int x = 0; x < q.cols; ++x) levels[q.at<uchar>(y, x)] = 1;
    EXPECT_GT(std::count(levels.begin(), levels.end(), 1), 40);
}

// The same blur and logarithm in the motion detectors' lognorm: a sigma of
// 1e9 failed inside OpenCV with its bare assertion on the kernel size.
TEST(Ranges, TheMotionDetectorsBlurAndOffsetHaveTheSameRanges) {
    dpsym::FusedMotionParams f;
    dpsym::IntensityMotionParams i;
    f.validate();
    i.validate();
    for (double s : {1e9, 1000.5, 0.2}) {
        f = dpsym::FusedMotionParams();
        f.blurSigma = s;
        expectCvError([&] { f.validate(); }, cv::Error::StsOutOfRange, "blur_sigma must be in [0.5, 1000]");
        i = dpsym::IntensityMotionParams();
        i.blurSigma = s;
        expectCvError([&] { i.validate(); }, cv::Error::StsOutOfRange, "blur_sigma must be in [0.5, 1000]");
    }
    for (double e : {1e-300, 1e300}) {
        f = dpsym::FusedMotionParams();
        f.logOffset = e;
        expectCvError([&] { f.validate(); }, cv::Error::StsOutOfRange, "log_offset must be in [1e-06, 1e+06]");
        i = dpsym::IntensityMotionParams();
        i.logOffset = e;
        expectCvError([&] { i.validate(); }, cv::Error::StsOutOfRange, "log_offset must be in [1e-06, 1e+06]");
    }
}

// The decisions' floors: (0, 5] log units and variance_floor (0, 1e100]
// (docs/decision.md, "Ranges"); 1e300 was accepted (no frame could ever be
// detected; zscore's errors underflowed to 0).
TEST(Ranges, TheDecisionFloorsHaveUpperBounds) {
    for (double v : {5.0 + 1e-9, 1e300, kInf, kNaN}) {
        dpsym::FusedMotionParams f;
        f.sigmaFloor = v;
        expectCvError([&] { f.validate(); }, cv::Error::StsOutOfRange, "sigma_floor must be in (0, 5]");
        f = dpsym::FusedMotionParams();
        f.structureSigmaFloor = v;
        expectCvError([&] { f.validate(); }, cv::Error::StsOutOfRange, "structure_sigma_floor must be in (0, 5]");
        dpsym::IntensityMotionParams i;
        i.sigmaFloor = v;
        expectCvError([&] { i.validate(); }, cv::Error::StsOutOfRange, "sigma_floor must be in (0, 5]");
        dpsym::MotionParams m;
        m.sigmaFloor = v;
        expectCvError([&] { m.validate(); }, cv::Error::StsOutOfRange, "sigma_floor must be in (0, 5]");
    }
    dpsym::FusedMotionParams f;
    f.sigmaFloor = f.structureSigmaFloor = 5.0;  // the end of the range is in it
    f.validate();
    dpsym::MotionParams m;
    m.sigmaFloor = 5.0;
    m.varianceFloor = 1e100;
    m.validate();
    for (double v : {1.0000001e100, 1e300, kInf}) {
        m.varianceFloor = v;
        expectCvError([&] { m.validate(); }, cv::Error::StsOutOfRange, "variance_floor must be in (0, 1e+100]");
    }
    // the function takes the same range
    cv::Mat ref = (cv::Mat_<double>(1, 3) << 1, 2, 3), var = cv::Mat::zeros(1, 3, CV_64F), e;
    cv::Mat s = (cv::Mat_<double>(1, 3) << 1, 2, 4);
    expectCvError([&] { dpsym::zscoreError(ref, var, s, 1e300, e); }, cv::Error::StsBadArg,
                  "variance_floor must be in (0, 1e+100]");
    dpsym::zscoreError(ref, var, s, 1e100, e);
    EXPECT_EQ(e.at<double>(2), 1e-100);  // 1 / 1e100: still a normal double
}

// ---- class 5: CLAHE

TEST(Ranges, AClaheClipBeyondNoClippingIsRefused) {
    dpsym::PreprocessParams p;
    p.equalization = dpsym::Equalization::Clahe;
    p.claheClip = dpsym::kMaxClaheClip;  // a bin may hold a whole tile: no clipping
    p.validate();
    for (double c : {256.5, 1e4, 1e10}) {
        p.claheClip = c;
        expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "clahe_clip must be in (0, 256]");
        cv::Mat out;
        expectCvError([&] { dpsym::claheMasked(noiseImage(32, 32, 3), cv::noArray(), out, c, 2); },
                      cv::Error::StsOutOfRange, "clahe_clip must be in (0, 256]");
    }
}

// ---- class 5: place descriptors

// A descriptor with an exact power-of-two scale scores bit for bit as the
// descriptor itself; 1e300 and 1e-300 (not powers of two) to rounding.
TEST(Ranges, AHugeOrTinyDescriptorScoresAsItself) {
    cv::Mat d(2, 24, CV_64F);
    cv::RNG rng(4);
    rng.fill(d, cv::RNG::UNIFORM, 0.0, 50.0);
    dpsym::LocalisationParams lp;
    lp.bands = 2;
    for (const dpsym::PlaceDescriptor kind : {dpsym::PlaceDescriptor::Axes, dpsym::PlaceDescriptor::ColumnMeans}) {
        lp.descriptor = kind;
        const cv::Ptr<dpsym::PlaceMap> plain = dpsym::PlaceMap::create(lp);
        plain->add(d, "plain");
        const double self = plain->locate(d)[0].score;
        EXPECT_NEAR(self, 1.0, 1e-12);
        for (double scale : {std::ldexp(1.0, 900), std::ldexp(1.0, -900)}) {
            const cv::Ptr<dpsym::PlaceMap> m = dpsym::PlaceMap::create(lp);
            m->add(d * scale, "scaled");
            EXPECT_EQ(m->locate(d * scale)[0].score, self) << scale;  // the same bits
            EXPECT_EQ(m->locate(d)[0].score, self) << scale;
        }
        for (double scale : {1e300, 1e-300, 1e306}) {
            const cv::Ptr<dpsym::PlaceMap> m = dpsym::PlaceMap::create(lp);
            const cv::Mat big = d * scale;
            m->add(big, "scaled");
            const dpsym::PlaceMatch best = m->locate(big)[0];
            EXPECT_NEAR(best.score, 1.0, 1e-12) << scale;  // was 0
            EXPECT_EQ(best.shift, 0.0) << scale;
        }
    }
}

TEST(Ranges, AFourierDescriptorBeyondItsRangeIsRefused) {
    cv::Mat d(1, 24, CV_64F);
    cv::RNG rng(5);
    rng.fill(d, cv::RNG::UNIFORM, 0.0, 50.0);
    dpsym::LocalisationParams lp;
    lp.descriptor = dpsym::PlaceDescriptor::Fourier;
    lp.fourierCoefficients = 8;
    const cv::Ptr<dpsym::PlaceMap> m = dpsym::PlaceMap::create(lp);
    // the example: scaled by 1e306 its DFT overflowed and it scored NaN against itself
    for (double scale : {1e306, 1e300, 1e151}) {
        expectCvError([&] { m->add(d * scale, "huge"); }, cv::Error::StsOutOfRange,
                      "a fourier descriptor's values must be in [-1e+150, 1e+150]");
        EXPECT_EQ(m->size(), 0);
    }
    m->add(d * dpsym::detail::kMaxFourierValue / 50.0, "largest");
    const dpsym::PlaceMatch best = m->locate(d * dpsym::detail::kMaxFourierValue / 50.0)[0];
    EXPECT_TRUE(std::isfinite(best.score));
    EXPECT_EQ(best.score, 0.0);  // minus the L1 distance to itself
    expectCvError([&] { m->locate(d * 1e300); }, cv::Error::StsOutOfRange, "fourier descriptor");
}

// ---- class 5: the tracker

TEST(Ranges, TrackerNoisesHaveRanges) {
    dpsym::TrackerParams p;
    p.processNoise = dpsym::kMaxTrackerNoise;
    p.initialVelocityStd = dpsym::kMaxTrackerNoise;
    p.measurementNoise = dpsym::kMaxMeasurementNoise;
    p.validate();
    p.measurementNoise = dpsym::kMinMeasurementNoise;
    p.validate();
    struct Bad {
        double dpsym::TrackerParams::*field;
        double value;
        const char* message;
    };
    for (const Bad& b : {Bad{&dpsym::TrackerParams::processNoise, 1e200, "process_noise must be in [0, 1e+06]"},
                         Bad{&dpsym::TrackerParams::initialVelocityStd, 1e200,
                             "initial_velocity_std must be in [0, 1e+06]"},
                         Bad{&dpsym::TrackerParams::measurementNoise, 1e200,
                             "measurement_noise must be in [1e-06, 180]"},
                         Bad{&dpsym::TrackerParams::measurementNoise, 1e-200,
                             "measurement_noise must be in [1e-06, 180]"}}) {
        dpsym::TrackerParams q;
        q.*b.field = b.value;
        expectCvError([&] { q.validate(); }, cv::Error::StsOutOfRange, b.message);
        expectCvError([&] { dpsym::BearingTracker::create(q); }, cv::Error::StsOutOfRange, b.message);
    }
}

TEST(Ranges, ATimeStepThatOverflowsIsRefusedAndLeavesTheTracks) {
    const cv::Ptr<dpsym::BearingTracker> t = dpsym::BearingTracker::create();
    for (int i = 0; i < 4; ++i) t->update({{10.0 + i, 1.0}}, 0.1);
    const std::vector<dpsym::BearingTrack> before = t->tracks();
    ASSERT_EQ(before.size(), 1u);
    ASSERT_TRUE(before[0].confirmed);
    // the example: dt = 1e100 gave NaN tracks (Q = q^2 dt^4 / 4 is infinite)
    for (double dt : {1e100, 1e6 * (1 + 1e-15), 1e7}) {
        expectCvError([&] { t->update({{14.0, 1.0}}, dt); }, cv::Error::StsOutOfRange, "dt must be in (0, 1e+06]");
        const std::vector<dpsym::BearingTrack> after = t->tracks();
        ASSERT_EQ(after.size(), 1u);
        EXPECT_EQ(after[0].bearing, before[0].bearing);
        EXPECT_EQ(after[0].age, before[0].age);
    }
}

// The motion detector's frame rate gives the tracker its dt = 1 / frame_rate:
// a rate below 1e-6 fps made every compared frame fail in the tracker.
TEST(Ranges, AFrameRateIsAtLeastWhatTheTrackerTakes) {
    dpsym::MotionParams m;
    m.frameRate = 1.0 / dpsym::kMaxTrackerDt;
    m.validate();
    for (double rate : {1e-7, 1e-300}) {
        m.frameRate = rate;
        expectCvError([&] { m.validate(); }, cv::Error::StsOutOfRange, "frame_rate must be at least 1e-06");
    }
}

// At the ends of every range the tracks stay finite: the largest time step
// and noises, with and without measurements, until the track dies.
TEST(Ranges, TracksStayFiniteAtTheEndsOfTheRanges) {
    dpsym::TrackerParams p;
    p.processNoise = dpsym::kMaxTrackerNoise;
    p.initialVelocityStd = dpsym::kMaxTrackerNoise;
    p.measurementNoise = dpsym::kMinMeasurementNoise;
    p.gate = kInf;
    p.birthHits = 1;
    p.maxMisses = 50;
    for (double dt : {dpsym::kMaxTrackerDt, 1e-300}) {
        const cv::Ptr<dpsym::BearingTracker> t = dpsym::BearingTracker::create(p);
        for (int frame = 0; frame < 60; ++frame) {
            std::vector<dpsym::BearingMeasurement> ms;
            if (frame < 5 || frame % 7 == 0) ms.push_back({170.0 * std::sin(frame), 1.0});
            const std::vector<dpsym::BearingTrack> out = t->update(ms, dt);
            EXPECT_FALSE(out.empty()) << dt << " " << frame;  // no track was lost to rounding
            for (const dpsym::BearingTrack& tr : out) {
                EXPECT_TRUE(std::isfinite(tr.bearing) && std::isfinite(tr.velocity)) << dt << " " << frame;
                EXPECT_TRUE(std::isfinite(tr.bearingStd) && std::isfinite(tr.velocityStd)) << dt << " " << frame;
            }
        }
    }
}

// ---- class 6: the wrapped blur of normalized

// The Gaussian of normalized, written from docs/costs.md section 3:
// w_k = exp(-k^2 / (2 sigma^2)) for k = -r..r, r = ceil(3 sigma), divided by
// their sum.
std::vector<double> gaussian(double sigma) {
    const int r = static_cast<int>(std::ceil(3 * sigma));
    std::vector<double> w(2 * r + 1);
    double sum = 0;
    for (int k = -r; k <= r; ++k) sum += w[k + r] = std::exp(-0.5 * k * k / (sigma * sigma));
    for (double& v : w) v /= sum;
    return w;
}

// Reflect-101 of any index onto 0..n-1 (period 2n - 2; n = 1: 0).
int reflect101(int i, int n) {
    if (n == 1) return 0;
    const int period = 2 * n - 2;
    i = ((i % period) + period) % period;
    return i < n ? i : period - i;
}

// The normalized cost image by its definition, in double: along the rows
// circular (the whole Gaussian, the row repeated around the circle: tap k
// reads column (x + k) mod W), across the rows reflect-101.
cv::Mat referenceNormalizedWrap(const cv::Mat& img, double e, double s, double sigma) {
    const int H = img.rows, W = img.cols;
    const std::vector<double> w = gaussian(sigma);
    const int r = static_cast<int>(w.size() / 2);
    cv::Mat g(H, W, CV_64F), across(H, W, CV_64F), q(H, W, CV_8U);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) g.at<double>(y, x) = std::log(img.at<uchar>(y, x) + e);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double m = 0;
            for (int k = -r; k <= r; ++k) m += w[k + r] * g.at<double>(y, (((x + k) % W) + W) % W);
            across.at<double>(y, x) = m;
        }
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            double m = 0;
            for (int k = -r; k <= r; ++k) m += w[k + r] * across.at<double>(reflect101(y + k, H), x);
            q.at<uchar>(y, x) = cv::saturate_cast<uchar>(128 + s * (g.at<double>(y, x) - m));
        }
    return q;
}

// A Gaussian wider than the row is wrapped onto the row's W columns: at most
// W + 1 taps (the work per pixel bounded by the width, where it was 6 sigma),
// each the sum of the Gaussian's taps at its offset modulo W.
TEST(Ranges, TheWrappedGaussianHasAtMostWPlusOneTaps) {
    for (int W : {1, 2, 3, 8, 9}) {
        for (double sigma : {3.0, 40.0, dpsym::kMaxNormalizeSigma}) {
            const cv::Mat taps = dpsym::detail::wrappedGaussianTaps(W, sigma);
            ASSERT_EQ(taps.rows, 1);
            EXPECT_LE(taps.cols, W + 1);
            const int h = taps.cols / 2;
            const std::vector<double> w = gaussian(sigma);
            const int r = static_cast<int>(w.size() / 2);
            std::vector<double> byResidue(W, 0.0), fromTaps(W, 0.0);
            for (int k = -r; k <= r; ++k) byResidue[((k % W) + W) % W] += w[k + r];
            for (int d = -h; d <= h; ++d) fromTaps[((d % W) + W) % W] += taps.at<double>(0, h + d);
            for (int j = 0; j < W; ++j) EXPECT_NEAR(fromTaps[j], byResidue[j], 1e-12) << W << " " << sigma << " " << j;
        }
    }
}

// The case, small: a narrow image under wrap with a Gaussian many
// times its width gives the definition's cost image (it took 6 sigma + 1
// taps a pixel over a row tiled 6 sigma wide: 2000x1 at sigma 1000 took 20 s).
TEST(Ranges, ANarrowWrappedImageWithAWideGaussianIsTheDefinition) {
    SymmetryParams p;
    p.cost = MatchingCost::Normalized;
    p.border = dpsym::Border::Wrap;
    p.logScale = 200;  // many levels: a wrong mean shows
    int checked = 0;
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(1, 6), cv::Size(2, 5), cv::Size(3, 4), cv::Size(5, 1),
                                cv::Size(7, 3), cv::Size(12, 2)}) {
        for (double sigma : {0.5, 1.0, 2.5, 40.0, 300.0}) {
            p.normalizeSigma = sigma;
            const cv::Mat img = noiseImage(size.height, size.width, 10 * size.width + size.height);
            cv::Mat q;
            dpsym::computeCostImage(img, q, p);
            const cv::Mat want = referenceNormalizedWrap(img, p.logEpsilon, p.logScale, sigma);
            cv::Mat diff;
            cv::absdiff(q, want, diff);
            double worst;
            cv::minMaxLoc(diff, nullptr, &worst);
            EXPECT_LE(worst, 1.0) << size << " sigma " << sigma;  // float32 against double (docs/costs.md)
            ++checked;
        }
    }
    EXPECT_EQ(checked, 35);
}

}  // namespace
