// Unit tests of the symmetry detector's decision (dpsym::MotionDetector,
// docs/decision.md, "The symmetry detector's decision"): on synthetic
// panoramas a still noisy scene gives no detection, a moving symmetric object
// is detected where it is, a global gain step is not motion for the errors
// that see no gain (zscore, symmetry_difference), a person who stops stays
// detected by the reference errors; fewer than 3 reference signatures give
// no decision; the reference's other sources, reset and setParams.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/pipeline.hpp>  // MotionDetector; its decision is decision.hpp's evidence

#include "decision_scene.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace {

using dpsym::MotionDetector;
using dpsym::MotionDetectorParams;
using dpsym::MotionError;
using dpsym::MotionResult;

constexpr int kW = dpsym_test::kSceneW;
using dpsym_test::drawPerson;
using dpsym_test::frameOf;
using dpsym_test::room;

// The reference frames these tests give: 8, zscore 20 (its variance from a few
// signatures is noisy: docs/decision.md, "The symmetry detector's decision").
int references(MotionError error) { return error == MotionError::ZScore ? 20 : 8; }

MotionDetectorParams params(MotionError error, int referenceFrames = -1) {
    if (referenceFrames < 0) referenceFrames = references(error);
    MotionDetectorParams p;
    p.pipeline.symmetry.maxRadius = 16;  // a small panorama: a quick DPS
    p.motion.referenceFrames = referenceFrames;
    p.motion.error = error;
    p.motion.roiWidth = 16;
    p.motion.smoothing = 4;
    p.motion.confirmRadius = 32;
    return p;
}

const MotionError kErrors[] = {MotionError::Paper, MotionError::ZScore, MotionError::SignatureDifference,
                               MotionError::SymmetryDifference};

std::string nameOf(MotionError e) { return dpsym::detail::enumName(dpsym::detail::kMotionErrorNames, e); }

int circularDistance(int a, int b) {
    const int d = std::abs(a - b) % kW;
    return std::min(d, kW - d);
}

TEST(MotionDecision, AStillNoisySceneGivesNoDetectionAndADecisionOnEveryComparedFrame) {
    for (MotionError error : kErrors) {
        auto det = MotionDetector::create(params(error));
        cv::RNG rng(1);
        const cv::Mat base = room();
        int fired = 0;
        const int R = references(error);
        for (int i = 0; i < R + 72; ++i) {
            const MotionResult r = det->apply(frameOf(base, rng));
            if (i < R) {
                EXPECT_TRUE(r.isReference);
                EXPECT_FALSE(r.detected.has_value());
                EXPECT_TRUE(std::isnan(r.level));
                continue;
            }
            ASSERT_TRUE(r.detected.has_value()) << nameOf(error) << " frame " << i;
            EXPECT_TRUE(std::isfinite(r.level)) << nameOf(error) << " frame " << i;
            fired += *r.detected;
        }
        EXPECT_EQ(fired, 0) << nameOf(error);
    }
}

TEST(MotionDecision, AMovingSymmetricObjectIsDetectedWhereItIs) {
    for (MotionError error : kErrors) {
        auto det = MotionDetector::create(params(error));
        cv::RNG rng(2);
        const cv::Mat base = room();
        const int R = references(error);
        int detected = 0, on = 0, compared = 0;
        for (int i = 0; i < R + 32; ++i) {
            cv::Mat f = base.clone();
            const int c = 100 + 4 * (i - R - 2);
            if (i >= R + 2) drawPerson(f, c);
            const MotionResult r = det->apply(frameOf(f, rng));
            if (i < R + 4) continue;  // the reference, the entry and the first confirmation
            ++compared;
            ASSERT_TRUE(r.detected.has_value());
            if (*r.detected) {
                ++detected;
                on += circularDistance(r.roi.center, c) <= 16;  // the ROI overlaps the object
                EXPECT_GT(r.level, 0.0);
            }
        }
        EXPECT_GE(detected, compared - 1) << nameOf(error) << ": detected " << detected << " of " << compared;
        if (error != MotionError::SymmetryDifference)
            // the ROI of the signature errors trails the object on some frames (the axes it
            // covers and uncovers); the decision does not move it
            EXPECT_GT(2 * on, detected) << nameOf(error) << ": " << on << " of " << detected;
        else
            EXPECT_EQ(on, detected) << nameOf(error);
    }
}

// A global gain step is confirmed by no earlier frame: the step frame is not
// detected by zscore nor symmetry_difference, brighter or darker. After it:
// zscore detects no frame of the brighter scene (its median normalisation
// takes the rise); the darker one has lost some axes (lower contrast against
// the DPS threshold), which zscore sees on a few frames, and the
// frame-to-frame noise of S depends on the contrast, so symmetry_difference's
// calibration no longer fits either scene: neither is tested after the step
// (docs/decision.md: a new reference after a lasting change of exposure).
TEST(MotionDecision, AGlobalGainStepIsNotMotionAtTheStep) {
    for (MotionError error : {MotionError::ZScore, MotionError::SymmetryDifference}) {
        for (double gain : {0.7, 1.3}) {
            auto det = MotionDetector::create(params(error));
            cv::RNG rng(3);
            const cv::Mat base = room();
            const int R = references(error), step = R + 12;
            int fired = 0;
            for (int i = 0; i < R + 32; ++i) {
                const MotionResult r = det->apply(frameOf(base, rng, i >= step ? gain : 1.0));
                if (r.isReference) continue;
                if (i == step) {
                    EXPECT_FALSE(r.detected.value()) << nameOf(error) << " gain " << gain;
                }
                fired += r.detected.value();
            }
            if (error == MotionError::ZScore && gain > 1) {
                EXPECT_EQ(fired, 0) << "gain " << gain;
            }
        }
    }
}

TEST(MotionDecision, APersonWhoStopsStaysDetectedByTheReferenceErrors) {
    for (MotionError error : {MotionError::Paper, MotionError::ZScore}) {
        auto det = MotionDetector::create(params(error));
        cv::RNG rng(4);
        const cv::Mat base = room();
        const int R = references(error);
        int late = 0;
        for (int i = 0; i < R + 112; ++i) {
            cv::Mat f = base.clone();
            const int c = 100 + 4 * std::min(std::max(i - R - 2, 0), 10);  // walks in, stops at 140
            if (i >= R + 2) drawPerson(f, c);
            const MotionResult r = det->apply(frameOf(f, rng));
            if (i >= R + 32) {
                ASSERT_TRUE(r.detected.has_value());
                EXPECT_TRUE(*r.detected) << nameOf(error) << " frame " << i << " level " << r.level;
                late += *r.detected && circularDistance(r.roi.center, c) <= 12;
            }
        }
        EXPECT_EQ(late, 80) << nameOf(error);
    }
}

TEST(MotionDecision, FewerThanThreeReferenceSignaturesGiveNoDecision) {
    for (MotionError error : kErrors) {
        for (int n : {1, 2}) {
            auto det = MotionDetector::create(params(error, n));
            cv::RNG rng(5);
            const cv::Mat base = room();
            for (int i = 0; i < 12; ++i) {
                cv::Mat f = base.clone();
                if (i >= 6) drawPerson(f, 60 + 5 * i);
                const MotionResult r = det->apply(frameOf(f, rng));
                EXPECT_EQ(r.isReference, i < n);
                EXPECT_FALSE(r.detected.has_value()) << nameOf(error) << " n " << n << " frame " << i;
                EXPECT_TRUE(std::isnan(r.level));
                if (!r.isReference) {
                    EXPECT_FALSE(r.error.empty());  // the score as before
                }
            }
        }
    }
    // the default: one reference frame
    EXPECT_EQ(dpsym::MotionParams().referenceFrames, 1);
}

TEST(MotionDecision, ReferenceSignaturesAndFramesAddedLaterCalibrateIt) {
    const cv::Mat base = room();
    auto pipeline = dpsym::SignaturePipeline::create(params(MotionError::Paper).pipeline);
    cv::RNG rng(6);
    std::vector<cv::Mat> sigs(3);
    for (cv::Mat& s : sigs) pipeline->compute(frameOf(base, rng), s);
    auto det = MotionDetector::create(params(MotionError::Paper, 0));
    det->addReferenceSignature(sigs[0]);
    det->addReferenceSignature(sigs[1]);
    EXPECT_FALSE(det->apply(frameOf(base, rng)).detected.has_value());  // 2 signatures: no decision
    det->addReferenceSignature(sigs[2]);
    MotionResult r = det->apply(frameOf(base, rng));
    ASSERT_TRUE(r.detected.has_value());
    EXPECT_TRUE(std::isfinite(r.level));
    det->resetReference();  // forgets the calibration with the reference
    det->addReference(frameOf(base, rng));
    det->addReference(frameOf(base, rng));
    EXPECT_FALSE(det->apply(frameOf(base, rng)).detected.has_value());
    det->addReference(frameOf(base, rng));
    EXPECT_TRUE(det->apply(frameOf(base, rng)).detected.has_value());
    det->setParams(params(MotionError::Paper, 0));  // new parameters: no reference, no decision
    det->addReferenceSignature(sigs[0]);
    EXPECT_FALSE(det->apply(frameOf(base, rng)).detected.has_value());

    // symmetry_difference from signatures alone has no null evidence: no decision
    auto sd = MotionDetector::create(params(MotionError::SymmetryDifference, 0));
    sd->addReference(frameOf(base, rng));
    for (const cv::Mat& s : sigs) sd->addReferenceSignature(s);
    EXPECT_FALSE(sd->apply(frameOf(base, rng)).detected.has_value());
}

TEST(MotionDecision, TheSameStreamGivesTheSameDecisions) {
    const cv::Mat base = room();
    std::vector<cv::Mat> frames;
    cv::RNG rng(7);
    for (int i = 0; i < 30; ++i) {
        cv::Mat f = base.clone();
        if (i >= 15) drawPerson(f, 200 + 3 * i);
        frames.push_back(frameOf(f, rng));
    }
    auto a = MotionDetector::create(params(MotionError::ZScore));
    auto b = MotionDetector::create(params(MotionError::ZScore));
    for (const cv::Mat& f : frames) b->apply(f);
    b->resetReference();
    for (const cv::Mat& f : frames) {
        const MotionResult ra = a->apply(f), rb = b->apply(f);
        ASSERT_EQ(ra.detected.has_value(), rb.detected.has_value());
        if (ra.detected) {
            EXPECT_EQ(*ra.detected, *rb.detected);
            EXPECT_EQ(ra.level, rb.level);
        }
    }
}

TEST(MotionDecision, TheTrackerGetsOnlyDetectedFrames) {
    MotionDetectorParams p = params(MotionError::Paper);
    p.motion.tracker = true;
    auto det = MotionDetector::create(p);
    cv::RNG rng(8);
    const cv::Mat base = room();
    for (int i = 0; i < 40; ++i) {
        const MotionResult r = det->apply(frameOf(base, rng));
        if (r.isReference) continue;
        ASSERT_FALSE(*r.detected);
        EXPECT_TRUE(r.tracks.empty()) << "frame " << i;  // no measurement: no track
    }
}

TEST(MotionDecision, ParametersRoundTripAndAbsentKeysKeepTheirDefaults) {
    MotionDetectorParams p;
    p.motion.falseAlarmRate = 0.05;
    p.motion.confirm = false;
    p.motion.confirmRadius = 10;
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    p.write(out);
    const std::string text = out.releaseAndGetString();
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    MotionDetectorParams q;
    q.read(in.root());
    EXPECT_EQ(q.motion.falseAlarmRate, 0.05);
    EXPECT_FALSE(q.motion.confirm);
    EXPECT_EQ(q.motion.confirmRadius, 10);
    cv::FileStorage old("%YAML:1.0\nmotion:\n   reference_frames: 4\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
    MotionDetectorParams r;
    r.read(old.root());
    EXPECT_EQ(r.motion.referenceFrames, 4);
    EXPECT_EQ(r.motion.falseAlarmRate, 0.01);
    EXPECT_EQ(r.motion.sigmaFloor, 0.3);
    EXPECT_EQ(r.motion.noiseFloor, 0.25);
    EXPECT_EQ(r.motion.window, 60);
    EXPECT_EQ(r.motion.adaptRate, 0.05);
    EXPECT_EQ(r.motion.holdoff, 5);
    EXPECT_TRUE(r.motion.confirm);
    EXPECT_EQ(r.motion.confirmRadius, 64);
    MotionDetectorParams bad;
    bad.motion.falseAlarmRate = 0.7;
    EXPECT_THROW(bad.validate(), cv::Exception);
}

}  // namespace
