// Unit tests of the bearing tracker (dpsym/tracking.hpp, docs/tracking.md):
// the Kalman steps against a plain-loop filter written from the equations,
// the wrap at the seam, gating, birth and death, two crossing targets, bad
// input and parameter files.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds tracking.hpp

#include "test_util.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

namespace {

using dpsym::BearingMeasurement;
using dpsym::BearingTrack;
using dpsym::BearingTracker;
using dpsym::TrackerParams;
using dpsym_test::expectCvError;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- reference

// Written independently of the library: floor instead of fmod.
double refWrap(double a) { return a - 360.0 * std::floor((a + 180.0) / 360.0); }

// The textbook Kalman filter on [bearing, velocity], plain loops.
struct RefKalman {
    double x[2];
    double P[2][2];

    RefKalman(double z, double R, double v0) : x{z, 0.0}, P{{R, 0.0}, {0.0, v0 * v0}} {}

    void predict(double dt, double a) {
        const double F[2][2] = {{1.0, dt}, {0.0, 1.0}};
        const double Q[2][2] = {{a * a * dt * dt * dt * dt / 4, a * a * dt * dt * dt / 2},
                                {a * a * dt * dt * dt / 2, a * a * dt * dt}};
        double nx[2] = {0, 0};
        for (int i = 0; i < 2; ++i)
            for (int k = 0; k < 2; ++k) nx[i] += F[i][k] * x[k];
        double FP[2][2] = {{0, 0}, {0, 0}}, nP[2][2] = {{0, 0}, {0, 0}};
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k) FP[i][j] += F[i][k] * P[k][j];
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                for (int k = 0; k < 2; ++k) nP[i][j] += FP[i][k] * F[j][k];
                nP[i][j] += Q[i][j];
            }
        x[0] = refWrap(nx[0]);
        x[1] = nx[1];
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) P[i][j] = nP[i][j];
    }
    // The innovation's variance and the wrapped innovation of z.
    double S(double R) const { return P[0][0] + R; }
    double innovation(double z) const { return refWrap(z - x[0]); }

    void correct(double z, double R) {
        const double y = innovation(z), s = S(R);
        const double K[2] = {P[0][0] / s, P[1][0] / s};
        const double HP[2] = {P[0][0], P[0][1]};
        x[0] = refWrap(x[0] + K[0] * y);
        x[1] = x[1] + K[1] * y;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) P[i][j] -= K[i] * HP[j];
    }
};

std::vector<BearingMeasurement> at(std::initializer_list<double> bearings) {
    std::vector<BearingMeasurement> m;
    for (double b : bearings) m.push_back({b, 0.0});
    return m;
}

const BearingTrack* find(const std::vector<BearingTrack>& tracks, int id) {
    for (const BearingTrack& t : tracks)
        if (t.id == id) return &t;
    return nullptr;
}

// ---------------------------------------------------------------- Kalman steps

TEST(Tracker, DefaultsAreValid) {
    const TrackerParams p;
    EXPECT_NO_THROW(p.validate());
    EXPECT_EQ(p.processNoise, 60.0);
    EXPECT_EQ(p.measurementNoise, 5.0);
    EXPECT_EQ(p.gate, 3.0);
    EXPECT_EQ(p.birthHits, 3);
    EXPECT_EQ(p.birthWindow, 5);
    EXPECT_EQ(p.maxMisses, 10);
    EXPECT_EQ(p.initialVelocityStd, 45.0);
    EXPECT_EQ(p.maxTracks, 16);
}

TEST(Tracker, OneStepByHand) {
    // birth at 10 deg, then 12 deg after 0.1 s; a = 60, r = 5, v0 = 45:
    // P- = [[25 + 0.01*2025 + 3600e-4/4, 0.1*2025 + 3600e-3/2], [., 2025 + 36]]
    //    = [[45.34, 204.3], [204.3, 2061]], S = 70.34, y = 2
    auto tracker = BearingTracker::create();
    auto t0 = tracker->update(at({10.0}), 0.1);
    ASSERT_EQ(t0.size(), 1u);
    EXPECT_EQ(t0[0].id, 1);
    EXPECT_EQ(t0[0].bearing, 10.0);
    EXPECT_EQ(t0[0].velocity, 0.0);
    EXPECT_EQ(t0[0].bearingStd, 5.0);
    EXPECT_EQ(t0[0].velocityStd, 45.0);
    EXPECT_EQ(t0[0].age, 1);
    EXPECT_EQ(t0[0].hits, 1);
    EXPECT_FALSE(t0[0].confirmed);

    auto t1 = tracker->update(at({12.0}), 0.1);
    ASSERT_EQ(t1.size(), 1u);
    const double S = 45.34 + 25.0;
    EXPECT_NEAR(t1[0].bearing, 10.0 + 45.34 / S * 2.0, 1e-12);
    EXPECT_NEAR(t1[0].velocity, 204.3 / S * 2.0, 1e-12);
    EXPECT_NEAR(t1[0].bearingStd, std::sqrt(45.34 - 45.34 * 45.34 / S), 1e-12);
    EXPECT_NEAR(t1[0].velocityStd, std::sqrt(2061.0 - 204.3 * 204.3 / S), 1e-12);
    EXPECT_EQ(t1[0].age, 2);
    EXPECT_EQ(t1[0].hits, 2);
    EXPECT_EQ(t1[0].misses, 0);
}

TEST(Tracker, KalmanStepsMatchThePlainFilter) {
    TrackerParams p;
    p.gate = kInf;  // every measurement updates the one track
    p.birthHits = 1;
    p.birthWindow = 1;
    p.maxMisses = 100;
    p.processNoise = 35.0;
    p.measurementNoise = 3.0;
    p.initialVelocityStd = 20.0;
    auto tracker = BearingTracker::create(p);
    const double R = 9.0;

    // bearings near the seam, varying dt, two frames without a measurement
    const std::vector<double> zs = {170.0, 173.5, 176.0, kNaN, 179.5, -177.0, kNaN, -171.0, -168.5, -166.0};
    const std::vector<double> dts = {0.1, 0.1, 0.05, 0.1, 0.2, 0.1, 0.033, 0.1, 0.1, 0.07};
    RefKalman ref(zs[0], R, p.initialVelocityStd);
    tracker->update(at({zs[0]}), dts[0]);
    for (size_t k = 1; k < zs.size(); ++k) {
        SCOPED_TRACE(k);
        ref.predict(dts[k], p.processNoise);
        std::vector<BearingTrack> t;
        if (std::isnan(zs[k])) {
            t = tracker->update({}, dts[k]);
        } else {
            ref.correct(zs[k], R);
            t = tracker->update(at({zs[k]}), dts[k]);
        }
        ASSERT_EQ(t.size(), 1u);
        EXPECT_EQ(t[0].id, 1);
        EXPECT_NEAR(t[0].bearing, ref.x[0], 1e-9);
        EXPECT_NEAR(t[0].velocity, ref.x[1], 1e-9);
        EXPECT_NEAR(t[0].bearingStd, std::sqrt(ref.P[0][0]), 1e-9);
        EXPECT_NEAR(t[0].velocityStd, std::sqrt(ref.P[1][1]), 1e-9);
        EXPECT_GE(t[0].bearing, -180.0);
        EXPECT_LT(t[0].bearing, 180.0);
        EXPECT_EQ(t[0].age, static_cast<int>(k) + 1);
        EXPECT_EQ(t[0].misses, std::isnan(zs[k]) ? 1 : 0);
    }
    EXPECT_GT(tracker->tracks()[0].velocity, 0.0);
}

// ---------------------------------------------------------------- the seam

TEST(Tracker, WrapBearing) {
    EXPECT_EQ(dpsym::wrapBearing(0.0), 0.0);
    EXPECT_EQ(dpsym::wrapBearing(180.0), -180.0);
    EXPECT_EQ(dpsym::wrapBearing(-180.0), -180.0);
    EXPECT_EQ(dpsym::wrapBearing(181.0), -179.0);
    EXPECT_EQ(dpsym::wrapBearing(-181.0), 179.0);
    EXPECT_EQ(dpsym::wrapBearing(540.0), -180.0);
    EXPECT_EQ(dpsym::wrapBearing(-179.0 - 179.0), 2.0);
    EXPECT_EQ(dpsym::wrapBearing(719.5), -0.5);
    const double tiny = dpsym::wrapBearing(-1e-300 - 180.0);  // fmod rounds up to 360
    EXPECT_GE(tiny, -180.0);
    EXPECT_LT(tiny, 180.0);
}

TEST(Tracker, WrappedInnovationAtTheSeam) {
    // predicted 179 (velocity 0), measured -179: the innovation is +2, not -358
    auto tracker = BearingTracker::create();
    tracker->update(at({179.0}), 0.1);
    const auto t = tracker->update(at({-179.0}), 0.1);
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t[0].id, 1);
    const double S = 45.34 + 25.0;
    EXPECT_NEAR(t[0].bearing, 179.0 + 45.34 / S * 2.0 - 360.0, 1e-12);  // past the seam: about -179.71
    EXPECT_NEAR(t[0].velocity, 204.3 / S * 2.0, 1e-12);                 // positive
}

TEST(Tracker, TargetCirclingPastTheSeamKeepsItsId) {
    // 90 deg/s at 10 fps, 200 deg/s at 30 fps (with the default initial_velocity_std)
    for (double speed : {90.0, -90.0, 200.0, -200.0}) {
        SCOPED_TRACE(speed);
        auto tracker = BearingTracker::create();
        const double dt = std::abs(speed) > 100 ? 1.0 / 30 : 0.1;
        double b = speed > 0 ? 120.0 : -120.0;
        std::vector<BearingTrack> t;
        for (int k = 0; k < 60; ++k) {  // 1.5 and 2 turns
            t = tracker->update(at({dpsym::wrapBearing(b)}), dt);
            ASSERT_EQ(t.size(), 1u) << "frame " << k;
            EXPECT_EQ(t[0].id, 1) << "frame " << k;
            EXPECT_GE(t[0].bearing, -180.0);
            EXPECT_LT(t[0].bearing, 180.0);
            if (k >= 5) {
                EXPECT_GT(t[0].velocity * speed, 0.0) << "frame " << k;
            }
            if (k >= 20) {  // converged
                EXPECT_LT(std::abs(dpsym::wrapBearing(t[0].bearing - dpsym::wrapBearing(b))), 3.0)
                    << "frame " << k;
            }
            b += speed * dt;
        }
        EXPECT_TRUE(t[0].confirmed);
        EXPECT_NEAR(t[0].velocity, speed, 1.0);
    }
}

// ---------------------------------------------------------------- gating

TEST(Tracker, GateIsInStandardDeviationsOfTheInnovation) {
    TrackerParams p;
    p.birthHits = 1;
    p.birthWindow = 1;
    for (double k : {2.999, 3.001}) {
        SCOPED_TRACE(k);
        auto tracker = BearingTracker::create(p);
        tracker->update(at({0.0}), 0.1);
        const double sigma = std::sqrt(45.34 + 25.0);  // predicted 0
        const auto t = tracker->update(at({k * sigma}), 0.1);
        if (k < 3) {
            ASSERT_EQ(t.size(), 1u);
            EXPECT_EQ(t[0].misses, 0);
            EXPECT_GT(t[0].bearing, 0.0);
        } else {
            ASSERT_EQ(t.size(), 2u);  // the track missed, the measurement starts track 2
            EXPECT_EQ(t[0].id, 1);
            EXPECT_EQ(t[0].misses, 1);
            EXPECT_EQ(t[0].bearing, 0.0);  // the prediction
            EXPECT_NEAR(t[0].bearingStd, std::sqrt(45.34), 1e-12);
            EXPECT_EQ(t[1].id, 2);
            EXPECT_EQ(t[1].bearing, k * sigma);  // in range: exactly the measurement
            EXPECT_EQ(t[1].hits, 1);
        }
    }
}

TEST(Tracker, FarMeasurementStartsATentativeTrack) {
    auto tracker = BearingTracker::create();  // birth_hits 3
    for (int k = 0; k < 3; ++k) tracker->update(at({40.0}), 0.1);
    auto t = tracker->update(at({-120.0}), 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].id, 1);
    EXPECT_TRUE(t[0].confirmed);
    EXPECT_EQ(t[0].misses, 1);
    EXPECT_EQ(t[0].hits, 3);
    EXPECT_NEAR(t[0].bearing, 40.0, 1.0);
    EXPECT_EQ(t[1].id, 2);
    EXPECT_FALSE(t[1].confirmed);
    EXPECT_EQ(t[1].bearing, -120.0);
}

TEST(Tracker, ConfirmedTrackIsAssignedBeforeATentativeOne) {
    TrackerParams p;
    auto tracker = BearingTracker::create(p);
    for (int k = 0; k < 3; ++k) tracker->update(at({0.0}), 0.1);  // track 1, confirmed
    tracker->update(at({0.0, 6.0}), 0.1);                         // 6 goes to a tentative track 2
    // one measurement at 3.2: nearer to track 2's prediction, but track 1 is confirmed
    const auto t = tracker->update(at({3.2}), 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].id, 1);
    EXPECT_EQ(t[0].misses, 0);
    EXPECT_EQ(t[1].id, 2);
    EXPECT_EQ(t[1].misses, 1);
}

TEST(Tracker, EachMeasurementUpdatesOneTrackAtMost) {
    TrackerParams p;
    p.birthHits = 1;
    p.birthWindow = 1;
    auto tracker = BearingTracker::create(p);
    tracker->update(at({0.0, 10.0}), 0.1);
    // one measurement inside both gates, nearer to track 2: track 2 takes it
    auto t = tracker->update(at({6.0}), 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].misses, 1);
    EXPECT_EQ(t[1].misses, 0);
    // equidistant: the lower track id
    tracker->reset();
    tracker->update(at({0.0, 10.0}), 0.1);
    t = tracker->update(at({5.0}), 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].misses, 0);
    EXPECT_EQ(t[1].misses, 1);
}

// ---------------------------------------------------------------- birth and death

// hits / misses pattern ('x' hit, '.' miss) of one target; the tracker's
// state after each frame.
std::vector<std::vector<BearingTrack>> runPattern(const TrackerParams& p, const std::string& pattern) {
    auto tracker = BearingTracker::create(p);
    std::vector<std::vector<BearingTrack>> out;
    for (char c : pattern) out.push_back(tracker->update(c == 'x' ? at({20.0}) : at({}), 0.1));
    return out;
}

TEST(Tracker, BirthAfterExactlyMHitsWithinN) {
    TrackerParams p;  // m = 3, n = 5
    {
        const auto s = runPattern(p, "xxx");
        EXPECT_FALSE(s[0][0].confirmed);
        EXPECT_FALSE(s[1][0].confirmed);
        EXPECT_TRUE(s[2][0].confirmed);
    }
    {
        const auto s = runPattern(p, "x..xx");  // the third hit in the fifth frame
        for (int k = 0; k < 4; ++k) {
            ASSERT_EQ(s[k].size(), 1u) << k;
            EXPECT_FALSE(s[k][0].confirmed) << k;
        }
        ASSERT_EQ(s[4].size(), 1u);
        EXPECT_TRUE(s[4][0].confirmed);
        EXPECT_EQ(s[4][0].age, 5);
        EXPECT_EQ(s[4][0].hits, 3);
        EXPECT_EQ(s[4][0].id, 1);
    }
    {
        const auto s = runPattern(p, "x.x.x");
        EXPECT_TRUE(s[4][0].confirmed);
        EXPECT_FALSE(s[3][0].confirmed);
    }
    p.birthHits = 1;
    p.birthWindow = 1;
    EXPECT_TRUE(runPattern(p, "x")[0][0].confirmed);
}

TEST(Tracker, TentativeTrackDiesWhenItCanNoLongerReachM) {
    TrackerParams p;  // m = 3, n = 5
    {
        const auto s = runPattern(p, "x...");
        EXPECT_EQ(s[2].size(), 1u);  // 1 hit + 2 frames left = 3: still possible
        EXPECT_EQ(s[3].size(), 0u);  // 1 + 1 < 3
    }
    {
        const auto s = runPattern(p, "xx..x");
        EXPECT_EQ(s[3].size(), 1u);
        EXPECT_FALSE(s[3][0].confirmed);
        ASSERT_EQ(s[4].size(), 1u);
        EXPECT_TRUE(s[4][0].confirmed);
    }
    {
        const auto s = runPattern(p, "xx...");
        EXPECT_EQ(s[3].size(), 1u);
        EXPECT_EQ(s[4].size(), 0u);  // the fifth frame passed with 2 hits
    }
    p.birthHits = p.birthWindow = 2;
    EXPECT_EQ(runPattern(p, "x.")[1].size(), 0u);  // m = n: the first miss ends it
}

TEST(Tracker, ConfirmedTrackDiesAtMaxMissesExactly) {
    TrackerParams p;
    p.maxMisses = 4;
    const auto s = runPattern(p, "xxx....");
    for (int k = 3; k < 6; ++k) {
        ASSERT_EQ(s[k].size(), 1u) << k;
        EXPECT_TRUE(s[k][0].confirmed);
        EXPECT_EQ(s[k][0].misses, k - 2);
        EXPECT_EQ(s[k][0].score, 0.0);
    }
    EXPECT_EQ(s[6].size(), 0u);
    // a hit before the fourth miss restarts the count
    const auto r = runPattern(p, "xxx...x...");
    ASSERT_EQ(r[9].size(), 1u);
    EXPECT_EQ(r[9][0].misses, 3);
    EXPECT_EQ(r[9][0].hits, 4);
    p.maxMisses = 1;
    EXPECT_EQ(runPattern(p, "xxx.")[3].size(), 0u);
}

TEST(Tracker, IdsAreNeverReusedUntilReset) {
    TrackerParams p;
    p.birthHits = 1;
    p.birthWindow = 1;
    p.maxMisses = 1;
    auto tracker = BearingTracker::create(p);
    EXPECT_EQ(tracker->update(at({0.0}), 0.1)[0].id, 1);
    EXPECT_TRUE(tracker->update(at({}), 0.1).empty());
    EXPECT_EQ(tracker->update(at({0.0}), 0.1)[0].id, 2);
    const auto t = tracker->update(at({0.0, 90.0, -90.0}), 0.1);
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t[0].id, 2);
    EXPECT_EQ(t[1].id, 3);
    EXPECT_EQ(t[1].bearing, 90.0);
    EXPECT_EQ(t[2].id, 4);
    EXPECT_EQ(tracker->tracks().size(), 3u);
    tracker->reset();
    EXPECT_TRUE(tracker->tracks().empty());
    EXPECT_EQ(tracker->update(at({0.0}), 0.1)[0].id, 1);
}

TEST(Tracker, MaxTracksKeepsTheHighestScores) {
    TrackerParams p;
    p.maxTracks = 2;
    auto tracker = BearingTracker::create(p);
    const auto t = tracker->update({{-100.0, 1.0}, {0.0, 5.0}, {100.0, 3.0}, {50.0, 3.0}}, 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].id, 1);
    EXPECT_EQ(t[0].bearing, 0.0);
    EXPECT_EQ(t[0].score, 5.0);
    EXPECT_EQ(t[1].id, 2);
    EXPECT_EQ(t[1].bearing, 100.0);  // score 3, first of the two
    // full: a far measurement starts nothing, and the two tracks miss
    const auto u = tracker->update(at({-150.0}), 0.1);
    ASSERT_EQ(u.size(), 2u);
    EXPECT_EQ(u[0].misses + u[1].misses, 2);
}

TEST(Tracker, BearingsAreWrappedOnInput) {
    auto tracker = BearingTracker::create();
    const auto t = tracker->update(at({190.0, -540.0}), 0.1);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].bearing, -170.0);
    EXPECT_EQ(t[1].bearing, -180.0);
}

// ---------------------------------------------------------------- crossing targets

void crossing(double start, bool merge) {
    SCOPED_TRACE(cv::format("start %g, merge %d", start, merge));
    auto tracker = BearingTracker::create();
    cv::RNG rng(7);
    const double dt = 0.1;
    // target A from start - 40 at +60 deg/s, B from start + 40 at -60 deg/s:
    // they meet at `start` after 0.67 s (frame 6.7)
    int idA = 0, idB = 0;
    for (int k = 0; k < 30; ++k) {
        const double a = dpsym::wrapBearing(start - 40 + 60 * k * dt + rng.gaussian(1.0));
        const double b = dpsym::wrapBearing(start + 40 - 60 * k * dt + rng.gaussian(1.0));
        std::vector<BearingMeasurement> m;
        if (merge && std::abs(dpsym::wrapBearing(a - b)) < 8.0)
            m = at({dpsym::wrapBearing(b + dpsym::wrapBearing(a - b) / 2)});  // one peak for both
        else
            m = k % 2 ? at({a, b}) : at({b, a});
        const auto t = tracker->update(m, dt);
        if (k == 3) {
            ASSERT_EQ(t.size(), 2u);
            ASSERT_TRUE(t[0].confirmed && t[1].confirmed);
            idA = t[0].velocity > 0 ? t[0].id : t[1].id;
            idB = t[0].velocity > 0 ? t[1].id : t[0].id;
            ASSERT_NE(idA, idB);
        }
        if (k > 3) {
            const BearingTrack* ta = find(t, idA);
            const BearingTrack* tb = find(t, idB);
            ASSERT_TRUE(ta && tb) << "frame " << k;
            EXPECT_GT(ta->velocity, 0.0) << "frame " << k;
            EXPECT_LT(tb->velocity, 0.0) << "frame " << k;
            if (k > 12) {  // well past the crossing
                EXPECT_LT(std::abs(dpsym::wrapBearing(ta->bearing - a)), 5.0) << "frame " << k;
                EXPECT_LT(std::abs(dpsym::wrapBearing(tb->bearing - b)), 5.0) << "frame " << k;
            }
        }
    }
}

TEST(Tracker, TwoCrossingTargetsKeepTheirIds) {
    crossing(0.0, false);
    crossing(180.0, false);  // crossing at the seam
    crossing(-60.0, true);   // a single peak while they overlap
    crossing(180.0, true);
}

// ---------------------------------------------------------------- bad input

TEST(Tracker, BadDtAndMeasurements) {
    auto tracker = BearingTracker::create();
    tracker->update(at({10.0, 80.0}), 0.1);
    const auto before = tracker->tracks();
    for (double dt : {0.0, -0.1, kNaN, kInf})
        expectCvError([&] { tracker->update(at({10.0}), dt); }, {cv::Error::StsBadArg}, {"dt", "> 0"},
                      cv::format("dt %g", dt));
    expectCvError([&] { tracker->update(at({10.0, kNaN}), 0.1); }, {cv::Error::StsBadArg},
                  {"measurements[1].bearing", "finite"}, "NaN bearing");
    expectCvError([&] { tracker->update(at({-kInf}), 0.1); }, {cv::Error::StsBadArg},
                  {"measurements[0].bearing"}, "infinite bearing");
    expectCvError([&] { tracker->update({{10.0, kNaN}}, 0.1); }, {cv::Error::StsBadArg},
                  {"measurements[0].score"}, "NaN score");
    // nothing changed
    const auto after = tracker->tracks();
    ASSERT_EQ(after.size(), before.size());
    for (size_t i = 0; i < after.size(); ++i) {
        EXPECT_EQ(after[i].id, before[i].id);
        EXPECT_EQ(after[i].bearing, before[i].bearing);
        EXPECT_EQ(after[i].age, before[i].age);
        EXPECT_EQ(after[i].bearingStd, before[i].bearingStd);
    }
}

TEST(Tracker, BadParams) {
    struct Case {
        void (*set)(TrackerParams&);
        const char* word;
    };
    const Case cases[] = {
        {[](TrackerParams& p) { p.processNoise = -1; }, "process_noise"},
        {[](TrackerParams& p) { p.processNoise = kNaN; }, "process_noise"},
        {[](TrackerParams& p) { p.measurementNoise = 0; }, "measurement_noise"},
        {[](TrackerParams& p) { p.gate = 0; }, "gate"},
        {[](TrackerParams& p) { p.gate = kNaN; }, "gate"},
        {[](TrackerParams& p) { p.birthHits = 0; }, "birth_hits"},
        {[](TrackerParams& p) { p.birthWindow = 0; }, "birth_window"},
        {[](TrackerParams& p) { p.birthHits = 6; }, "birth_window"},
        {[](TrackerParams& p) { p.maxMisses = 0; }, "max_misses"},
        {[](TrackerParams& p) { p.initialVelocityStd = -1; }, "initial_velocity_std"},
        {[](TrackerParams& p) { p.initialVelocityStd = kInf; }, "initial_velocity_std"},
        {[](TrackerParams& p) { p.maxTracks = 0; }, "max_tracks"},
    };
    for (const Case& c : cases) {
        TrackerParams p;
        c.set(p);
        expectCvError([&] { p.validate(); }, {cv::Error::StsBadArg, cv::Error::StsOutOfRange}, {c.word}, c.word);
        expectCvError([&] { BearingTracker::create(p); }, {cv::Error::StsBadArg, cv::Error::StsOutOfRange},
                      {c.word}, c.word);
        auto tracker = BearingTracker::create();
        expectCvError([&] { tracker->setParams(p); }, {cv::Error::StsBadArg, cv::Error::StsOutOfRange},
                      {c.word}, c.word);
        EXPECT_EQ(tracker->getParams().birthHits, 3);
    }
    TrackerParams inf;
    inf.gate = kInf;
    EXPECT_NO_THROW(inf.validate());
}

// ---------------------------------------------------------------- files

TrackerParams changed() {
    TrackerParams p;
    p.processNoise = 12.5;
    p.measurementNoise = 2.25;
    p.gate = 4.5;
    p.birthHits = 2;
    p.birthWindow = 4;
    p.maxMisses = 7;
    p.initialVelocityStd = 30.0;
    p.maxTracks = 5;
    return p;
}

void expectSame(const TrackerParams& a, const TrackerParams& b) {
    EXPECT_EQ(a.processNoise, b.processNoise);
    EXPECT_EQ(a.measurementNoise, b.measurementNoise);
    EXPECT_EQ(a.gate, b.gate);
    EXPECT_EQ(a.birthHits, b.birthHits);
    EXPECT_EQ(a.birthWindow, b.birthWindow);
    EXPECT_EQ(a.maxMisses, b.maxMisses);
    EXPECT_EQ(a.initialVelocityStd, b.initialVelocityStd);
    EXPECT_EQ(a.maxTracks, b.maxTracks);
}

TEST(Tracker, ParamsReadWrite) {
    const TrackerParams p = changed();
    const std::string yaml = dpsym_test::yamlNode("tracker", p);
    EXPECT_NE(yaml.find("process_noise"), std::string::npos);
    EXPECT_NE(yaml.find("initial_velocity_std"), std::string::npos);
    cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    TrackerParams q;
    q.read(in["tracker"]);
    expectSame(p, q);

    // absent keys keep their values
    cv::FileStorage part("%YAML:1.0\ntracker: { gate: 2.5 }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
    TrackerParams r;
    r.read(part["tracker"]);
    EXPECT_EQ(r.gate, 2.5);
    EXPECT_EQ(r.birthHits, 3);

    // the parameter file, tagged TrackerParams, node "tracker"
    const std::string path = testing::TempDir() + "dpsym_tracker_params.yml";
    dpsym::saveParams(path, p);
    TrackerParams s;
    dpsym::loadParams(path, s);
    expectSame(p, s);
    cv::FileStorage f(path, cv::FileStorage::READ);
    EXPECT_EQ(static_cast<std::string>(f["dpsym_params"]), "TrackerParams");
    EXPECT_FALSE(f["tracker"].empty());
    f.release();
    std::remove(path.c_str());

    // a file of other parameters is refused
    const std::string other = testing::TempDir() + "dpsym_tracker_other.yml";
    dpsym::saveParams(other, dpsym::MotionParams());
    TrackerParams t;
    expectCvError([&] { dpsym::loadParams(other, t); }, {cv::Error::StsBadArg}, {"tracker", "MotionParams"},
                  "other file");
    std::remove(other.c_str());

    // a bad value in a file
    cv::FileStorage bad("%YAML:1.0\ntracker: { birth_hits: 9 }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
    TrackerParams u;
    u.read(bad["tracker"]);
    expectCvError([&] { u.validate(); }, {cv::Error::StsBadArg}, {"birth_hits"}, "birth_hits 9");
}

TEST(Tracker, AlgorithmReadWrite) {
    auto tracker = BearingTracker::create(changed());
    EXPECT_EQ(tracker->getDefaultName(), "dpsym.BearingTracker");
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    tracker->write(out);
    const std::string yaml = out.releaseAndGetString();
    cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    auto other = BearingTracker::create();
    other->update(at({0.0}), 0.1);
    other->read(in.root());
    expectSame(other->getParams(), changed());
    EXPECT_EQ(other->tracks().size(), 1u);  // new parameters keep the tracks
}

}  // namespace
