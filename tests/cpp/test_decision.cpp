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

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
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

// The fused detector written out with a fresh image for every step and the
// plain cv:: calls (docs/decision.md): L = log(median5(Q) + log_offset) -
// GaussianBlur(L, blur_sigma) in CV_32F, the evidences cv::absdiff and
// cv::reduce of the images the rule's lag apart (the lag rule's ROI score
// from cv::min of the changes against its base and the last frame), the
// structure evidence symmetryDifference of S; the decision state is the
// library's CalibratedDecision. The reference of the detector's buffers
// kept between frames and its one-pass column sums.
class ReferenceFused {
public:
    ReferenceFused(const dpsym::PipelineParams& pp, const FusedMotionParams& p) : pp_(pp), p_(p) {
        rules_.assign(p.lag > 1 ? 2 : 1, Rule());
        rules_.back().lag = p.lag;
    }

    MotionResult apply(const cv::Mat& P, const cv::Mat& Q) {
        MotionResult r;
        cv::Mat S;
        dpsym::panoramaSignature(P, r.signature, pp_, S);
        cv::Mat m, f, logs, blur;
        cv::medianBlur(Q, m, 5);
        m.convertTo(f, CV_32F, 1.0, p_.logOffset);
        cv::log(f, logs);
        cv::GaussianBlur(logs, blur, cv::Size(0, 0), p_.blurSigma);
        const cv::Mat L = logs - blur;
        const bool first = pastL_.empty();
        const int kept = static_cast<int>(pastL_.size());
        for (Rule& rule : rules_) {
            rule.eI = rule.eS = rule.eRecent = cv::Mat();
            if (first) continue;
            const int b = std::max(kept - rule.lag, 0);
            cv::Mat d, sum;
            cv::absdiff(pastL_[b], L, d);
            cv::reduce(d, sum, 0, cv::REDUCE_SUM, CV_64F);
            dpsym::smoothError(sum, rule.eI, p_.smoothing);
            if (rule.lag > 1) {
                cv::Mat d2, recent;
                cv::absdiff(pastL_.back(), L, d2);
                cv::reduce(cv::min(d, d2), recent, 0, cv::REDUCE_SUM, CV_64F);
                dpsym::smoothError(recent, rule.eRecent, p_.smoothing);
            }
            cv::Mat sd;
            dpsym::symmetryDifference(pastS_[b], S, sd);
            dpsym::smoothError(sd, rule.eS, p_.smoothing);
        }
        pastL_.push_back(L);
        pastS_.push_back(S);
        if (static_cast<int>(pastL_.size()) > p_.lag) {
            pastL_.pop_front();
            pastS_.pop_front();
        }
        bool reference = false;
        for (Rule& rule : rules_)
            reference = rule.decision.reference(first ? std::vector<cv::Mat>{} : std::vector<cv::Mat>{rule.eI, rule.eS},
                                                p_);
        if (reference) {
            r.isReference = true;
            return r;
        }
        const Rule* best = nullptr;
        bool still = true;
        for (Rule& rule : rules_) {
            decide(rule);
            still = still && rule.still;
        }
        for (const Rule& rule : rules_)
            if (!best || std::make_pair(rule.detected, rule.level) > std::make_pair(best->detected, best->level))
                best = &rule;
        r.error = best->out.error;
        r.score = best->out.score;
        r.roi = best->out.roi;
        r.rois = best->out.rois;
        r.detected = best->detected;
        r.level = best->level;
        for (Rule& rule : rules_)
            if (rule.decision.adapts(still, p_)) {
                rule.decision.evidence(0).adapt(rule.eI, rule.xI, p_.adaptRate, p_.noiseFloor, p_.window);
                rule.decision.evidence(1).adapt(rule.eS, dpsym::detail::logOfMax(rule.zS.ptr<double>(), rule.zS.cols),
                                                p_.adaptRate, p_.noiseFloor, p_.window);
            }
        return r;
    }

private:
    struct Rule {
        int lag = 1;
        dpsym::detail::CalibratedDecision decision{2};
        cv::Mat eI, eS, eRecent, zS;
        double xI = 0, level = 0;
        bool detected = false, still = true;
        MotionResult out;
    };
    void decide(Rule& rule) const {
        dpsym::detail::Evidence &I = rule.decision.evidence(0), &Sv = rule.decision.evidence(1);
        const cv::Mat zI = I.normalise(rule.eI);
        rule.zS = Sv.normalise(rule.eS);
        const int W = zI.cols;
        dpsym::detail::CalibratedDecision::setScore(rule.lag > 1 ? I.normalise(rule.eRecent) : zI, p_, rule.out);
        rule.out.error = zI;
        rule.xI = dpsym::detail::logOfMax(zI.ptr<double>(), W);
        double xS = -std::numeric_limits<double>::infinity();
        for (int d = 0; d < p_.roiWidth; ++d) xS = std::max(xS, rule.zS.ptr<double>()[(rule.out.roi.start + d) % W]);
        xS = std::log(std::max(xS, 1e-300));
        double muI, sdI, kI, muS, sdS, kS;
        I.stats(p_.sigmaFloor, p_.falseAlarmRate, muI, sdI, kI);
        Sv.stats(p_.structureSigmaFloor, p_.falseAlarmRate, muS, sdS, kS);
        const double levelI = (rule.xI - muI) / sdI, levelS = (xS - muS) / sdS;
        rule.detected = rule.decision.confirmed(levelI > kI && levelS > kS, zI, muI, sdI, kI, rule.out.roi.center, p_,
                                                rule.lag);
        rule.level = std::min(levelI, levelS);
        rule.still = !(levelI > kI) && !(levelS > kS);
    }

    dpsym::PipelineParams pp_;
    FusedMotionParams p_;
    std::vector<Rule> rules_;
    std::deque<cv::Mat> pastL_, pastS_;
};

void expectSameRow(const cv::Mat& a, const cv::Mat& b, const char* what) {
    ASSERT_EQ(a.empty(), b.empty()) << what;
    if (a.empty()) return;
    ASSERT_EQ(a.size(), b.size()) << what;
    ASSERT_EQ(a.type(), b.type()) << what;
    EXPECT_EQ(std::memcmp(a.ptr(), b.ptr(), a.total() * a.elemSize()), 0) << what << " differs";
}

void expectSameRoi(const dpsym::MotionRoi& a, const dpsym::MotionRoi& b) {
    EXPECT_EQ(a.center, b.center);
    EXPECT_EQ(a.start, b.start);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(std::memcmp(&a.bearing, &b.bearing, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a.error, &b.error, sizeof(double)), 0);
}

// a and b the same bit for bit; true when both are compared frames (with a
// decision), false for reference frames or when they disagree on that.
bool expectSameResult(const MotionResult& a, const MotionResult& b) {
    EXPECT_EQ(a.isReference, b.isReference);
    if (a.isReference != b.isReference) return false;
    expectSameRow(a.signature, b.signature, "signature");
    expectSameRow(a.error, b.error, "error");
    expectSameRow(a.score, b.score, "score");
    if (a.isReference) return false;
    expectSameRoi(a.roi, b.roi);
    EXPECT_EQ(a.rois.size(), b.rois.size());
    for (size_t k = 0; k < std::min(a.rois.size(), b.rois.size()); ++k) expectSameRoi(a.rois[k], b.rois[k]);
    EXPECT_TRUE(a.detected.has_value() && b.detected.has_value());
    if (!a.detected.has_value() || !b.detected.has_value()) return false;
    EXPECT_EQ(*a.detected, *b.detected);
    EXPECT_EQ(std::memcmp(&a.level, &b.level, sizeof(double)), 0) << a.level << " vs " << b.level;
    return true;
}

TEST(FusedMotionDetector, AStreamGivesBitForBitTheResultsOfThePlainCvCalls) {
    // movers entering, crossing and leaving, a lamp, the plain panorama not the equalised one; lag 1, 2 and 3;
    // then a reset and a stream of another size through the same detector (its kept buffers change size)
    for (int lag : {1, 2, 3}) {
        SCOPED_TRACE(lag);
        FusedMotionParams fp = smallParams();
        fp.lag = lag;
        fp.smoothing = lag == 2 ? 0 : 4;
        auto det = FusedMotionDetector::create(pipelineFor(), fp);
        int detected = 0, adaptedOrQuiet = 0;
        for (int stream = 0; stream < 2; ++stream) {
            SCOPED_TRACE(stream);
            ReferenceFused ref(pipelineFor(), fp);
            cv::RNG rng(40 + lag + 10 * stream);
            cv::Mat base = room(9 + stream);
            if (stream == 1) cv::resize(base, base, cv::Size(kW - 40, kH + 8));
            for (int i = 0; i < 70; ++i) {
                SCOPED_TRACE(i);
                cv::Mat f = base.clone();
                if (i >= 15 && i < 45) drawPerson(f, 60 + 5 * (i - 15));
                if (i >= 30 && i < 60) drawFaint(f, 250 - 2 * (i - 30), 25.0f);
                if (i >= 50) {
                    cv::Mat lamp = f.colRange(20, 80);
                    lamp *= 1.3;
                }
                const cv::Mat P = frameOf(f, rng);
                cv::Mat Q;
                P.convertTo(Q, CV_8U, 0.8, 12.0);  // another image than P: the evidences read Q, DPS reads P
                const MotionResult a = det->apply(P, Q), b = ref.apply(P, Q);
                if (!expectSameResult(a, b)) continue;
                detected += *a.detected;
                adaptedOrQuiet += !*a.detected;
            }
            det->reset();
        }
        EXPECT_GT(detected, 10);  // the stream exercises both outcomes
        EXPECT_GT(adaptedOrQuiet, 10);
    }
}

// The fused detector makes L on a thread of its own beside the pipeline when
// OpenCV has more than one thread (detail::besides): one thread and two give
// the same results bit for bit.
TEST(FusedMotionDetector, OneThreadAndTwoThreadsGiveTheSameResults) {
    const int threads = cv::getNumThreads();
    FusedMotionParams fp = smallParams();
    fp.lag = 3;
    auto one = FusedMotionDetector::create(pipelineFor(), fp), two = FusedMotionDetector::create(pipelineFor(), fp);
    cv::RNG rng(77);
    const cv::Mat base = room(3);
    int detected = 0;
    for (int i = 0; i < 50; ++i) {
        SCOPED_TRACE(i);
        cv::Mat f = base.clone();
        if (i >= 15 && i < 40) drawPerson(f, 50 + 6 * (i - 15));
        const cv::Mat P = frameOf(f, rng);
        cv::Mat Q;
        P.convertTo(Q, CV_8U, 0.9, 5.0);
        cv::setNumThreads(1);
        const MotionResult a = one->apply(P, Q);
        cv::setNumThreads(2);
        const MotionResult b = two->apply(P, Q);
        cv::setNumThreads(threads);
        if (!expectSameResult(a, b)) continue;
        detected += *a.detected;
    }
    EXPECT_GT(detected, 5);
}

TEST(Besides, RunsTheSideOnItsOwnThreadAndWaitsForItWhateverFails) {
    const int threads = cv::getNumThreads();
    const std::thread::id caller = std::this_thread::get_id();
    for (int n : {1, 2}) {
        SCOPED_TRACE(n);
        cv::setNumThreads(n);
        std::thread::id sideThread;
        int mainRan = 0, sideRan = 0;
        dpsym::detail::besides([&] { ++mainRan; }, [&] { ++sideRan; sideThread = std::this_thread::get_id(); });
        EXPECT_EQ(mainRan, 1);
        EXPECT_EQ(sideRan, 1);
        EXPECT_EQ(sideThread == caller, n == 1);  // one thread: one after the other on the caller's
        // main fails: besides throws only once the side is not running (one thread: it has not run)
        std::atomic<bool> sideDone(false);
        EXPECT_THROW(dpsym::detail::besides([] { throw std::runtime_error("main"); },
                                            [&] {
                                                std::this_thread::sleep_for(std::chrono::milliseconds(30));
                                                sideDone = true;
                                            }),
                     std::runtime_error);
        EXPECT_EQ(sideDone.load(), n > 1);
        // the side fails: its error reaches the caller, main has run
        mainRan = 0;
        try {
            dpsym::detail::besides([&] { ++mainRan; }, [] { CV_Error(cv::Error::StsBadArg, "side failed"); });
            ADD_FAILURE() << "no exception";
        } catch (const cv::Exception& e) {
            EXPECT_NE(std::string(e.what()).find("side failed"), std::string::npos) << e.what();
        }
        EXPECT_EQ(mainRan, 1);
    }
    cv::setNumThreads(threads);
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
