// Unit tests of sequence matching (dpsym/sequence.hpp, docs/localisation.md
// "Sequence matching"): SeqSLAM against plain loops written from the
// definition, the Viterbi values against every path of a small map, hand
// values, a noisy route walked in order, parameters, errors and reset.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/dpsym.hpp>  // the umbrella holds sequence.hpp

#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace {

using dpsym::SequenceMatcher;
using dpsym::SequenceMethod;
using dpsym::SequenceParams;
using dpsym_test::expectCvError;
using Scores = std::vector<double>;

// z-scores over the places, written from the contract (population sd; 0s when flat)
Scores zOf(const Scores& s) {
    double mean = 0, ss = 0;
    for (double x : s) mean += x / s.size();
    for (double x : s) ss += (x - mean) * (x - mean) / s.size();
    Scores z(s.size(), 0.0);
    if (ss > 0)
        for (size_t i = 0; i < s.size(); ++i) z[i] = (s[i] - mean) / std::sqrt(ss);
    return z;
}

Scores push(SequenceMatcher& m, const Scores& s) {
    cv::Mat out;
    m.push(s, out);
    EXPECT_EQ(out.type(), CV_64F);
    EXPECT_EQ(out.rows, 1);
    return Scores(out.ptr<double>(), out.ptr<double>() + out.cols);
}

Scores noise(cv::RNG& rng, int n) {
    Scores s(n);
    for (double& x : s) x = rng.gaussian(1.0);
    return s;
}

TEST(Sequence, TheFirstFrameIsItsNormalisedScores) {
    // scores (1, 0, 0): mean 1/3, sd sqrt(2)/3, z = (sqrt 2, -1/sqrt 2, -1/sqrt 2); one frame, one line point
    for (SequenceMethod method : {SequenceMethod::SeqSLAM, SequenceMethod::Viterbi}) {
        SequenceParams p;
        p.method = method;
        auto m = SequenceMatcher::create(3, p);
        const Scores v = push(*m, {1, 0, 0});
        if (method == SequenceMethod::SeqSLAM) {
            EXPECT_NEAR(v[0], std::sqrt(2.0), 1e-15);
            EXPECT_NEAR(v[1], -1 / std::sqrt(2.0), 1e-15);
            EXPECT_NEAR(v[2], -1 / std::sqrt(2.0), 1e-15);
        } else {  // z / temperature 0.5, less the best
            EXPECT_EQ(v[0], 0.0);
            EXPECT_NEAR(v[1], 2 * (-1 / std::sqrt(2.0) - std::sqrt(2.0)), 1e-14);
        }
        EXPECT_EQ(m->frames(), 1);
    }
    // equal scores say nothing: zeros
    auto m = SequenceMatcher::create(4);
    EXPECT_EQ(push(*m, {2, 2, 2, 2}), Scores(4, 0.0));
}

TEST(Sequence, ScoresOfAnyFiniteScaleGiveFiniteValues) {
    // (1e308, -1e308, 0): the sum of squares overflowed to inf (NaN values); z is that of (1, -1, 0)
    for (SequenceMethod method : {SequenceMethod::SeqSLAM, SequenceMethod::Viterbi}) {
        SequenceParams p;
        p.method = method;
        p.minSpeed = p.maxSpeed = 1;
        auto big = SequenceMatcher::create(3, p), unit = SequenceMatcher::create(3, p);
        for (const Scores& s : {Scores{1e308, -1e308, 0}, Scores{-1.7e308, 1.7e308, 1e308}, Scores{4e-320, 0, 0}}) {
            Scores scaled(3);
            const double top = std::max({std::abs(s[0]), std::abs(s[1]), std::abs(s[2])});
            for (int i = 0; i < 3; ++i) scaled[i] = s[i] / top;
            const Scores a = push(*big, s), b = push(*unit, scaled);
            for (int i = 0; i < 3; ++i) {
                EXPECT_TRUE(std::isfinite(a[i])) << s[0];
                EXPECT_NEAR(a[i], b[i], 1e-12) << s[0] << " " << i;
            }
        }
    }
}

TEST(Sequence, TheDocumentsExampleWalksThePlaces) {
    SequenceParams p;
    p.length = 3;
    auto m = SequenceMatcher::create(5, p);
    for (int t = 0; t < 3; ++t) {
        Scores s(5, 0.0);
        s[t] = 1;
        const Scores v = push(*m, s);
        EXPECT_EQ(std::max_element(v.begin(), v.end()) - v.begin(), t);
    }
}

// SeqSLAM's value of every place after the last of `frames`, by the definition's loops.
Scores seqslamReference(const std::vector<Scores>& frames, int length, const std::vector<double>& speeds) {
    const int N = static_cast<int>(frames.back().size());
    const int n = std::min<int>(length, static_cast<int>(frames.size()));
    Scores out(N);
    for (int p = 0; p < N; ++p) {
        double best = -std::numeric_limits<double>::infinity();
        for (double v : speeds) {
            double sum = 0;
            for (int k = 0; k < n; ++k) {
                const int q = p - static_cast<int>(std::floor(v * k + 0.5));
                if (q >= 0 && q < N) sum += zOf(frames[frames.size() - 1 - k])[q];
            }
            best = std::max(best, sum / n);
        }
        out[p] = best;
    }
    return out;
}

TEST(Sequence, SeqSLAMIsTheBestLineOfTheDefinition) {
    for (int seed : {0, 1, 2}) {
        cv::RNG rng(seed);
        SequenceParams p;
        p.length = 4;
        p.minSpeed = -1.0;
        p.maxSpeed = 2.5;
        p.speeds = 8;
        auto m = SequenceMatcher::create(9, p);
        std::vector<double> speeds;  // -1, -0.5, 0, ..., 2.5: exact in binary
        for (int i = 0; i < 8; ++i) speeds.push_back(-1.0 + 0.5 * i);
        std::vector<Scores> frames;
        for (int t = 0; t < 7; ++t) {
            frames.push_back(noise(rng, 9));
            const Scores got = push(*m, frames.back()), want = seqslamReference(frames, 4, speeds);
            for (int i = 0; i < 9; ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << seed << " " << t << " " << i;
        }
    }
}

// Every place's best path value over every path of the frames, less the best of all.
Scores viterbiReference(const std::vector<Scores>& frames, int back, int jump, double temperature, double teleport) {
    const int N = static_cast<int>(frames[0].size()), T = static_cast<int>(frames.size());
    const double step = std::log(1.0 / (back + jump + 1)), tele = std::log(teleport);
    std::vector<Scores> e;
    for (const Scores& f : frames) {
        Scores z = zOf(f);
        for (double& x : z) x /= temperature;
        e.push_back(z);
    }
    Scores best(N, -std::numeric_limits<double>::infinity());
    std::vector<int> path(T, 0);
    std::function<void(int, double)> walk = [&](int t, double v) {
        for (int p = 0; p < N; ++p) {
            double w = v + e[t][p];
            if (t > 0) {
                const int d = p - path[t - 1];
                w += std::max(-back <= d && d <= jump ? step : -std::numeric_limits<double>::infinity(), tele);
            }
            path[t] = p;
            if (t + 1 == T)
                best[p] = std::max(best[p], w);
            else
                walk(t + 1, w);
        }
    };
    walk(0, 0.0);
    const double top = *std::max_element(best.begin(), best.end());
    for (double& x : best) x -= top;
    return best;
}

TEST(Sequence, ViterbiIsTheBestOfEveryPath) {
    const int cases[][3] = {{0, 0, 2}, {1, 1, 1}, {2, 2, 0}};  // seed, back, max_jump
    for (const auto& c : cases) {
        cv::RNG rng(c[0]);
        SequenceParams p;
        p.method = SequenceMethod::Viterbi;
        p.back = c[1];
        p.maxJump = c[2];
        p.temperature = 0.7;
        p.teleport = 0.01;
        auto m = SequenceMatcher::create(4, p);
        std::vector<Scores> frames;
        for (int t = 0; t < 4; ++t) {
            frames.push_back(noise(rng, 4));
            const Scores got = push(*m, frames.back()), want = viterbiReference(frames, c[1], c[2], 0.7, 0.01);
            for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << c[0] << " " << t << " " << i;
        }
    }
}

TEST(Sequence, ARouteWalkedInOrderIsPlacedBetterThanFrameByFrame) {
    // the true place scores 1, the others 0, plus noise of sd 0.6: one frame's best is often another place.
    // Bounds as the Python test's (set on other seeds): seqslam 95 % exact, viterbi 95 % within 2 places.
    for (SequenceMethod method : {SequenceMethod::SeqSLAM, SequenceMethod::Viterbi}) {
        for (int seed : {3, 4}) {
            cv::RNG rng(seed);
            const int N = 60;
            SequenceParams p;
            p.method = method;
            auto m = SequenceMatcher::create(N, p);
            int single = 0, good = 0;
            for (int t = 0; t < N; ++t) {
                Scores s(N);
                for (int i = 0; i < N; ++i) s[i] = (i == t) + rng.gaussian(0.6);
                single += std::max_element(s.begin(), s.end()) - s.begin() == t;
                const Scores v = push(*m, s);
                const long best = std::max_element(v.begin(), v.end()) - v.begin();
                if (t >= 10) good += std::abs(best - t) <= (method == SequenceMethod::SeqSLAM ? 0 : 2);
            }
            EXPECT_LT(single, N / 2);
            EXPECT_GE(good, 0.95 * (N - 10)) << static_cast<int>(method) << " " << seed << " single " << single;
        }
    }
}

TEST(Sequence, ResetForgetsTheFrames) {
    SequenceParams p;
    p.length = 3;
    auto m = SequenceMatcher::create(5, p);
    push(*m, {1, 0, 0, 0, 0});
    push(*m, {0, 1, 0, 0, 0});
    m->reset();
    EXPECT_EQ(m->frames(), 0);
    const Scores v = push(*m, {0, 0, 0, 0, 1}), z = zOf({0, 0, 0, 0, 1});
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(v[i], z[i], 1e-15);
}

TEST(Sequence, BadParametersAndScoresAreNamed) {
    expectCvError([] { SequenceMatcher::create(0); }, cv::Error::StsBadArg, "places must be >= 1, got 0");
    SequenceParams p;
    p.length = 0;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "length must be in [1, 10000]");
    p = SequenceParams();
    p.minSpeed = 2;
    p.maxSpeed = 1;
    expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "min_speed (2) must be <= max_speed (1)");
    p = SequenceParams();
    p.maxSpeed = std::numeric_limits<double>::quiet_NaN();
    expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "max_speed must be a finite number, got nan");
    p = SequenceParams();
    p.teleport = 1;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "teleport must be in (0, 1), got 1");
    p = SequenceParams();
    p.back = 600;
    p.maxJump = 600;
    expectCvError([&] { p.validate(); }, cv::Error::StsOutOfRange, "back + max_jump must be <= 1000");
    p = SequenceParams();
    p.temperature = 0;
    expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "temperature must be a finite number > 0, got 0");
    p = SequenceParams();  // speeds 0.5 .. 2 on a map of one place
    expectCvError([&] { SequenceMatcher::create(1, p); }, cv::Error::StsOutOfRange,
                  "min_speed and max_speed must be within +-places (1), got 0.5 and 2");

    auto m = SequenceMatcher::create(5);
    cv::Mat out;
    expectCvError([&] { m->push(Scores(4, 0.0), out); }, cv::Error::StsUnmatchedSizes,
                  "scores must hold one value per place (5)");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    expectCvError([&] { m->push(Scores{0, 1, nan, 0, 0}, out); }, cv::Error::StsBadArg,
                  "scores must be finite, got nan at place 2");
    EXPECT_EQ(m->frames(), 0);  // the refused frames did not count
    // a column of float scores is as good as a row of doubles
    cv::Mat col = (cv::Mat_<float>(5, 1) << 1, 0, 0, 0, 0);
    m->push(col, out);
    EXPECT_EQ(out.size(), cv::Size(5, 1));
}

TEST(Sequence, ParametersRoundTripThroughAFile) {
    SequenceParams p;
    p.method = SequenceMethod::Viterbi;
    p.length = 7;
    p.minSpeed = -1.5;
    p.back = 1;
    p.teleport = 0.25;
    const std::string path = testing::TempDir() + "dpsym_sequence_params.yml";
    dpsym::saveParams(path, p);
    SequenceParams q;
    dpsym::loadParams(path, q);
    EXPECT_EQ(q.method, SequenceMethod::Viterbi);
    EXPECT_EQ(q.length, 7);
    EXPECT_EQ(q.minSpeed, -1.5);
    EXPECT_EQ(q.back, 1);
    EXPECT_EQ(q.teleport, 0.25);
    std::remove(path.c_str());
}

}  // namespace
