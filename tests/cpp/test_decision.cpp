// Unit tests of the motion decision (dpsym/decision.hpp, docs/decision.md):
// the Student-t quantile against closed forms and printed tables, the
// prediction bound, and the fused detector on synthetic panoramas (a moving
// symmetric object is detected where it is; sensor noise, a global gain step
// and a lamp step are not), its reference, reset and bad input.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds decision.hpp

#include "decision_scene.hpp"
#include "test_util.hpp"

#include <cmath>
#include <vector>

namespace {

using dpsym::FusedMotionDetector;
using dpsym::FusedMotionParams;
using dpsym::MotionResult;
using dpsym_test::expectCvError;

const double kPi = std::acos(-1.0);

// ---------------------------------------------------------------- the t quantile

TEST(StudentT, MatchesTheClosedFormsOfOneAndTwoDegreesOfFreedom) {
    for (double p : {0.001, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95, 0.99, 0.999}) {
        // df 1: the Cauchy quantile tan(pi (p - 1/2)); df 2: (2p - 1) / sqrt(2 p (1 - p))
        EXPECT_NEAR(dpsym::detail::studentTQuantile(p, 1.0), std::tan(kPi * (p - 0.5)), 1e-8) << p;
        EXPECT_NEAR(dpsym::detail::studentTQuantile(p, 2.0), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-9) << p;
    }
}

TEST(StudentT, MatchesPrintedTables) {
    // t(p; df) as printed in statistical tables (six decimals)
    struct Row { double p, df, t; };
    for (const Row& r : {Row{0.975, 1, 12.706205}, Row{0.99, 6, 3.142668}, Row{0.975, 30, 2.042272},
                         Row{0.999, 10, 4.143700}, Row{0.99, 60, 2.390119}, Row{0.95, 120, 1.657651},
                         Row{0.995, 5, 4.032143}}) {
        EXPECT_NEAR(dpsym::detail::studentTQuantile(r.p, r.df), r.t, 2e-6) << r.p << " " << r.df;
        EXPECT_NEAR(dpsym::detail::studentTQuantile(1 - r.p, r.df), -r.t, 2e-6);
    }
    // many degrees of freedom: the normal quantile z(0.99) = 2.326348
    EXPECT_NEAR(dpsym::detail::studentTQuantile(0.99, 1e7), 2.326348, 2e-6);
}

TEST(StudentT, BadArgumentsAreErrors) {
    expectCvError([] { dpsym::detail::studentTQuantile(0.0, 3); }, cv::Error::StsOutOfRange, "p must be in (0, 1)");
    expectCvError([] { dpsym::detail::studentTQuantile(1.0, 3); }, cv::Error::StsOutOfRange, "p must be in (0, 1)");
    expectCvError([] { dpsym::detail::studentTQuantile(0.9, 0); }, cv::Error::StsOutOfRange, "degrees of freedom");
    expectCvError([] { dpsym::predictionBound(1, 0.01); }, cv::Error::StsOutOfRange, "at least 2 values");
}

TEST(PredictionBound, IsTheTQuantileWidenedForTheNextValue) {
    EXPECT_NEAR(dpsym::predictionBound(7, 0.01), 3.142668 * std::sqrt(8.0 / 7.0), 1e-5);
    EXPECT_NEAR(dpsym::predictionBound(61, 0.01), 2.390119 * std::sqrt(62.0 / 61.0), 1e-5);
    // a larger sample or a larger false-alarm rate: a lower bound
    EXPECT_GT(dpsym::predictionBound(7, 0.01), dpsym::predictionBound(60, 0.01));
    EXPECT_GT(dpsym::predictionBound(7, 0.01), dpsym::predictionBound(7, 0.05));
}

// ---------------------------------------------------------------- synthetic scenes

constexpr int kW = dpsym_test::kSceneW, kH = dpsym_test::kSceneH;
using dpsym_test::drawPerson;
using dpsym_test::frameOf;
using dpsym_test::room;

FusedMotionParams smallParams() {
    FusedMotionParams p;
    p.roiWidth = 16;
    p.confirmRadius = 32;
    return p;
}

dpsym::PipelineParams pipelineFor() {
    dpsym::PipelineParams pp;
    pp.symmetry.maxRadius = 16;  // a small panorama: a quick DPS
    return pp;
}

TEST(FusedMotionDetector, TheReferenceGivesNoDecisionThenStillFramesAreQuiet) {
    auto det = FusedMotionDetector::create(pipelineFor(), smallParams());
    cv::RNG rng(1);
    const cv::Mat base = room();
    int fired = 0;
    for (int i = 0; i < 80; ++i) {
        MotionResult r = det->apply(frameOf(base, rng));
        if (i < 8) {
            EXPECT_TRUE(r.isReference);
            EXPECT_FALSE(r.detected.has_value());
            EXPECT_TRUE(std::isnan(r.level));
            EXPECT_EQ(det->getReferenceCount(), i + 1);
            continue;
        }
        ASSERT_FALSE(r.isReference);
        ASSERT_TRUE(r.detected.has_value());
        EXPECT_TRUE(std::isfinite(r.level));
        EXPECT_EQ(r.score.cols, kW);
        EXPECT_EQ(r.roi.width, 16);
        fired += *r.detected;
    }
    EXPECT_EQ(fired, 0);
}

TEST(FusedMotionDetector, AMovingSymmetricObjectIsDetectedWhereItIs) {
    auto det = FusedMotionDetector::create(pipelineFor(), smallParams());
    cv::RNG rng(2);
    const cv::Mat base = room();
    int detected = 0, on = 0, compared = 0;
    for (int i = 0; i < 40; ++i) {
        cv::Mat f = base.clone();
        const int c = 100 + 4 * (i - 10);
        if (i >= 10) drawPerson(f, c);
        MotionResult r = det->apply(frameOf(f, rng));
        if (i < 12) continue;  // the reference, the entry and the first confirmation
        ++compared;
        ASSERT_TRUE(r.detected.has_value());
        if (*r.detected) {
            ++detected;
            const int d = std::abs(r.roi.center - c);
            on += std::min(d, kW - d) <= 12;
            EXPECT_GT(r.level, 0.0);
        }
    }
    EXPECT_GE(detected, compared - 1) << "detected " << detected << " of " << compared;
    EXPECT_EQ(on, detected);
}

// A faint, narrow bar (+amp over the room, 5 columns) at column c.
void drawFaint(cv::Mat& f, int c, float amp) {
    for (int d = -2; d <= 2; ++d) {
        const int x = ((c + d) % kW + kW) % kW;
        for (int y = 20; y < kH - 10; ++y) f.at<float>(y, x) += amp;
    }
}

// How many of frames 14..59 each lag detects, for a faint bar moving `speed` columns a frame from frame 10.
std::vector<int> detectionsByLag(double speed, float amp, std::vector<int>* onTarget = nullptr) {
    std::vector<int> out;
    for (int lag : {1, 3}) {
        FusedMotionParams fp = smallParams();
        fp.lag = lag;
        auto det = FusedMotionDetector::create(pipelineFor(), fp);
        cv::RNG rng(11);
        const cv::Mat base = room(5);
        int detected = 0, on = 0;
        for (int i = 0; i < 60; ++i) {
            cv::Mat f = base.clone();
            const int c = static_cast<int>(std::lround(120 + speed * (i - 10)));
            if (i >= 10) drawFaint(f, c, amp);
            MotionResult r = det->apply(frameOf(f, rng));
            if (i < 14 || !*r.detected) continue;
            ++detected;
            const int d = std::abs(r.roi.center - c);
            on += std::min(d, kW - d) <= 10;
        }
        out.push_back(detected);
        if (onTarget) onTarget->push_back(on);
    }
    return out;
}

TEST(FusedMotionDetector, TheSlowRuleFindsASlowFaintMoverTheFrameToFrameRuleMisses) {
    std::vector<int> on;
    const std::vector<int> n = detectionsByLag(1.0, 10.0f, &on);  // a column a frame, 10 grey levels
    EXPECT_GE(n[1], 40) << "lag 3 detects " << n[1] << " of 46";
    EXPECT_LT(n[0], n[1] / 2) << "lag 1 alone detects " << n[0] << ", lag 3 " << n[1];
    EXPECT_EQ(on[1], n[1]) << "the ROI is on the bar whenever it fires";
}

TEST(FusedMotionDetector, AFastMoverIsWhereItIsNowNotWhereItWasLagFramesAgo) {
    // 6 columns a frame: over 3 frames the bar moves 18 columns, farther than its width
    std::vector<int> on;
    const std::vector<int> n = detectionsByLag(6.0, 60.0f, &on);
    EXPECT_GE(n[1], 44);
    EXPECT_EQ(on[1], n[1]);
}

TEST(FusedMotionDetector, AGlobalGainStepAndALampStepAreNotMotion) {
    for (int kind = 0; kind < 2; ++kind) {
        auto det = FusedMotionDetector::create(pipelineFor(), smallParams());
        cv::RNG rng(3 + kind);
        cv::Mat base = room();
        int fired = 0;
        for (int i = 0; i < 40; ++i) {
            cv::Mat f = base.clone();
            if (i >= 20) {
                if (kind == 0) {
                    f *= 1.4;  // an exposure jump
                } else {       // a lamp lighting the columns 200..260 from frame 20 on
                    cv::Mat roi = f.colRange(200, 260);
                    roi *= 1.6;
                }
            }
            MotionResult r = det->apply(frameOf(f, rng));
            if (!r.isReference) fired += *r.detected;
        }
        EXPECT_EQ(fired, 0) << (kind == 0 ? "gain step" : "lamp step");
    }
}

TEST(FusedMotionDetector, TheSameStreamGivesTheSameDecisionsAndResetStartsANewReference) {
    const cv::Mat base = room();
    std::vector<cv::Mat> frames;
    cv::RNG rng(4);
    for (int i = 0; i < 24; ++i) {
        cv::Mat f = base.clone();
        if (i >= 12) drawPerson(f, 40 + 5 * i);
        frames.push_back(frameOf(f, rng));
    }
    auto a = FusedMotionDetector::create(pipelineFor(), smallParams());
    std::vector<int> first;
    for (const cv::Mat& f : frames) {
        MotionResult r = a->apply(f);
        first.push_back(r.isReference ? -1 : *r.detected);
    }
    a->reset();
    EXPECT_EQ(a->getReferenceCount(), 0);
    for (size_t i = 0; i < frames.size(); ++i) {
        MotionResult r = a->apply(frames[i]);
        EXPECT_EQ(r.isReference ? -1 : int(*r.detected), first[i]) << i;
    }
    EXPECT_GT(std::count(first.begin(), first.end(), 1), 0);
}

TEST(FusedMotionDetector, BadInputIsAnErrorThatChangesNothing) {
    auto det = FusedMotionDetector::create(pipelineFor(), smallParams());
    cv::RNG rng(5);
    const cv::Mat base = room();
    det->apply(frameOf(base, rng));
    expectCvError([&] { det->apply(cv::Mat(kH, kW, CV_16U, cv::Scalar(3))); }, cv::Error::StsUnsupportedFormat,
                  "panorama must be 8-bit");
    expectCvError([&] { det->apply(cv::Mat(kH, kW + 2, CV_8U, cv::Scalar(3))); }, cv::Error::StsUnmatchedSizes,
                  "reset() starts a new stream");
    expectCvError([&] { det->apply(frameOf(base, rng), cv::Mat(kH, kW - 1, CV_8U)); }, cv::Error::StsUnmatchedSizes,
                  "plain panorama");
    EXPECT_EQ(det->getReferenceCount(), 1);
    FusedMotionParams p;
    p.referenceFrames = 2;
    expectCvError([&] { FusedMotionDetector::create(dpsym::PipelineParams(), p); }, cv::Error::StsOutOfRange,
                  "reference_frames");
    p = FusedMotionParams();
    p.roiWidth = 400;
    auto wide = FusedMotionDetector::create(pipelineFor(), p);
    expectCvError([&] { wide->apply(frameOf(base, rng)); }, cv::Error::StsOutOfRange, "roi_width");
}

TEST(FusedMotionParams, RoundTripsThroughAFile) {
    FusedMotionParams p;
    p.falseAlarmRate = 0.002;
    p.confirm = false;
    p.window = 90;
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "fused" << "{";
    p.write(fs);
    fs << "}";
    const std::string text = fs.releaseAndGetString();
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    FusedMotionParams q;
    q.read(in["fused"]);
    EXPECT_EQ(q.falseAlarmRate, 0.002);
    EXPECT_FALSE(q.confirm);
    EXPECT_EQ(q.window, 90);
}

}  // namespace
