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
        dpsym_test::kValueErr, {"smoothing"}, "k " + std::to_string(k));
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
