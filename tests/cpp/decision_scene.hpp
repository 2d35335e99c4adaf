// The synthetic scene of the decision tests (test_decision.cpp,
// test_motion_decision.cpp): a textured room panorama, a symmetric "person"
// drawn into it, and noisy 8-bit frames of it. Test-only.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <cstdlib>

namespace dpsym_test {

constexpr int kSceneW = 360, kSceneH = 64;

// A textured room: smooth random background with a few symmetric bars, fixed seed.
inline cv::Mat room(uint64_t seed = 7) {
    cv::RNG rng(seed);
    cv::Mat f(kSceneH, kSceneW, CV_32F);
    rng.fill(f, cv::RNG::UNIFORM, 60, 180);
    cv::GaussianBlur(f, f, cv::Size(0, 0), 3.0);
    for (int b = 0; b < 6; ++b) {
        const int c = rng.uniform(10, kSceneW - 20), w = rng.uniform(4, 10);
        cv::rectangle(f, cv::Rect(c, 8, w, kSceneH - 16), cv::Scalar(rng.uniform(20, 230)), cv::FILLED);
    }
    return f;
}

// A symmetric "person": a bright vertical bar with a dark core, centred at column c.
inline void drawPerson(cv::Mat& f, int c) {
    for (int d = -8; d <= 8; ++d) {
        const int x = ((c + d) % kSceneW + kSceneW) % kSceneW;
        const float v = std::abs(d) <= 2 ? 40.0f : 230.0f;
        for (int y = 10; y < kSceneH - 4; ++y) f.at<float>(y, x) = v;
    }
}

// base * gain + N(0, noise), saturated to 8 bits.
inline cv::Mat frameOf(const cv::Mat& base, cv::RNG& rng, double gain = 1.0, double noise = 2.0) {
    cv::Mat n(base.size(), CV_32F), f, out;
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    f = base * gain + n;
    f.convertTo(out, CV_8U);  // saturating
    return out;
}

}  // namespace dpsym_test
