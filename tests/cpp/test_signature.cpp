// Unit tests of the signature (spec section 4), the reference signature, the
// error vector, its smoothing, the motion ROI and the column bearing (section
// 5) against the plain-loop references in reference_signature.hpp and
// hand-checked vectors.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/detail/exact_sum.hpp>
#include <dpsym/signature.hpp>

#include "reference_signature.hpp"
#include "signature_test_util.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace {

using dpsym_test::Grid;
using dpsym_test::toRowMat;
using dpsym_test::toVec;
using dpsym_test::Vec;

Vec signatureOf(const cv::Mat& H) {
  cv::Mat s;
  dpsym::computeSignature(H, s);
  EXPECT_EQ(s.type(), CV_64FC1);
  EXPECT_EQ(s.rows, 1);
  EXPECT_EQ(s.cols, H.cols);
  return toVec(s);
}

Vec errorOf(const Vec& ref, const Vec& s) {
  cv::Mat e;
  dpsym::signatureError(toRowMat(ref), toRowMat(s), e);
  EXPECT_EQ(e.type(), CV_64FC1);
  EXPECT_EQ(e.rows, 1);
  return toVec(e);
}

Vec randomIntVec(cv::RNG& rng, int n, int lo, int hi) {
  Vec v(n);
  for (double& x : v) x = rng.uniform(lo, hi);
  return v;
}

// ---------------------------------------------------------------- signature

TEST(Signature, HandChecked) {
  const Grid H = {{1, 2, 0}, {3, 4, 0}, {0, 10, 7}};
  for (int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    SCOPED_TRACE(cv::typeToString(type));
    EXPECT_EQ(signatureOf(dpsym_test::matOf(type, H)), (Vec{4, 16, 7}));
  }
  EXPECT_EQ(dpsym_test::refSignature(H), (Vec{4, 16, 7}));
}

TEST(Signature, RandomMatchesReference) {
  cv::RNG rng(31);
  for (int depth : {CV_8U, CV_16U, CV_32F})
    for (int iter = 0; iter < 100; ++iter) {
      const int rows = rng.uniform(1, 30), cols = rng.uniform(1, 50);
      const cv::Mat H = dpsym_test::randomMap(rng, rows, cols, depth, depth == CV_32F ? -100 : 0, 256);
      ASSERT_EQ(signatureOf(H), dpsym_test::refSignature(dpsym_test::toGrid(H))) << "depth " << depth;
    }
}

TEST(Signature, LargeValuesAreExact) {
  // 2000 rows of 65535: 131070000, far beyond 32-bit float precision.
  const cv::Mat H(2000, 3, CV_16UC1, cv::Scalar(65535));
  EXPECT_EQ(signatureOf(H), (Vec{131070000.0, 131070000.0, 131070000.0}));
  // binary hysteresis output: 255 per kept pixel
  cv::Mat B(5, 2, CV_8UC1, cv::Scalar(0));
  B.at<uchar>(1, 1) = B.at<uchar>(4, 1) = 255;
  EXPECT_EQ(signatureOf(B), (Vec{0, 510}));
}

TEST(Signature, NonContinuousInput) {
  cv::RNG rng(32);
  const cv::Mat big = dpsym_test::randomMap(rng, 20, 30, CV_16U, 0, 1000);
  const cv::Mat roi = big(cv::Rect(5, 2, 11, 13));
  EXPECT_EQ(signatureOf(roi), dpsym_test::refSignature(dpsym_test::toGrid(roi)));
}

TEST(Signature, InvalidInput) {
  auto call = [](const cv::Mat& H) {
    return [H] {
      cv::Mat s;
      dpsym::computeSignature(H, s);
    };
  };
  dpsym_test::expectCvError(call(cv::Mat()), dpsym_test::kValueErr, {"H", "empty"}, "empty");
  dpsym_test::expectCvError(call(cv::Mat(2, 3, CV_16UC3, cv::Scalar::all(1))), dpsym_test::kFormatErr, {"H"},
                            "3 channels");
  dpsym_test::expectCvError(call(cv::Mat(2, 3, CV_64FC1, cv::Scalar(1))), dpsym_test::kFormatErr, {"H"}, "CV_64F");
  cv::Mat nanImg(2, 3, CV_32FC1, cv::Scalar(1));
  nanImg.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
  dpsym_test::expectCvError(call(nanImg), dpsym_test::kValueErr, {"H", "NaN"}, "NaN");
}

// -------------------------------------------------------------------- error

TEST(Error, HandChecked) {
  EXPECT_EQ(errorOf({1, 2, 3}, {3, 2, 0}), (Vec{4, 0, 9}));
  EXPECT_EQ(errorOf({0.5}, {-0.25}), (Vec{0.5625}));
  EXPECT_EQ(dpsym_test::refError({1, 2, 3}, {3, 2, 0}), (Vec{4, 0, 9}));
}

TEST(Error, RandomMatchesReference) {
  cv::RNG rng(33);
  for (int iter = 0; iter < 200; ++iter) {
    const int W = rng.uniform(1, 60);
    Vec r(W), s(W);
    for (int x = 0; x < W; ++x) {
      r[x] = rng.uniform(-1e4, 1e4);
      s[x] = rng.uniform(-1e4, 1e4);
    }
    ASSERT_EQ(errorOf(r, s), dpsym_test::refError(r, s));
  }
}

TEST(Error, InvalidInput) {
  const cv::Mat a = toRowMat({1, 2, 3}), b = toRowMat({1, 2});
  auto call = [](const cv::Mat& r, const cv::Mat& s) {
    return [r, s] {
      cv::Mat e;
      dpsym::signatureError(r, s, e);
    };
  };
  dpsym_test::expectCvError(call(a, b), {cv::Error::StsUnmatchedSizes}, {"length mismatch", "3", "2"}, "lengths");
  dpsym_test::expectCvError(call(cv::Mat(), a), dpsym_test::kValueErr, {"reference", "empty"}, "empty reference");
  dpsym_test::expectCvError(call(a, cv::Mat()), dpsym_test::kValueErr, {"signature", "empty"}, "empty signature");
  dpsym_test::expectCvError(call(a, cv::Mat(1, 3, CV_32FC1, cv::Scalar(0))), dpsym_test::kFormatErr,
                            {"signature", "CV_64F"}, "float32");
  dpsym_test::expectCvError(call(cv::Mat(2, 3, CV_64FC1, cv::Scalar(0)), a), dpsym_test::kSizeErr, {"reference", "1xW"},
                            "two rows");
  cv::Mat n = a.clone();
  n.at<double>(0, 1) = std::numeric_limits<double>::quiet_NaN();
  dpsym_test::expectCvError(call(a, n), dpsym_test::kValueErr, {"signature", "NaN", "column 1"}, "NaN");
  n.at<double>(0, 1) = std::numeric_limits<double>::infinity();
  dpsym_test::expectCvError(call(n, a), dpsym_test::kValueErr, {"reference"}, "inf");
}

TEST(Error, OverflowIsAnError) {
  auto call = [](const Vec& r, const Vec& s) {
    return [r, s] { errorOf(r, s); };
  };
  dpsym_test::expectCvError(call({1e300}, {-1e300}), {cv::Error::StsOutOfRange},
                            {"error", "reference - signature", "overflows", "column 0"}, "difference squared");
  dpsym_test::expectCvError(call({0, DBL_MAX}, {0, -DBL_MAX}), {cv::Error::StsOutOfRange}, {"overflows", "column 1"},
                            "difference");
  // the largest values that fit are fine
  EXPECT_EQ(errorOf({std::ldexp(1.0, 511), 0}, {0, 0}), (Vec{std::ldexp(1.0, 1022), 0}));
  EXPECT_EQ(errorOf({DBL_MAX}, {DBL_MAX}), (Vec{0}));
}

// --------------------------------------------------------------- reference

TEST(ReferenceSignature, MeanOfAddedSignaturesMatchesReference) {
  cv::RNG rng(34);
  for (int n : {1, 2, 3, 7}) {
    const int W = rng.uniform(1, 40);
    std::vector<Vec> sigs;
    dpsym::ReferenceSignature ref;
    EXPECT_TRUE(ref.empty());
    EXPECT_EQ(ref.width(), 0);
    for (int i = 0; i < n; ++i) {
      sigs.push_back(randomIntVec(rng, W, 0, 5000));
      ref.add(toRowMat(sigs.back()));
      EXPECT_EQ(ref.count(), i + 1);
      EXPECT_EQ(toVec(ref.mean()), dpsym_test::refMean(sigs)) << "after " << i + 1;
    }
    EXPECT_EQ(ref.width(), W);
    ref.reset();
    EXPECT_TRUE(ref.empty());
    EXPECT_EQ(ref.count(), 0);
    // after a reset, the mean starts over (and may have another width)
    const Vec other = randomIntVec(rng, W + 1, 0, 10);
    ref.add(toRowMat(other));
    EXPECT_EQ(toVec(ref.mean()), other);
  }
}

TEST(ReferenceSignature, MeanIsACopy) {
  dpsym::ReferenceSignature ref;
  ref.add(toRowMat({2, 4}));
  const cv::Mat m = ref.mean();
  ref.add(toRowMat({4, 8}));
  EXPECT_EQ(toVec(m), (Vec{2, 4}));
  EXPECT_EQ(toVec(ref.mean()), (Vec{3, 6}));
}

TEST(ReferenceSignature, BlendIsTheRunningMean) {
  dpsym::ReferenceSignature ref;
  ref.add(toRowMat({10, 0, 4}));
  ref.add(toRowMat({0, 0, 4}));  // mean 5, 0, 4
  ref.blend(toRowMat({9, 8, 4}), 0.25);
  const Vec m = toVec(ref.mean());
  const Vec expected = {0.75 * 5 + 0.25 * 9, 0.75 * 0 + 0.25 * 8, 4};
  for (int x = 0; x < 3; ++x) EXPECT_NEAR(m[x], expected[x], 1e-12) << x;
  EXPECT_EQ(ref.count(), 2);
  // a later add continues as if the blended mean were the mean of 2 signatures
  ref.add(toRowMat({0, 0, 1}));
  const Vec m2 = toVec(ref.mean());
  for (int x = 0; x < 3; ++x)
    EXPECT_NEAR(m2[x], (2 * expected[x] + Vec{0, 0, 1}[x]) / 3, 1e-12) << x;
  // rate 1 replaces the mean
  ref.blend(toRowMat({1, 2, 3}), 1.0);
  EXPECT_EQ(toVec(ref.mean()), (Vec{1, 2, 3}));
}

TEST(ReferenceSignature, InvalidUse) {
  dpsym::ReferenceSignature ref;
  dpsym_test::expectCvError([&] { ref.mean(); }, dpsym_test::kStateErr, {"reference is empty"}, "empty mean");
  dpsym_test::expectCvError([&] { ref.blend(toRowMat({1}), 0.5); }, dpsym_test::kStateErr, {"reference is empty"},
                            "empty blend");
  ref.add(toRowMat({1, 2, 3}));
  dpsym_test::expectCvError([&] { ref.add(toRowMat({1, 2})); }, {cv::Error::StsUnmatchedSizes},
                            {"length mismatch"}, "width");
  dpsym_test::expectCvError([&] { ref.blend(toRowMat({1, 2}), 0.5); }, {cv::Error::StsUnmatchedSizes},
                            {"length mismatch"}, "blend width");
  for (double rate : {0.0, -0.5, 1.5, std::numeric_limits<double>::quiet_NaN()})
    dpsym_test::expectCvError([&] { ref.blend(toRowMat({1, 2, 3}), rate); }, dpsym_test::kValueErr, {"update_rate"},
                              "rate " + std::to_string(rate));
  dpsym_test::expectCvError([&] { ref.add(cv::Mat(1, 3, CV_32FC1, cv::Scalar(1))); }, dpsym_test::kFormatErr,
                            {"signature"}, "float32");
  cv::Mat nan = toRowMat({1, 2, 3});
  nan.at<double>(0, 0) = std::numeric_limits<double>::quiet_NaN();
  dpsym_test::expectCvError([&] { ref.add(nan); }, dpsym_test::kValueErr, {"NaN"}, "NaN");
  EXPECT_EQ(ref.count(), 1);  // rejected adds change nothing
  EXPECT_EQ(toVec(ref.mean()), (Vec{1, 2, 3}));
}

TEST(ReferenceSignature, OverflowIsAnErrorAndKeepsTheReference) {
  dpsym::ReferenceSignature ref;
  ref.add(toRowMat({1e308, 1}));
  dpsym_test::expectCvError([&] { ref.add(toRowMat({1e308, 1})); }, {cv::Error::StsOutOfRange},
                            {"sum of the reference signatures", "signature", "overflows", "column 0"}, "add");
  EXPECT_EQ(ref.count(), 1);
  EXPECT_EQ(toVec(ref.mean()), (Vec{1e308, 1}));
  ref.add(toRowMat({-1e308, 3}));  // a sum that fits: the mean is exact again
  EXPECT_EQ(toVec(ref.mean()), (Vec{0, 2}));
  // blend: the mean fits, but not the sum behind later adds (mean * count)
  ref.blend(toRowMat({1e308, 2}), 0.5);
  dpsym_test::expectCvError([&] { ref.blend(toRowMat({DBL_MAX, 2}), 1.0); }, {cv::Error::StsOutOfRange},
                            {"blended reference", "overflows", "column 0"}, "blend");
  EXPECT_EQ(ref.count(), 2);
  EXPECT_EQ(toVec(ref.mean()), (Vec{5e307, 2}));
  for (double v : toVec(ref.mean())) EXPECT_TRUE(std::isfinite(v));
}

// ---------------------------------------------------------------- exact sum

double exactSum(const Vec& terms) {
  dpsym::detail::ExactSum s;
  for (double x : terms) s.add(x);
  return s.sum();
}

TEST(ExactSum, KnownValuesOfMathFsum) {
  // from CPython's test_math.testFsum: exact cancellation and half-even rounding across partials
  const double p53 = std::ldexp(1.0, 53);
  const std::vector<std::pair<Vec, double>> cases = {
      {{}, 0.0},
      {{0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1}, 1.0},
      {{1e100, 1.0, -1e100, 1e-100, 1e50, -1.0, -1e50}, 1e-100},
      {{p53, -0.5, -std::ldexp(1.0, -54)}, p53 - 1.0},
      {{p53, 1.0, std::ldexp(1.0, -100)}, p53 + 2.0},
      {{p53 + 10.0, 1.0, std::ldexp(1.0, -100)}, p53 + 12.0},
      {{p53 - 4.0, 0.5, std::ldexp(1.0, -54)}, p53 - 3.0},
      {{1e-16, 1.0, 1e16}, 10000000000000002.0},
      {{1.7e308, -1.7e308, 1.0}, 1.0},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(exactSum(c.first), c.second) << ::testing::PrintToString(c.first);
    EXPECT_EQ(dpsym_test::refFsum(c.first), c.second) << ::testing::PrintToString(c.first);
  }
  // a running sum beyond the double range
  EXPECT_EQ(exactSum({DBL_MAX, DBL_MAX}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(exactSum({-DBL_MAX, -DBL_MAX, 1.0}), -std::numeric_limits<double>::infinity());
  dpsym::detail::ExactSum s;
  s.add(DBL_MAX);
  s.add(DBL_MAX);
  s.clear();
  s.add(0.5);
  EXPECT_EQ(s.sum(), 0.5);
}

TEST(ExactSum, OrderIndependentAndMatchesReference) {
  cv::RNG rng(37);
  for (int iter = 0; iter < 300; ++iter) {
    Vec terms(rng.uniform(1, 20));
    for (double& x : terms) {
      const double mantissa = rng.uniform(-1.0, 1.0);  // draws in this order
      x = mantissa * std::pow(10.0, rng.uniform(-20, 20));
    }
    const double want = dpsym_test::refFsum(terms);
    ASSERT_EQ(exactSum(terms), want);
    std::reverse(terms.begin(), terms.end());
    ASSERT_EQ(exactSum(terms), want);
    std::sort(terms.begin(), terms.end());
    ASSERT_EQ(exactSum(terms), want);
    ASSERT_EQ(dpsym_test::refFsum(terms), want);
  }
}

// ---------------------------------------------------------------- smoothing

TEST(Smoothing, HandCheckedAcrossTheSeam) {
  // W = 5, radius 1: column 0 averages columns 4, 0, 1.
  cv::Mat out;
  dpsym::smoothError(toRowMat({3, 0, 0, 6, 9}), out, 1);
  const Vec want = {4, 1, 2, 5, 6};
  EXPECT_EQ(toVec(out), want);
  EXPECT_EQ(dpsym_test::refSmooth({3, 0, 0, 6, 9}, 1), want);
  dpsym::smoothError(toRowMat({3, 0, 0, 6, 9}), out, 0);
  EXPECT_EQ(toVec(out), (Vec{3, 0, 0, 6, 9}));
  // the largest radius, 2*2+1 = 5 = W: every column is the mean of all
  dpsym::smoothError(toRowMat({3, 0, 0, 6, 9}), out, 2);
  EXPECT_EQ(toVec(out), Vec(5, 3.6));
}

// An error vector of period 2k+1: every window of 2k+1 columns holds the same
// values, so every smoothed value is the same and the ROI centre is column 0
// (ties: the smallest column). The values are not dyadic (squared differences
// with a mean of three signatures), so a running or ordered sum rounds the
// windows differently.
TEST(Smoothing, PeriodicErrorTiesGoToColumnZero) {
  cv::RNG rng(38);
  int notTied = 0, notZero = 0, notReference = 0;
  for (int iter = 0; iter < 1000; ++iter) {
    const int k = rng.uniform(1, 6), period = 2 * k + 1, W = period * rng.uniform(1, 12);
    Vec e(W);
    for (int x = 0; x < period; ++x) {
      const int a = rng.uniform(0, 5000), b = rng.uniform(0, 5000), c = rng.uniform(0, 5000);
      const double mean = (a + b + c) / 3.0;
      const double d = mean - rng.uniform(0, 5000);
      e[x] = d * d;
    }
    for (int x = period; x < W; ++x) e[x] = e[x - period];
    cv::Mat out;
    dpsym::smoothError(toRowMat(e), out, k);
    const Vec got = toVec(out);
    notTied += std::count_if(got.begin(), got.end(), [&](double v) { return v != got[0]; }) > 0;
    notZero += dpsym::motionRoi(toRowMat(e), 1, k).center != 0;
    const Vec want = dpsym_test::refSmooth(e, k);
    ASSERT_EQ(std::count(want.begin(), want.end(), want[0]), W) << "reference, k=" << k << " W=" << W;
    notReference += got != want;
  }
  EXPECT_EQ(notTied, 0) << "of 1000 vectors, smoothed values not all equal";
  EXPECT_EQ(notZero, 0) << "of 1000 vectors, ROI centre not column 0";
  EXPECT_EQ(notReference, 0) << "of 1000 vectors, smoothed values not the reference's";
}

TEST(Smoothing, OverflowIsAnError) {
  cv::Mat out;
  dpsym_test::expectCvError([&] { dpsym::smoothError(toRowMat({1e308, 1e308, 1e308, 0}), out, 1); },
                            {cv::Error::StsOutOfRange}, {"error", "smoothing", "overflows", "column 0"}, "window sum");
  dpsym_test::expectCvError([&] { dpsym::motionRoi(toRowMat({1e308, 1e308, 1e308, 0}), 1, 1); },
                            {cv::Error::StsOutOfRange}, {"overflows"}, "motionRoi");
  // a window sum that cancels exactly is fine, whatever the order
  dpsym::smoothError(toRowMat({1e308, -1e308, 1e308, -1e308, 3}), out, 2);
  EXPECT_EQ(toVec(out), Vec(5, 0.6));
}

TEST(Smoothing, RandomMatchesReference) {
  cv::RNG rng(35);
  for (int iter = 0; iter < 300; ++iter) {
    const int W = rng.uniform(1, 50), k = rng.uniform(0, (W - 1) / 2 + 1);
    Vec e(W);
    for (double& v : e) v = rng.uniform(0.0, 1e6);
    cv::Mat out;
    dpsym::smoothError(toRowMat(e), out, k);
    // exactly rounded window sums: the same bits as the reference
    ASSERT_EQ(toVec(out), dpsym_test::refSmooth(e, k)) << "W=" << W << " k=" << k;
  }
}

TEST(Smoothing, InvalidRadius) {
  for (int k : {-1, 3}) {  // W = 5: at most 2
    dpsym_test::expectCvError(
        [&] {
          cv::Mat out;
          dpsym::smoothError(toRowMat({1, 2, 3, 4, 5}), out, k);
        },
        dpsym_test::kValueErr, {"radius"}, "k " + std::to_string(k));
  }
}

// --------------------------------------------------------------- motion ROI

TEST(MotionRoi, HandChecked) {
  // ties go to the smallest column; width 3 starts one column left of c
  dpsym::MotionRoi roi = dpsym::motionRoi(toRowMat({0, 5, 2, 5}), 3);
  EXPECT_EQ(roi.center, 1);
  EXPECT_EQ(roi.width, 3);
  EXPECT_EQ(roi.start, 0);
  EXPECT_EQ(roi.bearing, -45.0);  // (1 + 0.5) * 360 / 4 - 180
  EXPECT_EQ(roi.error, 5.0);
  EXPECT_TRUE(roi.valid());
  // the ROI wraps around the seam: c = 0, width 4 -> columns 8, 9, 0, 1
  roi = dpsym::motionRoi(toRowMat({7, 1, 0, 0, 0, 0, 0, 0, 0, 1}), 4);
  EXPECT_EQ(roi.center, 0);
  EXPECT_EQ(roi.start, 8);
  EXPECT_EQ(roi.bearing, -162.0);
  // width W: the whole panorama
  roi = dpsym::motionRoi(toRowMat({0, 0, 1}), 3);
  EXPECT_EQ(roi.center, 2);
  EXPECT_EQ(roi.start, 1);
  // all zeros (identical signatures): column 0
  roi = dpsym::motionRoi(toRowMat({0, 0, 0, 0}), 1);
  EXPECT_EQ(roi.center, 0);
  EXPECT_EQ(roi.start, 0);
  EXPECT_FALSE(dpsym::MotionRoi().valid());
}

TEST(MotionRoi, SmoothingMovesTheArgmaxAcrossTheSeam) {
  // raw argmax: the isolated 7 at column 4; smoothed (k = 1): the cluster
  // 5, 6, 5 around the seam, centred at column 0.
  const Vec e = {6, 5, 0, 0, 7, 0, 0, 0, 0, 5};
  EXPECT_EQ(dpsym::motionRoi(toRowMat(e), 1).center, 4);
  cv::Mat score;
  const dpsym::MotionRoi roi = dpsym::motionRoi(toRowMat(e), 3, 1, score);
  EXPECT_EQ(roi.center, 0);
  EXPECT_EQ(roi.start, 9);
  EXPECT_NEAR(roi.error, 16.0 / 3, 1e-12);
  const Vec want = dpsym_test::refSmooth(e, 1);
  const Vec got = toVec(score);
  ASSERT_EQ(got.size(), want.size());
  for (size_t x = 0; x < want.size(); ++x) EXPECT_NEAR(got[x], want[x], 1e-12);
}

TEST(MotionRoi, RandomMatchesReference) {
  cv::RNG rng(36);
  for (int iter = 0; iter < 500; ++iter) {
    const int W = rng.uniform(1, 60);
    const int width = rng.uniform(1, W + 1);
    const int k = rng.uniform(0, 3) == 0 ? 0 : rng.uniform(0, (W - 1) / 2 + 1);
    // integer errors with few values: many ties, and exact smoothed sums
    const Vec e = randomIntVec(rng, W, 0, rng.uniform(1, 6));
    const Vec score = k ? dpsym_test::refSmooth(e, k) : e;
    const int c = dpsym_test::refArgmax(score);
    const dpsym::MotionRoi roi = dpsym::motionRoi(toRowMat(e), width, k);
    SCOPED_TRACE("W=" + std::to_string(W) + " width=" + std::to_string(width) + " k=" + std::to_string(k));
    ASSERT_EQ(roi.center, c);
    ASSERT_EQ(roi.width, width);
    ASSERT_EQ(roi.start, dpsym_test::refRoiStart(c, width, W));
    ASSERT_EQ(roi.bearing, dpsym_test::refBearing(c, W));
    ASSERT_NEAR(roi.error, score[c], 1e-12 * (1 + score[c]));
  }
}

TEST(MotionRoi, InvalidInput) {
  const cv::Mat e = toRowMat({1, 2, 3, 4});
  for (int width : {0, -3, 5})
    dpsym_test::expectCvError([&] { dpsym::motionRoi(e, width); }, dpsym_test::kValueErr, {"roi_width"},
                              "width " + std::to_string(width));
  dpsym_test::expectCvError([&] { dpsym::motionRoi(e, 2, 2); }, dpsym_test::kValueErr, {"smoothing"}, "smoothing 2");
  dpsym_test::expectCvError([&] { dpsym::motionRoi(cv::Mat(), 1); }, dpsym_test::kValueErr, {"error", "empty"},
                            "empty");
  cv::Mat n = e.clone();
  n.at<double>(0, 3) = std::numeric_limits<double>::quiet_NaN();
  dpsym_test::expectCvError([&] { dpsym::motionRoi(n, 1); }, dpsym_test::kValueErr, {"error", "NaN"}, "NaN");
}

// ------------------------------------------------ reference variance (docs/signatures.md)

// Plain loops written from the contract text. The population variance of
// the signatures by the two-pass formula (mean first, then the mean of the
// squared deviations): what Welford's update computes, up to rounding.
Vec twoPassVariance(const std::vector<Vec>& sigs) {
  const Vec m = dpsym_test::refMean(sigs);
  Vec v(m.size(), 0.0);
  for (const Vec& s : sigs)
    for (size_t x = 0; x < m.size(); ++x) v[x] += (s[x] - m[x]) * (s[x] - m[x]);
  for (double& x : v) x /= static_cast<double>(sigs.size());
  return v;
}

// The contract's update, literally: sum, mean = sum / n, m2 += (s - mean_old)(s - mean_new)
// (below 0 -> 0), variance = m2 / n. This file is built with -ffp-contract=off.
Vec welfordVariance(const std::vector<Vec>& sigs) {
  const size_t W = sigs.at(0).size();
  Vec sum(W, 0.0), mean(W, 0.0), m2(W, 0.0);
  for (size_t n = 0; n < sigs.size(); ++n) {
    for (size_t x = 0; x < W; ++x) {
      sum[x] = sum[x] + sigs[n][x];
      const double meanNew = sum[x] / static_cast<double>(n + 1);
      if (n > 0) {
        const double t = m2[x] + (sigs[n][x] - mean[x]) * (sigs[n][x] - meanNew);
        m2[x] = t < 0 ? 0 : t;
      }
      mean[x] = meanNew;
    }
  }
  Vec v(W);
  for (size_t x = 0; x < W; ++x) v[x] = m2[x] / static_cast<double>(sigs.size());
  return v;
}

TEST(ReferenceVariance, HandChecked) {
  dpsym::ReferenceSignature r;
  r.add(toRowMat({0, 3, 4}));
  EXPECT_EQ(toVec(r.variance()), (Vec{0, 0, 0}));  // one signature: 0
  r.add(toRowMat({2, 3, 0}));
  EXPECT_EQ(toVec(r.variance()), (Vec{1, 0, 4}));
  r.add(toRowMat({4, 3, 8}));
  // {0, 2, 4}: mean 2, variance 8/3; {4, 0, 8}: mean 4, variance 32/3
  const Vec v = toVec(r.variance());
  EXPECT_DOUBLE_EQ(v[0], 8.0 / 3);
  EXPECT_EQ(v[1], 0.0);
  EXPECT_DOUBLE_EQ(v[2], 32.0 / 3);
  // a copy
  r.variance().setTo(99);
  EXPECT_EQ(toVec(r.variance())[1], 0.0);
  r.reset();
  dpsym_test::expectCvError([&] { r.variance(); }, dpsym_test::kStateErr, {"reference is empty"}, "empty");
}

TEST(ReferenceVariance, FixedMeanIsThePopulationVariance) {
  cv::RNG rng(61);
  for (int iter = 0; iter < 200; ++iter) {
    const int n = rng.uniform(1, 9), W = rng.uniform(1, 40);
    // large offsets with small spread: the case the naive sum-of-squares formula gets wrong
    const double offset = rng.uniform(0, 3) == 0 ? 1e9 : 0;
    std::vector<Vec> sigs;
    dpsym::ReferenceSignature r;
    for (int i = 0; i < n; ++i) {
      Vec s = randomIntVec(rng, W, 0, 5000);
      for (double& x : s) x += offset;
      sigs.push_back(s);
      r.add(toRowMat(s));
      ASSERT_EQ(toVec(r.variance()), welfordVariance(sigs)) << iter;  // the contract's update, bit for bit
      const Vec want = twoPassVariance(sigs), got = toVec(r.variance());
      // Welford's error grows with ulp(mean) * |deviation|, not with mean^2 (the naive
      // sum-of-squares formula would be off by about 1e2 here at offset 1e9)
      for (int x = 0; x < W; ++x)
        ASSERT_NEAR(got[x], want[x], 1e-9 * (1 + want[x]) + 1e-15 * offset * 5000) << iter << " " << x;
    }
  }
}

TEST(ReferenceVariance, BlendIsTheExponentiallyWeightedVariance) {
  cv::RNG rng(62);
  for (int iter = 0; iter < 100; ++iter) {
    const int W = rng.uniform(1, 30), n = rng.uniform(1, 4);
    dpsym::ReferenceSignature r;
    std::vector<Vec> sigs;
    for (int i = 0; i < n; ++i) {
      sigs.push_back(randomIntVec(rng, W, 0, 1000));
      r.add(toRowMat(sigs.back()));
    }
    Vec mean = dpsym_test::refMean(sigs), var = twoPassVariance(sigs);
    for (int step = 0; step < 6; ++step) {
      const double a = rng.uniform(0.01, 1.0);
      const Vec s = randomIntVec(rng, W, 0, 1000);
      r.blend(toRowMat(s), a);
      for (int x = 0; x < W; ++x) {
        const double d = s[x] - mean[x];
        var[x] = (1 - a) * (var[x] + a * d * d);
        mean[x] = (1 - a) * mean[x] + a * s[x];
      }
      const Vec got = toVec(r.variance()), gotMean = toVec(r.mean());
      for (int x = 0; x < W; ++x) {
        ASSERT_NEAR(got[x], var[x], 1e-9 * (1 + var[x])) << iter << " " << step << " " << x;
        ASSERT_NEAR(gotMean[x], mean[x], 1e-9 * (1 + mean[x]));
      }
    }
    // rate 1: the newest signature only, variance 0
    r.blend(toRowMat(sigs[0]), 1.0);
    EXPECT_EQ(toVec(r.variance()), Vec(W, 0.0));
  }
}

TEST(ReferenceVariance, AddAfterBlendContinuesFromTheBlendedState) {
  dpsym::ReferenceSignature r;
  r.add(toRowMat({0}));
  r.add(toRowMat({4}));            // mean 2, variance 4, m2 8
  r.blend(toRowMat({6}), 0.5);     // d = 4: variance 0.5 * (4 + 0.5 * 16) = 6; mean 4, sum 8, m2 12
  EXPECT_EQ(toVec(r.variance()), (Vec{6}));
  EXPECT_EQ(toVec(r.mean()), (Vec{4}));
  r.add(toRowMat({1}));            // sum 9, mean 3: m2 = 12 + (1 - 4)(1 - 3) = 18, variance 6
  EXPECT_EQ(toVec(r.mean()), (Vec{3}));
  EXPECT_EQ(toVec(r.variance()), (Vec{6}));
}

TEST(ReferenceVariance, OverflowIsAnErrorOfVarianceOnly) {
  dpsym::ReferenceSignature r;
  r.add(toRowMat({1e200, 1}));
  r.add(toRowMat({-1e200, 3}));  // the mean (0, 2) is fine, the variance 1e400 is not
  EXPECT_EQ(toVec(r.mean()), (Vec{0, 2}));
  dpsym_test::expectCvError([&] { r.variance(); }, {cv::Error::StsOutOfRange},
                            {"variance of the reference signatures", "column 0"}, "variance overflow");
  r.reset();
  r.add(toRowMat({1, 1}));
  EXPECT_EQ(toVec(r.variance()), (Vec{0, 0}));
}

// ------------------------------------------------ z-score and symmetry difference

TEST(ZScoreError, HandCheckedAndFloor) {
  cv::Mat e;
  dpsym::zscoreError(toRowMat({10, 10, 10}), toRowMat({4, 0.5, 100}), toRowMat({7, 10, 20}), 1.0, e);
  // (3^2) / 4, 0 / 1 (0.5 below the floor), 100 / 100
  EXPECT_EQ(toVec(e), (Vec{2.25, 0, 1}));
  dpsym::zscoreError(toRowMat({10, 10}), toRowMat({0, 0}), toRowMat({7, 13}), 0.25, e);
  EXPECT_EQ(toVec(e), (Vec{36, 36}));
  for (double floor : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    dpsym_test::expectCvError(
        [&] { dpsym::zscoreError(toRowMat({1}), toRowMat({0}), toRowMat({1}), floor, e); }, dpsym_test::kValueErr,
        {"variance_floor"}, "floor " + std::to_string(floor));
  dpsym_test::expectCvError([&] { dpsym::zscoreError(toRowMat({1}), toRowMat({-1}), toRowMat({1}), 1, e); },
                            dpsym_test::kValueErr, {"variance", ">= 0"}, "negative variance");
  dpsym_test::expectCvError([&] { dpsym::zscoreError(toRowMat({1, 2}), toRowMat({1}), toRowMat({1, 2}), 1, e); },
                            dpsym_test::kSizeErr, {"variance", "length mismatch"}, "variance width");
  dpsym_test::expectCvError([&] { dpsym::zscoreError(toRowMat({1e154}), toRowMat({0}), toRowMat({0}), 1e-300, e); },
                            {cv::Error::StsOutOfRange}, {"z-score", "overflows"}, "overflow");
}

TEST(ZScoreError, RandomMatchesPlainLoop) {
  cv::RNG rng(63);
  for (int iter = 0; iter < 300; ++iter) {
    const int W = rng.uniform(1, 50);
    const Vec r = randomIntVec(rng, W, 0, 3000), s = randomIntVec(rng, W, 0, 3000);
    Vec v = randomIntVec(rng, W, 0, 50);
    for (double& x : v) x = x / 8;  // some below the floor, some 0
    const double floor = rng.uniform(0.1, 4.0);
    cv::Mat e;
    dpsym::zscoreError(toRowMat(r), toRowMat(v), toRowMat(s), floor, e);
    const Vec paper = dpsym_test::refError(r, s);
    Vec want(W);
    for (int x = 0; x < W; ++x) want[x] = paper[x] / std::max(v[x], floor);
    ASSERT_EQ(toVec(e), want) << iter;
  }
}

TEST(SymmetryDifference, RandomMatchesPlainLoop) {
  cv::RNG rng(64);
  for (int depth : {CV_8U, CV_16U, CV_32F})
    for (int iter = 0; iter < 50; ++iter) {
      const int rows = rng.uniform(1, 20), cols = rng.uniform(1, 40);
      const cv::Mat a = dpsym_test::randomMap(rng, rows, cols, depth, depth == CV_32F ? -400 : 0,
                                              depth == CV_8U ? 256 : 65536);
      const cv::Mat b = dpsym_test::randomMap(rng, rows, cols, depth, depth == CV_32F ? -400 : 0,
                                              depth == CV_8U ? 256 : 65536);
      cv::Mat e;
      dpsym::symmetryDifference(a, b, e);
      const Grid ga = dpsym_test::toGrid(a), gb = dpsym_test::toGrid(b);
      Vec want(cols, 0.0);
      for (int x = 0; x < cols; ++x)
        for (int y = 0; y < rows; ++y) want[x] += std::abs(gb[y][x] - ga[y][x]);
      ASSERT_EQ(e.type(), CV_64FC1);
      ASSERT_EQ(toVec(e), want) << depth << " " << iter;
    }
  cv::Mat e;
  dpsym_test::expectCvError(
      [&] { dpsym::symmetryDifference(cv::Mat(3, 4, CV_16U, cv::Scalar(0)), cv::Mat(4, 4, CV_16U, cv::Scalar(0)), e); },
      {cv::Error::StsUnmatchedSizes}, {"size mismatch", "3x4", "4x4"}, "heights");
  dpsym_test::expectCvError(
      [&] { dpsym::symmetryDifference(cv::Mat(3, 4, CV_16U, cv::Scalar(0)), cv::Mat(3, 4, CV_8U, cv::Scalar(0)), e); },
      {cv::Error::StsUnmatchedSizes}, {"type mismatch"}, "types");
}

// ------------------------------------------------ several ROIs (docs/signatures.md)

int circDist(int a, int b, int W) {
  const int d = std::abs(a - b);
  return std::min(d, W - d);
}

// The extent from the contract, by brute force: among the circular arcs
// (start, length) that contain c and whose columns all have score >= v[c]/2,
// the longest; the whole circle is reported as 0 .. W-1.
std::pair<int, int> bruteExtent(const Vec& v, int c) {
  const int W = static_cast<int>(v.size());
  const double half = v[c] * 0.5;
  int bestStart = c, bestLen = 1;
  for (int len = 1; len <= W; ++len)
    for (int off = 0; off < len; ++off) {  // c is the off-th column of the arc
      bool ok = true;
      for (int j = 0; j < len && ok; ++j) {
        const int x = ((c - off + j) % W + W) % W;
        ok = x == c || v[x] >= half;
      }
      if (ok && len > bestLen) bestLen = len, bestStart = ((c - off) % W + W) % W;
    }
  if (bestLen == W) return {0, W - 1};
  return {bestStart, (bestStart + bestLen - 1) % W};
}

// The greedy selection, literally.
std::vector<int> refPeaks(const Vec& v, int k, int sep) {
  const int W = static_cast<int>(v.size());
  std::vector<int> chosen;
  while (static_cast<int>(chosen.size()) < k) {
    int best = -1;
    for (int x = 0; x < W; ++x) {
      bool far = true;
      for (int c : chosen) far = far && circDist(x, c, W) >= sep;
      if (far && (best < 0 || v[x] > v[best])) best = x;
    }
    if (best < 0) break;
    chosen.push_back(best);
  }
  return chosen;
}

TEST(MotionRois, HandChecked) {
  const Vec v = {7, 0, 9, 1, 0, 6, 1, 8, 0, 0};
  // separation 3: 9 at column 2 rules out columns 0..4, 8 at column 7 rules out 5..9: two ROIs
  std::vector<dpsym::MotionRoi> r = dpsym::motionRois(toRowMat(v), 3, 4, 3);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].center, 2);
  EXPECT_EQ(r[1].center, 7);
  EXPECT_EQ(r[1].error, 8.0);
  EXPECT_EQ(r[1].start, 6);
  EXPECT_EQ(r[1].bearing, dpsym_test::refBearing(7, 10));
  // separation 2: then 7 at column 0 (2 from column 2, 3 from column 7 across the seam), then 6 at column 5
  r = dpsym::motionRois(toRowMat(v), 3, 4, 2);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[2].center, 0);
  EXPECT_EQ(r[2].start, 9);
  EXPECT_EQ(r[3].center, 5);
  // k = 1 is motionRoi
  r = dpsym::motionRois(toRowMat(v), 3, 1, 2);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].center, dpsym::motionRoi(toRowMat(v), 3).center);
}

TEST(MotionRois, RandomMatchesReference) {
  cv::RNG rng(65);
  for (int iter = 0; iter < 2000; ++iter) {
    const int W = rng.uniform(1, 40);
    const Vec v = randomIntVec(rng, W, 0, rng.uniform(1, 6));  // few values: many ties
    const int width = rng.uniform(1, W + 1), k = rng.uniform(1, 8);
    const int separation = rng.uniform(0, W + 2);
    const int sep = separation == 0 ? width : separation;
    SCOPED_TRACE("iter " + std::to_string(iter) + " W=" + std::to_string(W) + " k=" + std::to_string(k) +
                 " sep=" + std::to_string(sep));
    const std::vector<dpsym::MotionRoi> got = dpsym::motionRois(toRowMat(v), width, k, separation);
    const std::vector<int> want = refPeaks(v, k, sep);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) {
      const int c = want[i];
      ASSERT_EQ(got[i].center, c) << i;
      ASSERT_EQ(got[i].width, width);
      ASSERT_EQ(got[i].start, dpsym_test::refRoiStart(c, width, W));
      ASSERT_EQ(got[i].bearing, dpsym_test::refBearing(c, W));
      ASSERT_EQ(got[i].error, v[c]);
      const std::pair<int, int> ext = bruteExtent(v, c);
      ASSERT_EQ(got[i].extentStart, ext.first) << i;
      ASSERT_EQ(got[i].extentEnd, ext.second) << i;
    }
    // the first is motionRoi's
    const dpsym::MotionRoi one = dpsym::motionRoi(toRowMat(v), width);
    ASSERT_EQ(one.center, got[0].center);
    ASSERT_EQ(one.extentStart, got[0].extentStart);
    ASSERT_EQ(one.extentEnd, got[0].extentEnd);
  }
}

TEST(MotionRois, ExtentsWrapAndTies) {
  // the peak 5 at column 5; 3 at column 4 and 4 at column 0 are >= 2.5: the run 4, 5, 0 crosses the seam
  std::vector<dpsym::MotionRoi> r = dpsym::motionRois(toRowMat({4, 0, 0, 0, 3, 5}), 1, 1);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].center, 5);
  EXPECT_EQ(r[0].extentStart, 4);
  EXPECT_EQ(r[0].extentEnd, 0);
  // every column >= half: the whole circle, 0 .. W-1
  r = dpsym::motionRois(toRowMat({3, 4, 2, 3}), 1, 1);
  EXPECT_EQ(r[0].center, 1);
  EXPECT_EQ(std::make_pair(r[0].extentStart, r[0].extentEnd), std::make_pair(0, 3));
  // exactly half counts; a tie of the maximum goes to the smallest column
  r = dpsym::motionRois(toRowMat({1, 2, 0, 2, 1, 0}), 1, 5, 2);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].center, 1);
  EXPECT_EQ(std::make_pair(r[0].extentStart, r[0].extentEnd), std::make_pair(0, 1));
  EXPECT_EQ(r[1].center, 3);  // distance 2 from 1
  EXPECT_EQ(std::make_pair(r[1].extentStart, r[1].extentEnd), std::make_pair(3, 4));
  EXPECT_EQ(r[2].center, 5);  // 0 is 1 from 1; 5 is 2 from 3 and 2 from 1 (across the seam)
  // k beyond the separable peaks: fewer ROIs; separation > W/2: one
  EXPECT_EQ(dpsym::motionRois(toRowMat({1, 2, 0, 2, 1, 0}), 1, 10, 4).size(), 1u);
  EXPECT_EQ(dpsym::motionRois(toRowMat({1, 2, 0, 2, 1, 0}), 1, 10, 1).size(), 6u);
  // separation 0: the ROI width
  r = dpsym::motionRois(toRowMat({9, 8, 7, 6, 5, 4, 3, 2}), 3, 3, 0);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].center, 0);
  EXPECT_EQ(r[1].center, 3);
}

TEST(MotionRois, InvalidInput) {
  const cv::Mat e = toRowMat({1, 2, 3, 4});
  dpsym_test::expectCvError([&] { dpsym::motionRois(e, 0, 1, 1); }, dpsym_test::kValueErr, {"roi_width"}, "width");
  dpsym_test::expectCvError([&] { dpsym::motionRois(e, 5, 1, 1); }, dpsym_test::kValueErr, {"roi_width"}, "width");
  dpsym_test::expectCvError([&] { dpsym::motionRois(e, 1, 0, 1); }, dpsym_test::kValueErr, {"peaks"}, "k");
  dpsym_test::expectCvError([&] { dpsym::motionRois(e, 1, 1, -1); }, dpsym_test::kValueErr, {"peak_separation"},
                            "separation");
  dpsym_test::expectCvError([&] { dpsym::motionRois(cv::Mat(), 1, 1, 1); }, dpsym_test::kValueErr, {"score", "empty"},
                            "empty");
  cv::Mat n = e.clone();
  n.at<double>(0, 1) = std::numeric_limits<double>::infinity();
  dpsym_test::expectCvError([&] { dpsym::motionRois(n, 1, 1, 1); }, dpsym_test::kValueErr, {"score"}, "inf");
}

// ------------------------------------------------------------------ bearing

TEST(Bearing, Formula) {
  EXPECT_EQ(dpsym::columnBearing(0, 360), -179.5);
  EXPECT_EQ(dpsym::columnBearing(359, 360), 179.5);
  EXPECT_EQ(dpsym::columnBearing(179.5, 360), 0.0);
  EXPECT_EQ(dpsym::columnBearing(0, 1), 0.0);
  EXPECT_EQ(dpsym::columnBearing(3, 8), -22.5);
  for (int W : {1, 7, 720})
    for (int u = 0; u < W; u += 3) EXPECT_EQ(dpsym::columnBearing(u, W), dpsym_test::refBearing(u, W));
  dpsym_test::expectCvError([] { dpsym::columnBearing(0, 0); }, dpsym_test::kValueErr, {"width"}, "width 0");
  dpsym_test::expectCvError([] { dpsym::columnBearing(std::nan(""), 8); }, dpsym_test::kValueErr, {"column"}, "NaN");
}

}  // namespace
