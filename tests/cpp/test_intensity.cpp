// Unit tests of the intensity detectors (dpsym/intensity.hpp, docs/decision.md,
// "Single-evidence detectors"): on synthetic panoramas each kind is quiet on
// sensor noise and detects a moving bright block where it is; the frame's
// median ratio removes a global brightness step, confirmation a lamp step;
// the reference, reset, bad input and the parameter file.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds intensity.hpp

#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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

// n frames of scene(seed) with noise, the block centred at blockAt(i) on
// frame i (none when negative).
std::vector<cv::Mat> frames(uint64_t seed, int n, const std::function<int(int)>& blockAt) {
    cv::RNG rng(seed + 10);
    const cv::Mat s = scene(seed);
    std::vector<cv::Mat> out;
    for (int i = 0; i < n; ++i) {
        cv::Mat f = s.clone();
        if (blockAt(i) >= 0) block(f, blockAt(i));
        out.push_back(shot(f, rng));
    }
    return out;
}

// The detector's results on the frames, checking its reference count.
std::vector<MotionResult> results(IntensityMotionDetector& det, const std::vector<cv::Mat>& fs) {
    std::vector<MotionResult> out;
    for (const cv::Mat& f : fs) {
        const int before = det.getReferenceCount();
        out.push_back(det.apply(f));
        EXPECT_EQ(det.getReferenceCount(), std::min(before + 1, det.getParams().referenceFrames));
    }
    return out;
}

std::vector<MotionResult> stream(const IntensityMotionParams& p, uint64_t seed, int n,
                                 const std::function<int(int)>& blockAt) {
    return results(*IntensityMotionDetector::create(p), frames(seed, n, blockAt));
}

TEST(IntensityMotionDetector, TheReferenceGivesNoDecisionThenSensorNoiseIsQuiet) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        const std::vector<MotionResult> rs = stream(paramsOf(kind), 1, 80, [](int) { return -1; });
        for (int i = 0; i < 8; ++i) {
            EXPECT_TRUE(rs[i].isReference && !rs[i].detected.has_value() && std::isnan(rs[i].level)) << i;
            EXPECT_TRUE(rs[i].score.empty()) << i;
        }
        for (int i = 8; i < 80; ++i) {
            const MotionResult& r = rs[i];
            ASSERT_TRUE(!r.isReference && r.detected.has_value()) << i;
            EXPECT_FALSE(*r.detected) << i;
            EXPECT_TRUE(std::isfinite(r.level)) << i;
            EXPECT_EQ(r.score.cols, kCols);
            EXPECT_TRUE(r.roi.width == 16 && r.rois.size() == 1 && r.signature.empty()) << i;
        }
    }
}

TEST(IntensityMotionDetector, AMovingBrightBlockIsDetectedWhereItIs) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        const auto at = [](int i) { return i >= 12 ? 60 + 4 * (i - 12) : -1; };
        const std::vector<MotionResult> rs = stream(paramsOf(kind), 2, 40, at);
        // diff: the change is at the block's edges, where it moves in and out
        const int near = kind == IntensityKind::Diff ? 16 : 12;
        for (int i = 14; i < 40; ++i) {  // after the reference, the still frames, the entry and its confirmation
            ASSERT_TRUE(rs[i].detected.has_value()) << i;
            EXPECT_TRUE(*rs[i].detected) << i;
            const int d = std::abs(rs[i].roi.center - at(i));
            EXPECT_LE(std::min(d, kCols - d), near) << i;
            EXPECT_GT(rs[i].level, 0.0) << i;
        }
    }
}

// Detections on 40 frames of a still scene lit from frame 20 on by `light`.
int firedUnderALightStep(IntensityKind kind, bool confirm, const std::function<void(cv::Mat&)>& light) {
    IntensityMotionParams p = paramsOf(kind);
    p.confirm = confirm;
    auto det = IntensityMotionDetector::create(p);
    cv::RNG rng(13);
    const cv::Mat s = scene(3);
    int fired = 0;
    for (int i = 0; i < 40; ++i) {
        cv::Mat f = s.clone();
        if (i >= 20) light(f);
        const MotionResult r = det->apply(shot(f, rng));
        if (!r.isReference) fired += *r.detected;
    }
    return fired;
}

TEST(IntensityMotionDetector, AGlobalBrightnessStepIsNotMotionALampStepIsStoppedByConfirmation) {
    // a global step: the frame's median ratio divides it out (g), without confirmation too
    for (double gain : {1.4, 0.7})
        for (IntensityKind kind : {IntensityKind::LogNorm, IntensityKind::Diff})
            for (bool confirm : {true, false})
                EXPECT_EQ(firedUnderALightStep(kind, confirm, [&](cv::Mat& f) { f *= gain; }), 0)
                    << "gain " << gain << " " << nameOf(kind) << " confirm " << confirm;
    // a lamp on columns 200..260: one raw detection on the step, which confirmation stops
    const auto lamp = [](cv::Mat& f) {
        cv::Mat lit = f.colRange(200, 260);
        lit *= 1.6;
    };
    for (IntensityKind kind : {IntensityKind::LogNorm, IntensityKind::Diff}) {
        EXPECT_EQ(firedUnderALightStep(kind, false, lamp), 1) << nameOf(kind);
        EXPECT_EQ(firedUnderALightStep(kind, true, lamp), 0) << nameOf(kind);
    }
}

TEST(IntensityMotionDetector, WithoutConfirmationTheEntryFrameIsDetected) {
    IntensityMotionParams p = paramsOf(IntensityKind::LogNorm);
    p.confirm = false;
    const auto at = [](int i) { return i == 12 ? 200 : -1; };  // the block appears on frame 12
    const std::vector<MotionResult> a = stream(p, 4, 13, at), b = stream(paramsOf(IntensityKind::LogNorm), 4, 13, at);
    for (int i = 8; i < 13; ++i) {
        EXPECT_EQ(*a[i].detected, i == 12) << i;
        EXPECT_FALSE(*b[i].detected) << i;  // nothing before it to confirm it
        EXPECT_EQ(a[i].level, b[i].level);
    }
}

TEST(IntensityMotionDetector, TheSameStreamGivesTheSameDecisionsAndResetStartsANewReference) {
    for (IntensityKind kind : kKinds) {
        SCOPED_TRACE(nameOf(kind));
        const std::vector<cv::Mat> fs = frames(5, 24, [](int i) { return i >= 12 ? 40 + 5 * i : -1; });
        auto det = IntensityMotionDetector::create(paramsOf(kind));
        const std::vector<MotionResult> a = results(*det, fs);
        det->reset();
        EXPECT_EQ(det->getReferenceCount(), 0);
        const std::vector<MotionResult> b = results(*det, fs);
        int detected = 0;
        for (size_t i = 0; i < fs.size(); ++i) {
            EXPECT_EQ(a[i].isReference, b[i].isReference) << i;
            EXPECT_EQ(a[i].detected, b[i].detected) << i;
            EXPECT_TRUE(a[i].isReference || a[i].level == b[i].level) << i;
            detected += a[i].detected.value_or(false);
        }
        EXPECT_GT(detected, 0);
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
