// Unit tests of dpsym::rowMaxima and AxesParams (spec section 2) against the
// plain-loop reference in reference_axes.hpp and hand-checked rows.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/axes.hpp>

#include "reference_axes.hpp"
#include "signature_test_util.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

namespace {

using dpsym::Border;
using dpsym::StageBorder;
using dpsym_test::Grid;

cv::Mat runLib(const cv::Mat& S, int q, Border b) {
  cv::Mat N;
  dpsym::rowMaxima(S, N, q, b);
  return N;
}

// One hand-checked row: S, and the expected N under clip and under wrap.
struct HandRow {
  const char* what;
  std::vector<double> S;
  int q;
  std::vector<double> clip, wrap;
};

const HandRow kHandRows[] = {
    // runs [1,2]=2 (centre 1), [4,7]=4 (even length: centre 4+1), [9]=3 (right edge)
    {"plateaus", {0, 2, 2, 1, 4, 4, 4, 4, 0, 3}, 1, {0, 2, 0, 0, 0, 4, 0, 0, 0, 3}, {0, 2, 0, 0, 0, 4, 0, 0, 0, 3}},
    // q = 2: the 4 at column 7 is within 2 of the 3 at column 9; under wrap
    // the 3 at column 9 is within 2 of the 2 at column 1 across the seam
    {"q=2", {0, 2, 2, 1, 4, 4, 4, 4, 0, 3}, 2, {0, 2, 0, 0, 0, 4, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 4, 0, 0, 0, 0}},
    // q = 3: the 4 at column 4 is within 3 of the 2 at column 1
    {"q=3", {0, 2, 2, 1, 4, 4, 4, 4, 0, 3}, 3, {0, 0, 0, 0, 0, 4, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 4, 0, 0, 0, 0}},
    // a plateau across the seam: columns 7, 8, 9, 0, 1 = [-3, 1], centre -3 + 2 = -1 -> 9
    {"seam plateau", {5, 5, 1, 0, 2, 0, 1, 5, 5, 5}, 1, {5, 0, 0, 0, 2, 0, 0, 0, 5, 0}, {0, 0, 0, 0, 2, 0, 0, 0, 0, 5}},
    // one dip: under wrap the run 4, 5, 0, 1, 2 = [-2, 2] is centred at 0
    {"one dip", {4, 4, 4, 1, 4, 4}, 1, {0, 4, 0, 0, 4, 0}, {4, 0, 0, 0, 0, 0}},
    // the seam neighbour decides: column 9 (= 3) is not a maximum under wrap
    // because column 0 (= 6) is larger; under clip off-image counts as smaller
    {"seam neighbour", {6, 0, 0, 0, 0, 0, 0, 0, 1, 3}, 1, {6, 0, 0, 0, 0, 0, 0, 0, 0, 3}, {6, 0, 0, 0, 0, 0, 0, 0, 0, 0}},
    // a window reaching across the seam (q = 2): 7 at column 1 suppresses 5 at column 9
    {"seam window", {0, 7, 0, 0, 0, 0, 0, 0, 0, 5}, 2, {0, 7, 0, 0, 0, 0, 0, 0, 0, 5}, {0, 7, 0, 0, 0, 0, 0, 0, 0, 0}},
    // constant rows have no maximum, under either border
    {"constant", {3, 3, 3, 3, 3}, 1, {0, 0, 0, 0, 0}, {0, 0, 0, 0, 0}},
    {"zeros", {0, 0, 0, 0}, 1, {0, 0, 0, 0}, {0, 0, 0, 0}},
    // a run with a larger neighbour is no maximum
    {"shoulder", {1, 3, 3, 5}, 1, {0, 0, 0, 5}, {0, 0, 0, 5}},
    // width one and two
    {"width 1", {7}, 1, {0}, {0}},
    {"width 2", {3, 1}, 1, {3, 0}, {3, 0}},
    // q larger than the row: only the largest values survive
    {"q > W", {0, 2, 0, 3, 0}, 10, {0, 0, 0, 3, 0}, {0, 0, 0, 3, 0}},
    // two equal maxima with q wide enough to see each other both stay (>=)
    {"equal maxima", {0, 4, 0, 4, 0, 1}, 3, {0, 4, 0, 4, 0, 0}, {0, 4, 0, 4, 0, 0}},
    // odd plateau of 3: centre is the middle
    {"odd plateau", {0, 9, 9, 9, 0, 0}, 1, {0, 0, 9, 0, 0, 0}, {0, 0, 9, 0, 0, 0}},
    // a plateau of length 2 at the left edge under clip: centre 0
    {"left edge plateau", {5, 5, 3, 0}, 1, {5, 0, 0, 0}, {5, 0, 0, 0}},
};

TEST(HandChecked, ReferenceReproducesHandRows) {
  for (const HandRow& r : kHandRows) {
    SCOPED_TRACE(r.what);
    const Grid S{r.S};
    EXPECT_EQ(dpsym_test::refRowMaxima(S, r.q, false), (Grid{r.clip}));
    EXPECT_EQ(dpsym_test::refRowMaxima(S, r.q, true), (Grid{r.wrap}));
  }
}

TEST(HandChecked, LibraryReproducesHandRows) {
  for (int type : {CV_8UC1, CV_16UC1, CV_32FC1})
    for (const HandRow& r : kHandRows) {
      SCOPED_TRACE(std::string(r.what) + " type " + cv::typeToString(type));
      const cv::Mat S = dpsym_test::matOf(type, Grid{r.S});
      EXPECT_EQ(dpsym_test::compareGrid(runLib(S, r.q, Border::Clip), type, Grid{r.clip}, "clip"), 0);
      EXPECT_EQ(dpsym_test::compareGrid(runLib(S, r.q, Border::Wrap), type, Grid{r.wrap}, "wrap"), 0);
    }
}

TEST(HandChecked, NegativeFloatMaximaAreNotAxes) {
  // "S(y,x) > 0": a local maximum of -0.5 is not an axis.
  const cv::Mat S = dpsym_test::matOf(CV_32FC1, Grid{{-1, -0.5, -1, 0.25, 0}});
  EXPECT_EQ(dpsym_test::compareGrid(runLib(S, 1, Border::Clip), CV_32FC1, Grid{{0, 0, 0, 0.25, 0}}, "clip"), 0);
}

TEST(HandChecked, RowsAreIndependent) {
  const Grid S = {{0, 3, 0, 0}, {2, 2, 2, 2}, {1, 0, 0, 4}};
  const Grid clip = {{0, 3, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 4}};
  const Grid wrap = {{0, 3, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 4}};
  EXPECT_EQ(dpsym_test::compareGrid(runLib(dpsym_test::matOf(CV_16UC1, S), 1, Border::Clip), CV_16UC1, clip, "clip"), 0);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(dpsym_test::matOf(CV_16UC1, S), 1, Border::Wrap), CV_16UC1, wrap, "wrap"), 0);
}

// ------------------------------------------------------- random vs reference

class RandomRows : public ::testing::TestWithParam<int /*depth*/> {};

TEST_P(RandomRows, MatchReference) {
  const int depth = GetParam();
  cv::RNG rng(100 + depth);
  int mismatches = 0;
  for (int iter = 0; iter < 600; ++iter) {
    const int rows = rng.uniform(1, 5), cols = rng.uniform(1, 40);
    // few distinct values give plateaus; sometimes a wide range
    const int hi = rng.uniform(0, 4) == 0 ? 200 : rng.uniform(1, 5);
    const int lo = depth == CV_32F ? -hi : 0;
    const cv::Mat S = dpsym_test::randomMap(rng, rows, cols, depth, lo, hi + 1);
    const int q = rng.uniform(0, 5) == 0 ? rng.uniform(1, cols + 4) : rng.uniform(1, 4);
    for (bool wrap : {false, true}) {
      const cv::Mat before = S.clone();
      const cv::Mat N = runLib(S, q, wrap ? Border::Wrap : Border::Clip);
      const std::string ctx = std::string("q=") + std::to_string(q) + " " + dpsym_test::borderText(wrap) +
                              "\nS=\n" + dpsym_test::gridText(dpsym_test::toGrid(before));
      mismatches += dpsym_test::compareGrid(N, S.type(), dpsym_test::refRowMaxima(dpsym_test::toGrid(before), q, wrap),
                                            ctx);
      EXPECT_EQ(cv::norm(S, before, cv::NORM_INF), 0.0) << "input modified";
      if (mismatches > 5) return;
    }
  }
  EXPECT_EQ(mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(Depths, RandomRows, ::testing::Values(CV_8U, CV_16U, CV_32F));

TEST(RandomRowsExtra, LargeImageMatchesReference) {
  cv::RNG rng(7);
  const cv::Mat S = dpsym_test::randomMap(rng, 30, 250, CV_16U, 0, 12);
  for (int q : {1, 2, 7})
    for (bool wrap : {false, true}) {
      SCOPED_TRACE(std::to_string(q) + dpsym_test::borderText(wrap));
      EXPECT_EQ(dpsym_test::compareGrid(runLib(S, q, wrap ? Border::Wrap : Border::Clip), CV_16UC1,
                                        dpsym_test::refRowMaxima(dpsym_test::toGrid(S), q, wrap), ""),
                0);
    }
}

// The paths of the implementation (detail/axes_impl.hpp): plateaus of 1 to
// 4 pixels decided branch-free, longer ones walked; windows by shifted rows
// (q <= 16) or by a sliding maximum (q > 16); runs across the seam; widths
// small enough for a pattern to meet itself modulo W under wrap.
TEST(Paths, EveryPlateauLengthAtEveryOffset) {
  int mismatches = 0;
  for (int W = 1; W <= 14; ++W)
    for (int len = 1; len <= W; ++len)
      for (int at = 0; at < W; ++at)
        for (int outside : {1, 3, 5}) {  // the other pixels: smaller, equal (constant row), larger
          // columns at .. at+len-1 (mod W) are 3, the rest `outside`
          std::vector<double> row(W, outside);
          for (int i = 0; i < len; ++i) row[(at + i) % W] = 3;
          for (int q : {1, 2, 3, 17, W}) {
            if (q < 1) continue;
            for (bool wrap : {false, true}) {
              const Grid S{row};
              const cv::Mat N = runLib(dpsym_test::matOf(CV_16UC1, S), q, wrap ? Border::Wrap : Border::Clip);
              mismatches += dpsym_test::compareGrid(N, CV_16UC1, dpsym_test::refRowMaxima(S, q, wrap),
                                                    "W=" + std::to_string(W) + " len=" + std::to_string(len) +
                                                        " at=" + std::to_string(at) + " q=" + std::to_string(q) +
                                                        " " + dpsym_test::borderText(wrap));
              if (mismatches > 5) FAIL() << "too many mismatches";
            }
          }
        }
  EXPECT_EQ(mismatches, 0);
}

TEST(Paths, WideWindowsOnLongRows) {
  // q past 16 (the sliding maximum), up to and past the width; long runs
  cv::RNG rng(11);
  for (int depth : {CV_8U, CV_16U, CV_32F})
    for (int iter = 0; iter < 6; ++iter) {
      const int cols = rng.uniform(40, 400);
      cv::Mat S = dpsym_test::randomMap(rng, 3, cols, depth, depth == CV_32F ? -3 : 0, 4);
      // a few long plateaus, one of them across the seam
      S.colRange(0, 7).setTo(3);
      S.colRange(cols - 9, cols).setTo(3);
      S.colRange(cols / 2, cols / 2 + 12).setTo(2);
      for (int q : {16, 17, 25, cols / 2, cols - 1, cols, cols + 7})
        for (bool wrap : {false, true}) {
          SCOPED_TRACE("depth " + std::to_string(depth) + " cols " + std::to_string(cols) + " q=" +
                       std::to_string(q) + " " + dpsym_test::borderText(wrap));
          EXPECT_EQ(dpsym_test::compareGrid(runLib(S, q, wrap ? Border::Wrap : Border::Clip), S.type(),
                                            dpsym_test::refRowMaxima(dpsym_test::toGrid(S), q, wrap), ""),
                    0);
        }
    }
}

TEST(Paths, SymmetryLikeRowsOfAPanorama) {
  // S-like rows: a smooth random walk with steps -1..1, so most runs are
  // short plateaus, at the panorama's width
  cv::RNG rng(12);
  cv::Mat S(8, 1024, CV_16UC1);
  for (int y = 0; y < S.rows; ++y) {
    int v = rng.uniform(0, 30);
    for (int x = 0; x < S.cols; ++x) {
      v = std::max(0, v + rng.uniform(-1, 2));
      S.at<ushort>(y, x) = static_cast<ushort>(v);
    }
  }
  for (int q : {1, 2, 5})
    for (bool wrap : {false, true}) {
      SCOPED_TRACE(std::to_string(q) + dpsym_test::borderText(wrap));
      const Grid ref = dpsym_test::refRowMaxima(dpsym_test::toGrid(S), q, wrap);
      EXPECT_EQ(dpsym_test::compareGrid(runLib(S, q, wrap ? Border::Wrap : Border::Clip), CV_16UC1, ref, ""), 0);
    }
}

TEST(RandomRowsExtra, NonContinuousInputAndInPlace) {
  cv::RNG rng(8);
  const cv::Mat big = dpsym_test::randomMap(rng, 12, 40, CV_8U, 0, 4);
  const cv::Mat roi = big(cv::Rect(3, 2, 25, 7));
  ASSERT_FALSE(roi.isContinuous());
  // the parent's pixels around the ROI are off-image, under either border
  const Grid refClip = dpsym_test::refRowMaxima(dpsym_test::toGrid(roi), 2, false);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(roi, 2, Border::Clip), CV_8UC1, refClip, "roi clip"), 0);
  const Grid ref = dpsym_test::refRowMaxima(dpsym_test::toGrid(roi), 2, true);
  EXPECT_EQ(dpsym_test::compareGrid(runLib(roi, 2, Border::Wrap), CV_8UC1, ref, "roi wrap"), 0);
  cv::Mat inPlace = roi.clone();
  dpsym::rowMaxima(inPlace, inPlace, 2, Border::Wrap);
  EXPECT_EQ(dpsym_test::compareGrid(inPlace, CV_8UC1, ref, "in place"), 0);
}

TEST(RandomRowsExtra, PreallocatedOutputIsReused) {
  cv::RNG rng(9);
  const cv::Mat S = dpsym_test::randomMap(rng, 6, 30, CV_16U, 0, 5);
  cv::Mat N(S.size(), CV_16UC1, cv::Scalar(999));
  const uchar* data = N.data;
  dpsym::rowMaxima(S, N, 1, Border::Clip);
  EXPECT_EQ(N.data, data);
  EXPECT_EQ(dpsym_test::compareGrid(N, CV_16UC1, dpsym_test::refRowMaxima(dpsym_test::toGrid(S), 1, false), ""), 0);
}

// -------------------------------------------------------------- parameters

TEST(AxesParams, ResolveBorder) {
  EXPECT_EQ(dpsym::resolveBorder(StageBorder::FollowSymmetry, Border::Wrap), Border::Wrap);
  EXPECT_EQ(dpsym::resolveBorder(StageBorder::FollowSymmetry, Border::Clip), Border::Clip);
  EXPECT_EQ(dpsym::resolveBorder(StageBorder::Clip, Border::Wrap), Border::Clip);
  EXPECT_EQ(dpsym::resolveBorder(StageBorder::Wrap, Border::Clip), Border::Wrap);
}

TEST(AxesParams, ParamsOverloadFollowsTheSymmetryBorder) {
  // "seam neighbour" row: clip and wrap differ at column 9.
  const cv::Mat S = dpsym_test::matOf(CV_16UC1, Grid{{6, 0, 0, 0, 0, 0, 0, 0, 1, 3}});
  dpsym::AxesParams p;
  EXPECT_EQ(p.radius, 1);
  EXPECT_EQ(p.border, StageBorder::FollowSymmetry);
  cv::Mat N;
  dpsym::rowMaxima(S, N, p, Border::Wrap);
  EXPECT_EQ(N.at<ushort>(0, 9), 0);
  dpsym::rowMaxima(S, N, p, Border::Clip);
  EXPECT_EQ(N.at<ushort>(0, 9), 3);
  p.border = StageBorder::Clip;
  dpsym::rowMaxima(S, N, p, Border::Wrap);
  EXPECT_EQ(N.at<ushort>(0, 9), 3);
  p.border = StageBorder::Wrap;
  dpsym::rowMaxima(S, N, p, Border::Clip);
  EXPECT_EQ(N.at<ushort>(0, 9), 0);
}

TEST(AxesParams, FileStorageRoundTrip) {
  for (StageBorder b : {StageBorder::FollowSymmetry, StageBorder::Clip, StageBorder::Wrap}) {
    dpsym::AxesParams p;
    p.radius = 5;
    p.border = b;
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    out << "axes" << "{";
    p.write(out);
    out << "}";
    const std::string yaml = out.releaseAndGetString();
    SCOPED_TRACE(yaml);
    cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    dpsym::AxesParams q;
    q.radius = 77;
    q.border = b == StageBorder::Clip ? StageBorder::Wrap : StageBorder::Clip;
    q.read(in["axes"]);
    EXPECT_EQ(q.radius, 5);
    EXPECT_EQ(q.border, b);
  }
}

TEST(AxesParams, FileNamesAndAbsentKeys) {
  cv::FileStorage in("%YAML:1.0\naxes: { border: follow_symmetry }\nb: { border: wrap, radius: 3 }\n",
                     cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym::AxesParams p;
  p.radius = 4;
  p.border = StageBorder::Clip;
  p.read(in["axes"]);
  EXPECT_EQ(p.radius, 4);  // absent: kept
  EXPECT_EQ(p.border, StageBorder::FollowSymmetry);
  p.read(in["b"]);
  EXPECT_EQ(p.radius, 3);
  EXPECT_EQ(p.border, StageBorder::Wrap);
  cv::FileStorage bad("%YAML:1.0\naxes: { border: mirror }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  dpsym_test::expectCvError([&] { p.read(bad["axes"]); }, dpsym_test::kValueErr, {"border", "follow_symmetry"},
                            "unknown border name");
}

// ------------------------------------------------------------ invalid input

TEST(InvalidInput, Images) {
  using dpsym_test::expectCvError;
  auto call = [](const cv::Mat& S) {
    return [S] {
      cv::Mat N;
      dpsym::rowMaxima(S, N, 1, Border::Clip);
    };
  };
  expectCvError(call(cv::Mat()), dpsym_test::kValueErr, {"S", "empty"}, "empty");
  expectCvError(call(cv::Mat(2, 5, CV_16UC3, cv::Scalar::all(1))), dpsym_test::kFormatErr, {"S", "channel"},
                "3 channels");
  expectCvError(call(cv::Mat(2, 5, CV_64FC1, cv::Scalar(1))), dpsym_test::kFormatErr, {"S"}, "CV_64F");
  expectCvError(call(cv::Mat(2, 5, CV_32SC1, cv::Scalar(1))), dpsym_test::kFormatErr, {"S"}, "CV_32S");
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    cv::Mat S(2, 5, CV_32FC1, cv::Scalar(1));
    S.at<float>(1, 3) = bad;
    expectCvError(call(S), dpsym_test::kValueErr, {"S", "NaN"}, "non-finite pixel");
  }
}

TEST(InvalidInput, Radius) {
  const cv::Mat S(2, 5, CV_16UC1, cv::Scalar(1));
  for (int q : {0, -1}) {
    dpsym_test::expectCvError(
        [&] {
          cv::Mat N;
          dpsym::rowMaxima(S, N, q, Border::Clip);
        },
        dpsym_test::kValueErr, {"radius"}, "radius " + std::to_string(q));
    dpsym::AxesParams p;
    p.radius = q;
    dpsym_test::expectCvError([&] { p.validate(); }, dpsym_test::kValueErr, {"radius"}, "validate");
  }
}

}  // namespace
