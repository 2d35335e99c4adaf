// Unit tests of dpsym::hysteresis and HysteresisParams (spec section 3)
// against the flood-fill reference in reference_axes.hpp and hand-checked
// images, with emphasis on connectivity across the panorama seam.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/hysteresis.hpp>

#include "reference_axes.hpp"
#include "signature_test_util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using dpsym::Border;
using dpsym::StageBorder;
using dpsym_test::Grid;

cv::Mat runLib(const cv::Mat& N, double low, double high, bool wrap, bool binary = false) {
  cv::Mat H;
  dpsym::hysteresis(N, H, low, high, wrap ? Border::Wrap : Border::Clip, binary);
  return H;
}

// Library vs reference for every border and output mode.
int compareAll(const cv::Mat& N, double low, double high, const std::string& what) {
  int bad = 0;
  for (bool wrap : {false, true})
    for (bool binary : {false, true}) {
      const std::string ctx = what + " low=" + std::to_string(low) + " high=" + std::to_string(high) + " " +
                              dpsym_test::borderText(wrap) + (binary ? " binary" : " grey") + "\nN=\n" +
                              dpsym_test::gridText(dpsym_test::toGrid(N));
      const cv::Mat before = N.clone();
      const cv::Mat H = runLib(N, low, high, wrap, binary);
      bad += dpsym_test::compareGrid(H, binary ? CV_8UC1 : N.type(),
                                     dpsym_test::refHysteresis(dpsym_test::toGrid(before), low, high, wrap, binary),
                                     ctx);
      EXPECT_EQ(cv::norm(N, before, cv::NORM_INF), 0.0) << "input modified";
    }
  return bad;
}

// ------------------------------------------------------------ hand-checked

// A weak chain (4s) joined diagonally to a strong pixel (9); an isolated weak
// pixel (5) and pixels below low (2).
const Grid kChain = {{0, 0, 0, 0, 0, 0, 5},
                     {0, 4, 0, 0, 2, 0, 0},
                     {0, 0, 4, 4, 0, 0, 0},
                     {0, 0, 0, 0, 9, 0, 0}};
const Grid kChainKept = {{0, 0, 0, 0, 0, 0, 0},
                         {0, 4, 0, 0, 0, 0, 0},
                         {0, 0, 4, 4, 0, 0, 0},
                         {0, 0, 0, 0, 9, 0, 0}};

// Weak pixels on the right edge joined across the seam (diagonally at the
// bottom) to a strong pixel on the left edge.
const Grid kSeam = {{0, 0, 0, 0, 3},
                    {0, 0, 0, 0, 3},
                    {8, 0, 0, 0, 0},
                    {0, 0, 3, 0, 0}};
const Grid kSeamClip = {{0, 0, 0, 0, 0},
                        {0, 0, 0, 0, 0},
                        {8, 0, 0, 0, 0},
                        {0, 0, 0, 0, 0}};
const Grid kSeamWrap = {{0, 0, 0, 0, 3},
                        {0, 0, 0, 0, 3},
                        {8, 0, 0, 0, 0},
                        {0, 0, 0, 0, 0}};

TEST(HandChecked, ReferenceReproducesHandImages) {
  EXPECT_EQ(dpsym_test::refHysteresis(kChain, 3, 8, false, false), kChainKept);
  EXPECT_EQ(dpsym_test::refHysteresis(kChain, 3, 8, true, false), kChainKept);  // 5 at (0,6) is not near column 0
  EXPECT_EQ(dpsym_test::refHysteresis(kSeam, 3, 8, false, false), kSeamClip);
  EXPECT_EQ(dpsym_test::refHysteresis(kSeam, 3, 8, true, false), kSeamWrap);
}

TEST(HandChecked, ChainAndSeam) {
  for (int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    SCOPED_TRACE(cv::typeToString(type));
    const cv::Mat chain = dpsym_test::matOf(type, kChain), seam = dpsym_test::matOf(type, kSeam);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(chain, 3, 8, false), type, kChainKept, "chain clip"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(chain, 3, 8, true), type, kChainKept, "chain wrap"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(seam, 3, 8, false), type, kSeamClip, "seam clip"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(seam, 3, 8, true), type, kSeamWrap, "seam wrap"), 0);
  }
}

TEST(HandChecked, DiagonalAcrossTheSeamBothWays) {
  // (1, W-1) strong; (0, 0) and (2, 0) weak: both diagonals across the seam.
  const Grid N = {{2, 0, 0, 0}, {0, 0, 0, 9}, {2, 0, 0, 0}, {0, 0, 0, 0}, {2, 0, 0, 0}};
  const Grid wrap = {{2, 0, 0, 0}, {0, 0, 0, 9}, {2, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  const Grid clip = {{0, 0, 0, 0}, {0, 0, 0, 9}, {0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}};
  const cv::Mat m = dpsym_test::matOf(CV_16UC1, N);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 2, 9, true), CV_16UC1, wrap, "wrap"), 0);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 2, 9, false), CV_16UC1, clip, "clip"), 0);
}

TEST(HandChecked, ComponentsJoinedOnlyAcrossTheSeam) {
  // Three components under clip: A = (0,0), B = column 5 rows 0..2, C = (3,0)
  // strong. Across the seam A touches B (rows 0 and 1) and B touches C
  // (diagonally, (2,5)-(3,0)): under wrap all three are one component.
  const Grid N = {{3, 0, 0, 0, 0, 3},
                  {0, 0, 0, 0, 0, 3},
                  {0, 0, 0, 0, 0, 3},
                  {9, 0, 0, 0, 0, 0},
                  {0, 0, 0, 0, 0, 0}};
  const Grid clip = {{0, 0, 0, 0, 0, 0},
                     {0, 0, 0, 0, 0, 0},
                     {0, 0, 0, 0, 0, 0},
                     {9, 0, 0, 0, 0, 0},
                     {0, 0, 0, 0, 0, 0}};
  EXPECT_EQ(dpsym_test::refHysteresis(N, 3, 9, true, false), N);
  EXPECT_EQ(dpsym_test::refHysteresis(N, 3, 9, false, false), clip);
  for (int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    const cv::Mat m = dpsym_test::matOf(type, N);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 3, 9, true), type, N, "wrap"), 0);
    EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 3, 9, false), type, clip, "clip"), 0);
  }
  // A weak row around the whole cylinder with one strong pixel: all kept.
  const Grid ring = {{3, 3, 3, 9, 3, 3}, {0, 0, 0, 0, 0, 0}};
  EXPECT_EQ(dpsym_test::compareGrid(runLib(dpsym_test::matOf(CV_8UC1, ring), 3, 9, true), CV_8UC1, ring, "ring"), 0);
}

TEST(HandChecked, ThresholdsAreInclusiveAndExactForFractions) {
  const Grid N = {{0, 2, 3, 4, 0, 5, 0}};
  const cv::Mat m = dpsym_test::matOf(CV_16UC1, N);
  // N >= low = 3 connects 3-4; N >= high = 4 is strong: 3, 4 kept; 5 strong alone
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 3, 4, false), CV_16UC1, Grid{{0, 0, 3, 4, 0, 5, 0}}, "3/4"), 0);
  // low = 2.5: 2 is not >= 2.5
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 2.5, 4, false), CV_16UC1, Grid{{0, 0, 3, 4, 0, 5, 0}}, "2.5/4"), 0);
  // low = 2: 2 joins
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 2, 4, false), CV_16UC1, Grid{{0, 2, 3, 4, 0, 5, 0}}, "2/4"), 0);
  // high = 4.5: 4 is weak, 5 strong; the chain 2-3-4 has no strong pixel
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 2, 4.5, false), CV_16UC1, Grid{{0, 0, 0, 0, 0, 5, 0}}, "2/4.5"), 0);
  // low == high: a plain threshold
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 3, 3, false), CV_16UC1, Grid{{0, 0, 3, 4, 0, 5, 0}}, "3/3"), 0);
  // beyond the type's range: nothing is strong
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 1, 1e9, false), CV_16UC1, Grid{{0, 0, 0, 0, 0, 0, 0}}, "1e9"), 0);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(dpsym_test::matOf(CV_8UC1, N), 1, 256, false), CV_8UC1,
                                    Grid{{0, 0, 0, 0, 0, 0, 0}}, "256 on 8U"),
            0);
  // negative low: every pixel is weak, so everything joined to a strong pixel
  // is kept (zeros keep their value 0 in grey output, 255 in binary)
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, -5, 5, false), CV_16UC1, N, "-5/5 grey"), 0);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, -5, 5, false, true), CV_8UC1, Grid{{255, 255, 255, 255, 255, 255, 255}},
                                    "-5/5 binary"),
            0);
}

TEST(HandChecked, LowZeroKeepsZerosInBinaryOutput) {
  // The spec literally: with low = 0 every pixel has N >= low, so the whole
  // image is one component; binary output is 255 everywhere once one pixel is
  // strong, and 0 everywhere otherwise.
  const Grid N = {{0, 0, 0}, {0, 7, 0}};
  const cv::Mat m = dpsym_test::matOf(CV_8UC1, N);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 0, 7, false, true), CV_8UC1, Grid{{255, 255, 255}, {255, 255, 255}}, ""),
            0);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(m, 0, 8, false, true), CV_8UC1, Grid{{0, 0, 0}, {0, 0, 0}}, ""), 0);
  EXPECT_EQ(compareAll(m, 0, 7, "low 0"), 0);
}

TEST(HandChecked, FloatThresholdsAreExact) {
  // N = 0.1f: kept with high = (double)0.1f, not with the next double above it.
  const float v = 0.1f;
  cv::Mat m(1, 3, CV_32FC1, cv::Scalar(0));
  m.at<float>(0, 1) = v;
  const double exact = static_cast<double>(v);
  const double above = std::nextafter(exact, 1.0);
  EXPECT_EQ(runLib(m, exact, exact, false).at<float>(0, 1), v);
  EXPECT_EQ(runLib(m, above, above, false).at<float>(0, 1), 0.0f);
  EXPECT_EQ(runLib(m, 0.1, 0.1, false).at<float>(0, 1), v);  // 0.1f > 0.1
  EXPECT_EQ(compareAll(m, above, above, "above"), 0);
  EXPECT_EQ(compareAll(m, exact, exact, "exact"), 0);
}

TEST(HandChecked, BinaryOutputType) {
  const cv::Mat m = dpsym_test::matOf(CV_32FC1, kChain);
  const cv::Mat H = runLib(m, 3, 8, false, true);
  ASSERT_EQ(H.type(), CV_8UC1);
  Grid expected = kChainKept;
  for (auto& row : expected)
    for (double& x : row) x = x ? 255 : 0;
  EXPECT_EQ(dpsym_test::compareGrid(H, CV_8UC1, expected, ""), 0);
}

// ------------------------------------------------------- random vs reference

class RandomImages : public ::testing::TestWithParam<int /*depth*/> {};

TEST_P(RandomImages, MatchReference) {
  const int depth = GetParam();
  cv::RNG rng(200 + depth);
  const double thresholds[] = {0, 1, 1.5, 2, 3, 4, 6.25, 9, 20};
  int bad = 0;
  for (int iter = 0; iter < 300 && bad == 0; ++iter) {
    const int rows = rng.uniform(1, 9), cols = rng.uniform(1, 14);
    // sparse: most pixels 0, like an axes image
    cv::Mat N = dpsym_test::randomMap(rng, rows, cols, depth, 0, 12);
    const double zeroShare = rng.uniform(0.0, 0.8);
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        if (rng.uniform(0.0, 1.0) < zeroShare) {
          if (depth == CV_8U) N.at<uchar>(y, x) = 0;
          if (depth == CV_16U) N.at<ushort>(y, x) = 0;
          if (depth == CV_32F) N.at<float>(y, x) = 0;
        }
    double low = thresholds[rng.uniform(0, 9)], high = thresholds[rng.uniform(0, 9)];
    if (low > high) std::swap(low, high);
    bad += compareAll(N, low, high, "iteration " + std::to_string(iter));
  }
  EXPECT_EQ(bad, 0);
}

INSTANTIATE_TEST_SUITE_P(Depths, RandomImages, ::testing::Values(CV_8U, CV_16U, CV_32F));

TEST(RandomImagesExtra, LargeImageMatchesReference) {
  cv::RNG rng(5);
  const cv::Mat N = dpsym_test::randomMap(rng, 60, 120, CV_16U, -20, 10);  // about 2/3 zeros
  EXPECT_EQ(compareAll(N, 3, 8, "large"), 0);
}

// Both ways of detail/hysteresis_impl.hpp, each forced, against the
// reference: the flood (sparse images) and the labelling (dense ones).
int compareMethod(const cv::Mat& N, double low, double high, dpsym::detail::HysteresisMethod method,
                  const std::string& what) {
  int bad = 0;
  for (bool wrap : {false, true})
    for (bool binary : {false, true}) {
      cv::Mat H;
      dpsym::detail::hysteresisWith(N, H, low, high, wrap ? Border::Wrap : Border::Clip, binary, method);
      bad += dpsym_test::compareGrid(H, binary ? CV_8UC1 : N.type(),
                                     dpsym_test::refHysteresis(dpsym_test::toGrid(N), low, high, wrap, binary),
                                     what + " low=" + std::to_string(low) + " high=" + std::to_string(high) + " " +
                                         dpsym_test::borderText(wrap) + (binary ? " binary" : " grey") + "\nN=\n" +
                                         dpsym_test::gridText(dpsym_test::toGrid(N)));
    }
  return bad;
}

TEST(Methods, FloodAndLabelsMatchReference) {
  using dpsym::detail::HysteresisMethod;
  const double thresholds[] = {-1, 0, 1, 2, 2.5, 4, 7, 11, 300};
  for (int depth : {CV_8U, CV_16U, CV_32F}) {
    cv::RNG rng(300 + depth);
    int bad = 0;
    for (int iter = 0; iter < 200 && bad == 0; ++iter) {
      // widths and heights from 1 (a pixel is its own neighbour across the seam when W = 1)
      const int rows = rng.uniform(1, 10), cols = rng.uniform(1, 12);
      const cv::Mat N = dpsym_test::randomMap(rng, rows, cols, depth, -rng.uniform(0, 20), 12);
      double low = thresholds[rng.uniform(0, 9)], high = thresholds[rng.uniform(0, 9)];
      if (low > high) std::swap(low, high);
      for (HysteresisMethod m : {HysteresisMethod::Flood, HysteresisMethod::Labels})
        bad += compareMethod(N, low, high, m, std::string(m == HysteresisMethod::Flood ? "flood" : "labels") +
                                                  " iteration " + std::to_string(iter));
    }
    EXPECT_EQ(bad, 0) << "depth " << depth;
  }
}

TEST(Methods, LongChainsZigzagAcrossTheSeam) {
  // One 8-connected chain down 120 rows that crosses the seam every 10 rows,
  // strong only at its bottom end; the flood must follow it up and across.
  using dpsym::detail::HysteresisMethod;
  const int rows = 120, cols = 9;
  Grid g(rows, std::vector<double>(cols, 0));
  int x = 0, dir = -1;
  for (int y = 0; y < rows; ++y) {
    g[y][x] = 5;
    if (y % 10 == 9) dir = -dir;
    x = ((x + dir) % cols + cols) % cols;
  }
  g[rows - 1][(x - dir + cols) % cols] = 9;
  const cv::Mat N = dpsym_test::matOf(CV_8UC1, g);
  for (HysteresisMethod m : {HysteresisMethod::Auto, HysteresisMethod::Flood, HysteresisMethod::Labels})
    EXPECT_EQ(compareMethod(N, 5, 9, m, "zigzag"), 0);
  const auto kept = dpsym_test::refHysteresisKeep(dpsym_test::toGrid(N), 5, 9, true);
  EXPECT_TRUE(kept[0][0]) << "the chain is one component under wrap";
}

TEST(Methods, SparseAndDenseImagesOfPanoramaSize) {
  // an axes-like image (about 8 % of the pixels, short vertical chains: the
  // flood) and a dense one (the labelling), 256 x 1024
  cv::RNG rng(31);
  cv::Mat sparse(256, 1024, CV_16UC1, cv::Scalar(0));
  for (int c = 0; c < 5000; ++c) {
    int x = rng.uniform(0, 1024), y = rng.uniform(0, 256);
    for (int len = rng.uniform(1, 9); len > 0 && y < 256; --len, ++y) {
      sparse.at<ushort>(y, x) = static_cast<ushort>(rng.uniform(1, 40));
      x = (x + rng.uniform(-1, 2) + 1024) % 1024;
    }
  }
  ASSERT_LT(cv::countNonZero(sparse), 256 * 1024 / 8);
  EXPECT_EQ(compareAll(sparse, 8, 16, "sparse"), 0);
  cv::Mat dense = dpsym_test::randomMap(rng, 256, 1024, CV_16U, 0, 40);
  EXPECT_EQ(compareAll(dense, 20, 35, "dense"), 0);
}

TEST(Methods, InPlace) {
  cv::RNG rng(32);
  for (int type : {CV_8UC1, CV_16UC1, CV_32FC1}) {
    const cv::Mat N = dpsym_test::randomMap(rng, 12, 17, CV_MAT_DEPTH(type), -10, 10);
    for (bool wrap : {false, true}) {
      cv::Mat m = N.clone();
      dpsym::hysteresis(m, m, 3, 7, wrap ? Border::Wrap : Border::Clip, false);
      EXPECT_EQ(dpsym_test::compareGrid(m, type, dpsym_test::refHysteresis(dpsym_test::toGrid(N), 3, 7, wrap, false),
                                        "in place"),
                0);
    }
  }
  cv::Mat m = dpsym_test::randomMap(rng, 12, 17, CV_8U, -10, 10), before = m.clone();
  dpsym::hysteresis(m, m, 3, 7, Border::Wrap, true);
  EXPECT_EQ(dpsym_test::compareGrid(m, CV_8UC1, dpsym_test::refHysteresis(dpsym_test::toGrid(before), 3, 7, true, true),
                                    "binary in place"),
            0);
}

TEST(RandomImagesExtra, NonContinuousInputAndPreallocatedOutput) {
  cv::RNG rng(6);
  const cv::Mat big = dpsym_test::randomMap(rng, 20, 30, CV_8U, -6, 10);
  const cv::Mat roi = big(cv::Rect(4, 3, 17, 11));
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_EQ(compareAll(roi, 3, 7, "roi"), 0);
  cv::Mat H(roi.size(), CV_8UC1, cv::Scalar(77));
  const uchar* data = H.data;
  dpsym::hysteresis(roi, H, 3, 7, Border::Wrap);
  EXPECT_EQ(H.data, data);
  EXPECT_EQ(dpsym_test::compareGrid(H, CV_8UC1, dpsym_test::refHysteresis(dpsym_test::toGrid(roi), 3, 7, true, false),
                                    ""),
            0);
}

// -------------------------------------------------------------- parameters

TEST(HysteresisParams, DefaultsAndOverload) {
  const dpsym::HysteresisParams p;
  EXPECT_LE(p.low, p.high);
  EXPECT_EQ(p.border, StageBorder::FollowSymmetry);
  EXPECT_FALSE(p.binary);
  EXPECT_NO_THROW(p.validate());
  // the params overload resolves the border from the DPS border
  const cv::Mat m = dpsym_test::matOf(CV_16UC1, kSeam);
  dpsym::HysteresisParams q;
  q.low = 3;
  q.high = 8;
  cv::Mat H;
  dpsym::hysteresis(m, H, q, Border::Wrap);
  EXPECT_EQ(dpsym_test::compareGrid(H, CV_16UC1, kSeamWrap, "follow wrap"), 0);
  dpsym::hysteresis(m, H, q, Border::Clip);
  EXPECT_EQ(dpsym_test::compareGrid(H, CV_16UC1, kSeamClip, "follow clip"), 0);
  q.border = StageBorder::Clip;
  dpsym::hysteresis(m, H, q, Border::Wrap);
  EXPECT_EQ(dpsym_test::compareGrid(H, CV_16UC1, kSeamClip, "explicit clip"), 0);
  q.border = StageBorder::Wrap;
  q.binary = true;
  dpsym::hysteresis(m, H, q, Border::Clip);
  EXPECT_EQ(H.type(), CV_8UC1);
  EXPECT_EQ(H.at<uchar>(0, 4), 255);
}

TEST(HysteresisParams, FileStorageRoundTrip) {
  for (StageBorder b : {StageBorder::FollowSymmetry, StageBorder::Clip, StageBorder::Wrap})
    for (bool binary : {false, true}) {
      dpsym::HysteresisParams p;
      p.low = 1.0 / 3;
      p.high = 12.75;
      p.border = b;
      p.binary = binary;
      cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
      out << "hysteresis" << "{";
      p.write(out);
      out << "}";
      const std::string yaml = out.releaseAndGetString();
      SCOPED_TRACE(yaml);
      cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
      dpsym::HysteresisParams q;
      q.low = 99;
      q.high = 100;
      q.border = b == StageBorder::Wrap ? StageBorder::Clip : StageBorder::Wrap;
      q.binary = !binary;
      q.read(in["hysteresis"]);
      EXPECT_EQ(q.low, p.low);
      EXPECT_EQ(q.high, p.high);
      EXPECT_EQ(q.border, b);
      EXPECT_EQ(q.binary, binary);
    }
  // absent keys keep their values
  cv::FileStorage in("%YAML:1.0\nhysteresis: { high: 30 }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym::HysteresisParams q;
  q.low = 2;
  q.read(in["hysteresis"]);
  EXPECT_EQ(q.low, 2);
  EXPECT_EQ(q.high, 30);
  EXPECT_EQ(q.border, StageBorder::FollowSymmetry);
  EXPECT_FALSE(q.binary);
}

// ------------------------------------------------------------ invalid input

TEST(InvalidInput, Thresholds) {
  const cv::Mat m(3, 4, CV_16UC1, cv::Scalar(1));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Case {
    double low, high;
    const char* word;
  };
  for (const Case& c : {Case{5, 4, "low"}, Case{nan, 4, "low"}, Case{1, nan, "high"}, Case{1, inf, "high"},
                        Case{-inf, 4, "low"}}) {
    dpsym_test::expectCvError([&] { runLib(m, c.low, c.high, false); }, dpsym_test::kValueErr, {c.word},
                              "low " + std::to_string(c.low) + " high " + std::to_string(c.high));
    dpsym::HysteresisParams p;
    p.low = c.low;
    p.high = c.high;
    dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {c.word}, "validate");
  }
  dpsym_test::expectCvError([&] { runLib(m, 5, 4, false); }, dpsym_test::kValueErr, {"low", "<= high"},
                            "message of low > high");
}

TEST(InvalidInput, Images) {
  auto call = [](const cv::Mat& N) { return [N] { runLib(N, 1, 2, true); }; };
  dpsym_test::expectCvError(call(cv::Mat()), dpsym_test::kValueErr, {"N", "empty"}, "empty");
  dpsym_test::expectCvError(call(cv::Mat(3, 4, CV_8UC3, cv::Scalar::all(1))), dpsym_test::kFormatErr, {"N"},
                            "3 channels");
  dpsym_test::expectCvError(call(cv::Mat(3, 4, CV_64FC1, cv::Scalar(1))), dpsym_test::kFormatErr, {"N"}, "CV_64F");
  cv::Mat nanImg(3, 4, CV_32FC1, cv::Scalar(1));
  nanImg.at<float>(2, 1) = std::numeric_limits<float>::quiet_NaN();
  dpsym_test::expectCvError(call(nanImg), dpsym_test::kValueErr, {"N", "NaN"}, "NaN pixel");
}

}  // namespace
