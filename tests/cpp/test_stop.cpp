// Stopping DPS early (dpsym/stop.hpp): a requested stop throws dpsym::Stopped
// on every kernel, also when it arrives during one pixel with a huge radius
// and on the worker threads of the row loop; a token never requested changes
// nothing; scopes nest; everything that runs DPS stops through it.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>

#include "test_util.hpp"

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

using dpsym::MaskType;
using dpsym::SymmetryParams;
using Clock = std::chrono::steady_clock;

using dpsym_test::KernelEnv;

// A blank panorama row with mask none: every pixel grows to the full radius
// R, O(W R^2) cells (1x4001, R 2000: seconds on the AVX2 kernel on x86_64,
// far longer on the others), so a stop after 100 ms lands in the middle.
SymmetryParams endless(int radius) {
    SymmetryParams p;
    p.mask = MaskType::None;
    p.maxRadius = radius;
    p.border = dpsym::Border::Wrap;
    return p;
}

// Requests `stop` after `ms` and returns how long the call took after the
// request; the call must throw Stopped.
template <class F>
double secondsAfterStop(const dpsym::StopToken& stop, int ms, F&& call) {
    Clock::time_point requested;
    std::thread stopper([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(ms));
        requested = Clock::now();
        stop.requestStop();
    });
    bool stopped = false;
    try {
        const dpsym::StopScope scope(stop);
        call();
    } catch (const dpsym::Stopped&) {
        stopped = true;
    }
    const Clock::time_point end = Clock::now();
    stopper.join();
    EXPECT_TRUE(stopped) << "the call ended without throwing dpsym::Stopped";
    return std::chrono::duration<double>(end - requested).count();
}

TEST(Stop, ARequestBeforeTheCallThrowsStoppedAsACvException) {
    const dpsym::StopToken stop;
    stop.requestStop();
    const dpsym::StopScope scope(stop);
    cv::Mat img(4, 9, CV_8UC1, cv::Scalar(3)), S;
    try {
        dpsym::computeSymmetry(img, S, SymmetryParams());
        FAIL() << "no exception";
    } catch (const cv::Exception& e) {  // existing handlers of cv::Exception catch it
        EXPECT_NE(dynamic_cast<const dpsym::Stopped*>(&e), nullptr);
        EXPECT_EQ(e.code, cv::Error::StsError);
        EXPECT_NE(e.err.find("stop was requested"), std::string::npos) << e.err;
    }
    stop.reset();
    EXPECT_FALSE(stop.stopRequested());
    dpsym::computeSymmetry(img, S, SymmetryParams());  // after reset() it runs
    EXPECT_EQ(S.size(), img.size());
}

TEST(Stop, ATokenNeverRequestedChangesNothingOnAnyKernel) {
    cv::RNG rng(14);
    cv::Mat img(8, 301, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    img.rowRange(4, 8).setTo(cv::Scalar(7, 70, 200));  // blank rows: paths to the full radius
    SymmetryParams p;
    p.mask = MaskType::None;
    p.maxRadius = 100;  // past two 64-step polls
    p.border = dpsym::Border::Wrap;
    for (double T : {100.0, 1e6}) {  // 16-bit lanes, double lanes
        p.threshold = T;
        for (const std::string& k : dpsym::availableKernels()) {
            SCOPED_TRACE("kernel " + k + cv::format(", T %g", T));
            KernelEnv env(k);
            cv::Mat S0, PL0, PR0, C0, S1, PL1, PR1, C1;
            dpsym::computeSymmetry(img, S0, p, PL0, PR0, C0);
            const dpsym::StopToken stop;
            {
                const dpsym::StopScope scope(stop);
                dpsym::computeSymmetry(img, S1, p, PL1, PR1, C1);
            }
            EXPECT_EQ(cv::countNonZero(PL0 != PL1) + cv::countNonZero(PR0 != PR1) + cv::countNonZero(C0 != C1), 0);
            EXPECT_EQ(cv::norm(S0, cv::NORM_INF), 200.0);
        }
    }
}

TEST(Stop, AStopDuringOnePixelEndsTheCallOnEveryKernel) {
    // the largest radius: one block of lanes (or one scalar pixel) alone takes
    // seconds (x86_64, about 5 s), so only the polls inside the growing search
    // space end it in time
    const cv::Mat row(1, 2 * dpsym::kMaxRadiusLimit + 1, CV_8UC1, cv::Scalar(0));
    for (const std::string& k : dpsym::availableKernels()) {
        SCOPED_TRACE("kernel " + k);
        KernelEnv env(k);
        const dpsym::StopToken stop;
        cv::Mat S;
        const double late = secondsAfterStop(stop, 100, [&] { dpsym::computeSymmetry(row, S, endless(dpsym::kMaxRadiusLimit)); });
        // a poll comes every 64 steps: milliseconds
        EXPECT_LT(late, 1.0) << "seconds from the request to the end of the call";
        std::printf("[ kernel %s: ended %.1f ms after the stop request ]\n", k.c_str(), 1e3 * late);
    }
}

TEST(Stop, TheRowLoopsWorkerThreadsStopToo) {
    // rows in parallel: each row as long as the one above, so every thread is
    // in the middle of one when the stop comes
    const cv::Mat rows(8, 4001, CV_8UC1, cv::Scalar(0));
    const dpsym::StopToken stop;
    cv::Mat S;
    const double late = secondsAfterStop(stop, 100, [&] { dpsym::computeSymmetry(rows, S, endless(2000)); });
    EXPECT_LT(late, 3.0) << "seconds from the request to the end of the call";
}

TEST(Stop, ScopesNestAndTheInnermostCounts) {
    const dpsym::StopToken outer, inner;
    outer.requestStop();
    const cv::Mat img(3, 11, CV_8UC1, cv::Scalar(9));
    cv::Mat S;
    const dpsym::StopScope a(outer);
    {
        const dpsym::StopScope b(inner);
        dpsym::computeSymmetry(img, S, SymmetryParams());  // inner not requested: runs
    }
    EXPECT_THROW(dpsym::computeSymmetry(img, S, SymmetryParams()), dpsym::Stopped);
    // another thread has no scope: not stopped
    std::thread t([&] {
        cv::Mat s;
        EXPECT_NO_THROW(dpsym::computeSymmetry(img, s, SymmetryParams()));
    });
    t.join();
}

TEST(Stop, PipelinesAndTheMotionDetectorStopThroughDps) {
    cv::RNG rng(3);
    cv::Mat pano(32, 90, CV_8UC1);
    rng.fill(pano, cv::RNG::UNIFORM, 0, 256);
    dpsym::MotionDetectorParams mp;
    mp.motion.referenceFrames = 1;
    const cv::Ptr<dpsym::MotionDetector> det = dpsym::MotionDetector::create(mp);
    det->apply(pano);  // the reference
    const dpsym::StopToken stop;
    stop.requestStop();
    {
        const dpsym::StopScope scope(stop);
        cv::Mat sig;
        EXPECT_THROW(dpsym::panoramaSignature(pano, sig, dpsym::PipelineParams()), dpsym::Stopped);
        EXPECT_THROW(det->apply(pano), dpsym::Stopped);
    }
    // the stopped frame changed nothing: the next one is compared as usual
    EXPECT_EQ(det->getReferenceCount(), 1);
    const dpsym::MotionResult r = det->apply(pano);
    EXPECT_FALSE(r.isReference);
    EXPECT_EQ(cv::countNonZero(r.error != 0), 0);  // the same frame as the reference
}

}  // namespace
