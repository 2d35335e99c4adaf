// Unit tests of the intensity detectors (dpsym/intensity.hpp, docs/decision.md,
// "Single-evidence detectors"): on synthetic panoramas each kind is quiet on
// sensor noise and detects a moving bright block where it is; the
// illumination-normalised kind ignores a global brightness step; the
// reference, reset, bad input and the parameter file.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds intensity.hpp

#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace {

using dpsym::IntensityKind;
using dpsym::IntensityMotionDetector;
using dpsym::IntensityMotionParams;
using dpsym::MotionResult;
using dpsym_test::expectCvError;

constexpr int kCols = 360, kRows = 48;

// A still scene: blurred uniform texture in 50..170 (fixed seed), CV_32F.
cv::Mat scene(uint64_t seed) {
    cv::Mat s(kRows, kCols, CV_32F);
    cv::RNG(seed).fill(s, cv::RNG::UNIFORM, 50, 170);
    cv::GaussianBlur(s, s, cv::Size(0, 0), 2.5);
    return s;
}

// A bright block of 16 columns (rows 6 .. kRows - 6) centred at column c.
void block(cv::Mat& s, int c) {
    for (int d = -8; d < 8; ++d) {
        const int x = ((c + d) % kCols + kCols) % kCols;
        s.col(x).rowRange(6, kRows - 6).setTo(220.0f);
    }
}

// The scene times gain plus Gaussian sensor noise (sd 2), as CV_8U.
cv::Mat shot(const cv::Mat& s, cv::RNG& rng, double gain = 1.0) {
    cv::Mat n(kRows, kCols, CV_32F), out;
    rng.fill(n, cv::RNG::NORMAL, 0, 2.0);
    cv::Mat f = s * gain + n;
    f.convertTo(out, CV_8U);
    return out;
}

IntensityMotionParams paramsOf(IntensityKind kind) {
    IntensityMotionParams p;
    p.kind = kind;
    p.roiWidth = 16;
    p.confirmRadius = 32;
    return p;
}

std::string nameOf(IntensityKind k) { return dpsym::detail::enumName(dpsym::detail::kIntensityKindNames, k); }

const IntensityKind kKinds[] = {IntensityKind::LogNorm, IntensityKind::Diff, IntensityKind::Mog2};

TEST(IntensityMotionParams, HasTheFusedDetectorsDecisionDefaults) {
    const IntensityMotionParams p;
    const dpsym::FusedMotionParams f;
    EXPECT_EQ(p.kind, IntensityKind::LogNorm);
    EXPECT_EQ(p.referenceFrames, 8);
    EXPECT_EQ(p.falseAlarmRate, 0.01);
    EXPECT_EQ(p.sigmaFloor, f.sigmaFloor);
    EXPECT_EQ(p.noiseFloor, 0.25);
    EXPECT_EQ(p.window, 60);
    EXPECT_EQ(p.holdoff, 5);
    EXPECT_TRUE(p.confirm);
    EXPECT_EQ(p.confirmRadius, 64);
    EXPECT_EQ(p.roiWidth, 32);
    EXPECT_EQ(p.blurSigma, f.blurSigma);
    EXPECT_EQ(p.logOffset, f.logOffset);
    EXPECT_EQ(p.history, 500);
    EXPECT_EQ(p.varThreshold, 16.0);
}

TEST(IntensityMotionDetector, TheReferenceGivesNoDecisionThenSensorNoiseIsQuiet) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        auto det = IntensityMotionDetector::create(paramsOf(kind));
        cv::RNG rng(11);
        const cv::Mat s = scene(1);
        int fired = 0;
        for (int i = 0; i < 80; ++i) {
            const MotionResult r = det->apply(shot(s, rng));
            if (i < 8) {
                EXPECT_TRUE(r.isReference);
                EXPECT_FALSE(r.detected.has_value());
                EXPECT_TRUE(std::isnan(r.level));
                EXPECT_TRUE(r.score.empty());
                EXPECT_EQ(det->getReferenceCount(), i + 1);
                continue;
            }
            ASSERT_FALSE(r.isReference);
            ASSERT_TRUE(r.detected.has_value());
            EXPECT_TRUE(std::isfinite(r.level));
            EXPECT_EQ(r.score.cols, kCols);
            EXPECT_EQ(r.roi.width, 16);
            ASSERT_EQ(r.rois.size(), 1u);
            EXPECT_TRUE(r.signature.empty());
            fired += *r.detected;
        }
        EXPECT_EQ(fired, 0);
    }
}

TEST(IntensityMotionDetector, AMovingBrightBlockIsDetectedWhereItIs) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        auto det = IntensityMotionDetector::create(paramsOf(kind));
        cv::RNG rng(12);
        const cv::Mat s = scene(2);
        // diff: the change is at the block's edges, where it moves in and out
        const int near = kind == IntensityKind::Diff ? 16 : 12;
        int detected = 0, on = 0, compared = 0;
        for (int i = 0; i < 40; ++i) {
            cv::Mat f = s.clone();
            const int c = 60 + 4 * (i - 12);
            if (i >= 12) block(f, c);
            const MotionResult r = det->apply(shot(f, rng));
            if (i < 14) continue;  // the reference, the still frames, the entry and its confirmation
            ++compared;
            if (*r.detected) {
                ++detected;
                const int d = std::abs(r.roi.center - c);
                on += std::min(d, kCols - d) <= near;
                EXPECT_GT(r.level, 0.0);
            }
        }
        EXPECT_EQ(detected, compared);
        EXPECT_EQ(on, detected);
    }
}

TEST(IntensityMotionDetector, TheNormalisedKindIgnoresAGlobalBrightnessStep) {
    for (double gain : {1.4, 0.7}) {
        auto det = IntensityMotionDetector::create(paramsOf(IntensityKind::LogNorm));
        cv::RNG rng(13);
        const cv::Mat s = scene(3);
        int fired = 0;
        for (int i = 0; i < 40; ++i) {
            const MotionResult r = det->apply(shot(s, rng, i >= 20 ? gain : 1.0));
            if (!r.isReference) fired += *r.detected;
        }
        EXPECT_EQ(fired, 0) << "gain " << gain;
    }
}

TEST(IntensityMotionDetector, WithoutConfirmationTheEntryFrameIsDetected) {
    IntensityMotionParams p = paramsOf(IntensityKind::LogNorm);
    p.confirm = false;
    auto det = IntensityMotionDetector::create(p);
    auto confirmed = IntensityMotionDetector::create(paramsOf(IntensityKind::LogNorm));
    cv::RNG rng(14);
    const cv::Mat s = scene(4);
    for (int i = 0; i < 13; ++i) {
        cv::Mat f = s.clone();
        if (i == 12) block(f, 200);
        const cv::Mat frame = shot(f, rng);
        const MotionResult a = det->apply(frame), b = confirmed->apply(frame);
        if (i < 8) continue;
        EXPECT_EQ(*a.detected, i == 12) << i;  // the block appears on frame 12
        EXPECT_FALSE(*b.detected) << i;        // nothing before it to confirm it
        EXPECT_EQ(a.level, b.level);
    }
}

TEST(IntensityMotionDetector, TheSameStreamGivesTheSameDecisionsAndResetStartsANewReference) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        std::vector<cv::Mat> frames;
        cv::RNG rng(15);
        const cv::Mat s = scene(5);
        for (int i = 0; i < 24; ++i) {
            cv::Mat f = s.clone();
            if (i >= 12) block(f, 40 + 5 * i);
            frames.push_back(shot(f, rng));
        }
        auto det = IntensityMotionDetector::create(paramsOf(kind));
        std::vector<double> levels;
        std::vector<int> first;
        for (const cv::Mat& f : frames) {
            const MotionResult r = det->apply(f);
            first.push_back(r.isReference ? -1 : *r.detected);
            levels.push_back(r.level);
        }
        det->reset();
        EXPECT_EQ(det->getReferenceCount(), 0);
        for (size_t i = 0; i < frames.size(); ++i) {
            const MotionResult r = det->apply(frames[i]);
            EXPECT_EQ(r.isReference ? -1 : int(*r.detected), first[i]) << i;
            if (!r.isReference) {
                EXPECT_EQ(r.level, levels[i]) << i;
            }
        }
        EXPECT_GT(std::count(first.begin(), first.end(), 1), 0);
    }
}

TEST(IntensityMotionDetector, BadInputIsAnErrorThatChangesNothing) {
    auto det = IntensityMotionDetector::create(paramsOf(IntensityKind::LogNorm));
    cv::RNG rng(16);
    const cv::Mat s = scene(6);
    det->apply(shot(s, rng));
    expectCvError([&] { det->apply(cv::Mat(kRows, kCols, CV_16U, cv::Scalar(3))); }, cv::Error::StsUnsupportedFormat,
                  "panorama must be 8-bit");
    expectCvError([&] { det->apply(cv::Mat(kRows, kCols, CV_8UC3, cv::Scalar::all(3))); },
                  cv::Error::StsUnsupportedFormat, "single-channel");
    expectCvError([&] { det->apply(cv::Mat()); }, cv::Error::StsBadArg, "panorama");
    expectCvError([&] { det->apply(cv::Mat(kRows, kCols + 2, CV_8U, cv::Scalar(3))); }, cv::Error::StsUnmatchedSizes,
                  "reset() starts a new stream");
    EXPECT_EQ(det->getReferenceCount(), 1);
    det->reset();
    det->apply(cv::Mat(kRows, kCols + 2, CV_8U, cv::Scalar(3)));  // a new stream may have another size
    EXPECT_EQ(det->getReferenceCount(), 1);

    IntensityMotionParams p;
    p.referenceFrames = 2;
    expectCvError([&] { IntensityMotionDetector::create(p); }, cv::Error::StsOutOfRange, "reference_frames");
    p = IntensityMotionParams();
    p.countOffset = 0;
    expectCvError([&] { IntensityMotionDetector::create(p); }, cv::Error::StsBadArg, "count_offset");
    p = IntensityMotionParams();
    p.roiWidth = 400;
    auto wide = IntensityMotionDetector::create(p);
    expectCvError([&] { wide->apply(shot(s, rng)); }, cv::Error::StsOutOfRange, "roi_width");
    p = IntensityMotionParams();
    p.smoothing = 200;
    auto smooth = IntensityMotionDetector::create(p);
    expectCvError([&] { smooth->apply(shot(s, rng)); }, cv::Error::StsOutOfRange, "smoothing");
    EXPECT_EQ(wide->getReferenceCount(), 0);
}

TEST(IntensityMotionParams, RoundTripsThroughAFileUnderItsNode) {
    IntensityMotionParams p;
    p.kind = IntensityKind::Mog2;
    p.falseAlarmRate = 0.002;
    p.confirm = false;
    p.history = 200;
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << IntensityMotionParams::kNodeName << "{";
    p.write(fs);
    fs << "}";
    const std::string text = fs.releaseAndGetString();
    EXPECT_NE(text.find("intensity_motion:"), std::string::npos) << text;
    EXPECT_NE(text.find("kind: mog2"), std::string::npos) << text;
    EXPECT_NE(text.find("reference_frames: 8"), std::string::npos) << text;
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    IntensityMotionParams q;
    q.read(in["intensity_motion"]);
    EXPECT_EQ(q.kind, IntensityKind::Mog2);
    EXPECT_EQ(q.falseAlarmRate, 0.002);
    EXPECT_FALSE(q.confirm);
    EXPECT_EQ(q.history, 200);
    EXPECT_EQ(IntensityMotionDetector::create(q)->getParams().history, 200);
}

}  // namespace
