// Unit tests of dpsym::computeSymmetry / SymmetryDetector (spec section 1)
// against the independent plain-loop reference in reference_dps.hpp and
// against hand-checked cases.
//
// Single translation unit; depends only on gtest_main, opencv4 and include/.
// Every SymmetryParams field is set explicitly (defaults may change).
//
// Random cases use dyadic weights (multiples of 0.25), thresholds (multiples of
// 0.5) and float pixels that are multiples of 1/8, so every cost is exact in
// double and the comparison does not depend on rounding.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/symmetry.hpp>

#include "reference_dps.hpp"
#include "test_util.hpp"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

using dpsym::Border;
using dpsym::MaskType;
using dpsym::Orientation;
using dpsym::SymmetryParams;

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------- helpers

SymmetryParams makeParams(double threshold, double w1, double w2, double w3, MaskType mask, int band,
                          double sector, const cv::Mat& customMask, int maxRadius, Border border,
                          Orientation orientation) {
  SymmetryParams p;
  p.threshold = threshold;
  p.w1 = w1;
  p.w2 = w2;
  p.w3 = w3;
  p.mask = mask;
  p.band = band;
  p.sector = sector;
  p.customMask = customMask;
  p.maxRadius = maxRadius;
  p.border = border;
  p.orientation = orientation;
  return p;
}

// The spec's worked example parameters: T = 5, band(2), w = 1, R = 64, clip.
SymmetryParams exampleParams() {
  return makeParams(5.0, 1.0, 1.0, 1.0, MaskType::Band, 2, 0.5, cv::Mat(), 64, Border::Clip,
                    Orientation::Vertical);
}

const char* maskName(MaskType m) {
  switch (m) {
    case MaskType::None: return "None";
    case MaskType::Band: return "Band";
    case MaskType::Sector: return "Sector";
    case MaskType::Custom: return "Custom";
  }
  return "?";
}

std::string describe(const SymmetryParams& p) {
  std::ostringstream os;
  os << "T=" << p.threshold << " w=(" << p.w1 << "," << p.w2 << "," << p.w3 << ") mask=" << maskName(p.mask)
     << " band=" << p.band << " sector=" << p.sector << " R=" << p.maxRadius
     << " border=" << (p.border == Border::Wrap ? "Wrap" : "Clip")
     << " orient=" << (p.orientation == Orientation::Horizontal ? "Horizontal" : "Vertical");
  if (p.mask == MaskType::Custom) os << " customMask=\n" << p.customMask;
  return os.str();
}

std::string pixelLine(const cv::Mat& src, int y, int x) {
  cv::Mat d;
  src.convertTo(d, CV_64F);
  std::ostringstream os;
  os << "(";
  for (int c = 0; c < d.channels(); ++c) os << (c ? "," : "") << d.ptr<double>(y)[x * d.channels() + c];
  os << ")";
  return os.str();
}

// The line of pixels that the pixel (y, x) is computed from.
std::string patternLine(const cv::Mat& src, const SymmetryParams& p, int y, int x) {
  std::ostringstream os;
  if (p.orientation == Orientation::Vertical) {
    os << "row " << y << ":";
    for (int i = 0; i < src.cols; ++i) os << " " << pixelLine(src, y, i);
  } else {
    os << "column " << x << ":";
    for (int i = 0; i < src.rows; ++i) os << " " << pixelLine(src, i, x);
  }
  return os.str();
}

struct LibOut {
  cv::Mat S, PL, PR, cost;
};

LibOut runLib(const cv::Mat& src, const SymmetryParams& p) {
  LibOut o;
  dpsym::computeSymmetry(src, o.S, p, o.PL, o.PR, o.cost);
  return o;
}

// Checks the library outputs against the reference for every pixel:
// PL, PR exactly equal, S == PL + PR, cost == (float)refCost.
// Returns the number of mismatching pixels (reports up to 3).
// `src` must hold the pixels the library saw (see compareWithRef).
int compareOutputs(const cv::Mat& src, const SymmetryParams& p, const LibOut& o) {
  cv::Mat rS, rPL, rPR, rCost;
  dpsym_test::refSymmetry(src, p, rS, rPL, rPR, rCost);
  EXPECT_EQ(o.S.type(), CV_16UC1);
  EXPECT_EQ(o.PL.type(), CV_16UC1);
  EXPECT_EQ(o.PR.type(), CV_16UC1);
  EXPECT_EQ(o.cost.type(), CV_32FC1);
  EXPECT_EQ(o.S.size(), src.size());
  EXPECT_EQ(o.PL.size(), src.size());
  EXPECT_EQ(o.PR.size(), src.size());
  EXPECT_EQ(o.cost.size(), src.size());
  if (o.S.type() != CV_16UC1 || o.PL.type() != CV_16UC1 || o.PR.type() != CV_16UC1 ||
      o.cost.type() != CV_32FC1 || o.S.size() != src.size() || o.PL.size() != src.size() ||
      o.PR.size() != src.size() || o.cost.size() != src.size())
    return src.rows * src.cols;
  int bad = 0;
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x) {
      const int pl = o.PL.at<uint16_t>(y, x), pr = o.PR.at<uint16_t>(y, x), s = o.S.at<uint16_t>(y, x);
      const float c = o.cost.at<float>(y, x);
      const int rpl = rPL.at<int>(y, x), rpr = rPR.at<int>(y, x);
      const double rc = rCost.at<double>(y, x);
      const bool ok = pl == rpl && pr == rpr && s == pl + pr && s == rS.at<int>(y, x) &&
                      c == static_cast<float>(rc);
      if (!ok) {
        if (bad < 3)
          ADD_FAILURE() << "pixel (x=" << x << ", y=" << y << "): library (PL,PR,S,cost)=(" << pl << ","
                        << pr << "," << s << "," << c << ") reference=(" << rpl << "," << rpr << ","
                        << rpl + rpr << "," << rc << ")\n  " << patternLine(src, p, y, x) << "\n  "
                        << describe(p);
        ++bad;
      }
    }
  return bad;
}

// The reference works on a copy taken before the library call, so that the
// comparison stays meaningful even if the library wrote into its input
// (that is checked separately by InputIsNotModified).
int compareWithRef(const cv::Mat& src, const SymmetryParams& p) {
  const cv::Mat before = src.clone();
  const LibOut o = runLib(src, p);
  return compareOutputs(before, p, o);
}

// Image with pixel values: integers in [lo, hi) for 8U/16U, k/8 with k in
// [lo, hi) for 32F.
cv::Mat randomImage(cv::RNG& rng, int rows, int cols, int depth, int cn, int lo, int hi) {
  cv::Mat m(rows, cols, CV_MAKETYPE(depth, cn));
  for (int y = 0; y < rows; ++y)
    for (int i = 0; i < cols * cn; ++i) {
      const int v = rng.uniform(lo, hi);
      switch (depth) {
        case CV_8U: m.ptr<uint8_t>(y)[i] = static_cast<uint8_t>(v); break;
        case CV_16U: m.ptr<uint16_t>(y)[i] = static_cast<uint16_t>(v); break;
        case CV_32F: m.ptr<float>(y)[i] = static_cast<float>(v) / 8.0f; break;
        default: break;
      }
    }
  return m;
}

// A custom mask, (R+1)^2 CV_8UC1, each cell nonzero (random 1..255) with
// probability `density`; deliberately not symmetric.
cv::Mat randomCustomMask(cv::RNG& rng, int R, double density) {
  cv::Mat m(R + 1, R + 1, CV_8UC1, cv::Scalar(0));
  for (int l = 0; l <= R; ++l)
    for (int r = 0; r <= R; ++r)
      if (rng.uniform(0.0, 1.0) < density) m.at<uint8_t>(l, r) = static_cast<uint8_t>(rng.uniform(1, 256));
  return m;
}

cv::Mat row8u(std::initializer_list<int> values) {
  cv::Mat m(1, static_cast<int>(values.size()), CV_8UC1);
  int i = 0;
  for (int v : values) m.at<uint8_t>(0, i++) = static_cast<uint8_t>(v);
  return m;
}

struct Expected {
  int pl, pr;
  double cost;
};

void expectRow(const LibOut& o, const std::vector<Expected>& e, int y = 0) {
  ASSERT_EQ(o.PL.cols, static_cast<int>(e.size()));
  for (int x = 0; x < static_cast<int>(e.size()); ++x) {
    EXPECT_EQ(o.PL.at<uint16_t>(y, x), e[x].pl) << "PL at x=" << x;
    EXPECT_EQ(o.PR.at<uint16_t>(y, x), e[x].pr) << "PR at x=" << x;
    EXPECT_EQ(o.S.at<uint16_t>(y, x), e[x].pl + e[x].pr) << "S at x=" << x;
    EXPECT_EQ(o.cost.at<float>(y, x), static_cast<float>(e[x].cost)) << "cost at x=" << x;
  }
}

void expectRefRow(const cv::Mat& rowImg, const SymmetryParams& p, const std::vector<Expected>& e) {
  cv::Mat S, PL, PR, C;
  dpsym_test::refSymmetry(rowImg, p, S, PL, PR, C);
  for (int x = 0; x < static_cast<int>(e.size()); ++x) {
    EXPECT_EQ(PL.at<int>(0, x), e[x].pl) << "reference PL at x=" << x;
    EXPECT_EQ(PR.at<int>(0, x), e[x].pr) << "reference PR at x=" << x;
    EXPECT_EQ(C.at<double>(0, x), e[x].cost) << "reference cost at x=" << x;
  }
}

// ------------------------------------------------------- (a) worked example

const std::vector<Expected> kWorkedExample = {{0, 0, 0}, {1, 0, 2}, {2, 1, 2}, {1, 3, 5}, {4, 4, 0},
                                              {5, 3, 5}, {4, 4, 8}, {4, 2, 8}, {2, 3, 6}, {3, 2, 6},
                                              {0, 2, 2}, {1, 0, 0}, {0, 0, 0}};

cv::Mat workedExampleRow() { return row8u({5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2}); }

TEST(WorkedExample, ReferenceReproducesSpec) { expectRefRow(workedExampleRow(), exampleParams(), kWorkedExample); }

TEST(WorkedExample, ComputeSymmetry) {
  const LibOut o = runLib(workedExampleRow(), exampleParams());
  ASSERT_EQ(o.S.type(), CV_16UC1);
  ASSERT_EQ(o.PL.type(), CV_16UC1);
  ASSERT_EQ(o.PR.type(), CV_16UC1);
  ASSERT_EQ(o.cost.type(), CV_32FC1);
  ASSERT_EQ(o.S.size(), cv::Size(13, 1));
  expectRow(o, kWorkedExample);
}

TEST(WorkedExample, SymmetryDetector) {
  cv::Ptr<dpsym::SymmetryDetector> det = dpsym::SymmetryDetector::create(exampleParams());
  ASSERT_FALSE(det.empty());
  LibOut o;
  det->compute(workedExampleRow(), o.S, o.PL, o.PR, o.cost);
  ASSERT_EQ(o.S.size(), cv::Size(13, 1));
  expectRow(o, kWorkedExample);
}

TEST(WorkedExample, TransposedColumnWithHorizontalOrientation) {
  SymmetryParams p = exampleParams();
  p.orientation = Orientation::Horizontal;
  const cv::Mat col = workedExampleRow().t();
  LibOut o = runLib(col, p);
  ASSERT_EQ(o.S.size(), cv::Size(1, 13));
  LibOut t;
  t.S = o.S.t();
  t.PL = o.PL.t();
  t.PR = o.PR.t();
  t.cost = o.cost.t();
  expectRow(t, kWorkedExample);
}

TEST(WorkedExample, OnlySRequested) {
  cv::Mat S;
  dpsym::computeSymmetry(workedExampleRow(), S, exampleParams());
  ASSERT_EQ(S.type(), CV_16UC1);
  ASSERT_EQ(S.size(), cv::Size(13, 1));
  for (int x = 0; x < 13; ++x) EXPECT_EQ(S.at<uint16_t>(0, x), kWorkedExample[x].pl + kWorkedExample[x].pr);
}

TEST(WorkedExample, ThreeEqualChannelsTripleTheCost) {
  // L1 over channels: three identical channels triple every transition, so
  // with T tripled the paths are those of the worked example.
  cv::Mat one = workedExampleRow(), three;
  cv::merge(std::vector<cv::Mat>{one, one, one}, three);
  SymmetryParams p = exampleParams();
  p.threshold = 15;
  std::vector<Expected> e = kWorkedExample;
  for (auto& v : e) v.cost *= 3;
  expectRow(runLib(three, p), e);
  expectRefRow(three, p, e);
}

// --------------------------------------------- (b) reference vs library

using RandomCase = std::tuple<int /*depth*/, int /*channels*/, MaskType, Border, Orientation>;

class RefVsLib : public ::testing::TestWithParam<RandomCase> {};

TEST_P(RefVsLib, RandomImages) {
  const int depth = std::get<0>(GetParam());
  const int cn = std::get<1>(GetParam());
  const MaskType mask = std::get<2>(GetParam());
  const Border border = std::get<3>(GetParam());
  const Orientation orient = std::get<4>(GetParam());
  const uint64_t seed = 0x5eed0000ull + static_cast<uint64_t>(depth) * 1000 + cn * 100 +
                        static_cast<int>(mask) * 10 + static_cast<int>(border) * 2 + static_cast<int>(orient);
  cv::RNG rng(seed);

  struct W3 {
    double w1, w2, w3;
  };
  const W3 weights[] = {{1, 1, 1}, {0.5, 0.75, 1.25}, {2, 0.25, 1}, {1.5, 1.5, 0}, {0, 0.25, 0.5}, {0, 0, 0}};
  const double thresholds[] = {0, 0.5, 2.5, 7, 20, 60};
  const int bands[] = {0, 1, 2, 3, 5};
  const double sectors[] = {0, 0.25, 0.5, 1, 1.5, 0.3};
  const double densities[] = {0.3, 0.7, 1.0};

  const int runs = 12;
  for (int run = 0; run < runs; ++run) {
    // pattern length L (along the orientation) and the number of lines
    const int len = rng.uniform(6, 41);
    const int lines = rng.uniform(1, 8);
    const int rows = orient == Orientation::Vertical ? lines : len;
    const int cols = orient == Orientation::Vertical ? len : lines;

    // value range: small ranges give long paths, wide ranges early stops
    int lo = 0, hi = 4;
    double scale = 1;  // thresholds scale with the value range
    const int rangeKind = run % 3;
    if (depth == CV_8U) {
      hi = rangeKind == 0 ? 4 : rangeKind == 1 ? 16 : 256;
      scale = rangeKind == 2 ? 16 : 1;
    } else if (depth == CV_16U) {
      hi = rangeKind == 0 ? 4 : rangeKind == 1 ? 300 : 65536;
      scale = rangeKind == 0 ? 1 : rangeKind == 1 ? 16 : 4096;
    } else {  // CV_32F: k/8
      lo = rangeKind == 0 ? 0 : rangeKind == 1 ? -40 : -4000;
      hi = rangeKind == 0 ? 24 : rangeKind == 1 ? 40 : 4000;
      scale = rangeKind == 2 ? 32 : 1;
    }
    const cv::Mat img = randomImage(rng, rows, cols, depth, cn, lo, hi);

    const int R = rng.uniform(0, 13);
    const W3 w = weights[rng.uniform(0, 6)];
    const double T = thresholds[rng.uniform(0, 6)] * scale;
    const int band = bands[rng.uniform(0, 5)];
    const double sector = sectors[rng.uniform(0, 6)];
    const cv::Mat custom = mask == MaskType::Custom ? randomCustomMask(rng, R, densities[rng.uniform(0, 3)]) : cv::Mat();
    const SymmetryParams p = makeParams(T, w.w1, w.w2, w.w3, mask, band, sector, custom, R, border, orient);
    SCOPED_TRACE("seed " + std::to_string(seed) + " run " + std::to_string(run) + ": " +
                 std::to_string(rows) + "x" + std::to_string(cols) + " " + describe(p));
    EXPECT_EQ(compareWithRef(img, p), 0);
  }
}

std::string randomCaseName(const ::testing::TestParamInfo<RandomCase>& info) {
  const int depth = std::get<0>(info.param);
  std::string s = depth == CV_8U ? "8U" : depth == CV_16U ? "16U" : "32F";
  s += "C" + std::to_string(std::get<1>(info.param));
  s += std::string("_") + maskName(std::get<2>(info.param));
  s += std::get<3>(info.param) == Border::Wrap ? "_Wrap" : "_Clip";
  s += std::get<4>(info.param) == Orientation::Horizontal ? "_Horizontal" : "_Vertical";
  return s;
}

INSTANTIATE_TEST_SUITE_P(AllCombinations, RefVsLib,
                         ::testing::Combine(::testing::Values(CV_8U, CV_16U, CV_32F), ::testing::Values(1, 3),
                                            ::testing::Values(MaskType::None, MaskType::Band, MaskType::Sector,
                                                              MaskType::Custom),
                                            ::testing::Values(Border::Clip, Border::Wrap),
                                            ::testing::Values(Orientation::Vertical, Orientation::Horizontal)),
                         randomCaseName);

TEST(RefVsLibExtra, NearlySymmetricImagesGiveLongPaths) {
  // Rows mirrored about random centres plus sparse noise: long paths, many
  // steps, all stop rules exercised.
  cv::RNG rng(20240601);
  for (int run = 0; run < 24; ++run) {
    const int W = rng.uniform(12, 49), H = rng.uniform(1, 6);
    cv::Mat img(H, W, CV_8UC1);
    for (int y = 0; y < H; ++y) {
      const int c = rng.uniform(0, W);
      std::vector<int> base(W + 1);
      for (int i = 0; i <= W; ++i) base[i] = rng.uniform(0, 12);
      for (int x = 0; x < W; ++x) {
        int v = base[std::abs(x - c) % (W + 1)];
        if (rng.uniform(0, 8) == 0) v += rng.uniform(-2, 3);
        img.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(v);
      }
    }
    const MaskType mask = static_cast<MaskType>(run % 4);
    const int R = rng.uniform(1, 13);
    // one draw per statement: the order of function arguments is unspecified
    const double T = 0.5 * rng.uniform(0, 30);
    const double w1 = 0.25 * rng.uniform(0, 9), w2 = 0.25 * rng.uniform(0, 9), w3 = 0.25 * rng.uniform(0, 9);
    const int band = rng.uniform(0, 4);
    const double sector = 0.25 * rng.uniform(0, 6);
    const cv::Mat custom = mask == MaskType::Custom ? randomCustomMask(rng, R, 0.8) : cv::Mat();
    const SymmetryParams p = makeParams(T, w1, w2, w3, mask, band, sector, custom, R,
                                        run % 2 ? Border::Wrap : Border::Clip, Orientation::Vertical);
    SCOPED_TRACE("run " + std::to_string(run) + " " + describe(p));
    EXPECT_EQ(compareWithRef(img, p), 0);
  }
}

TEST(RefVsLibExtra, LargeMaxRadiusIsBoundedByTheImage) {
  cv::RNG rng(77);
  const cv::Mat img = randomImage(rng, 3, 30, CV_8U, 1, 0, 3);
  for (Border b : {Border::Clip, Border::Wrap}) {
    const SymmetryParams p =
        makeParams(6, 1, 1, 1, MaskType::None, 2, 0.5, cv::Mat(), 1000, b, Orientation::Vertical);
    SCOPED_TRACE(describe(p));
    EXPECT_EQ(compareWithRef(img, p), 0);
  }
}

// The kernel writes straight into the caller's outputs unless one shares
// memory with src: src passed as an output (16-bit, so PL or S fits it
// without reallocation) must give what separate outputs give; outputs that
// already hold other data, or views into a larger matrix, are overwritten.
TEST(RefVsLibExtra, OutputsSharingMemoryWithSrc) {
  cv::RNG rng(79);
  const cv::Mat img = randomImage(rng, 9, 40, CV_16U, 1, 0, 6);
  for (Border b : {Border::Clip, Border::Wrap}) {
    const SymmetryParams p =
        makeParams(4, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 12, b, Orientation::Vertical);
    SCOPED_TRACE(describe(p));
    cv::Mat S, PL, PR, cost;
    dpsym::computeSymmetry(img, S, p, PL, PR, cost);
    ASSERT_EQ(compareWithRef(img, p), 0);
    {
      cv::Mat a = img.clone();  // PL is src
      cv::Mat S2, PR2, cost2;
      dpsym::computeSymmetry(a, S2, p, a, PR2, cost2);
      EXPECT_EQ(cv::norm(a, PL, cv::NORM_INF), 0);
      EXPECT_EQ(cv::norm(S2, S, cv::NORM_INF), 0);
      EXPECT_EQ(cv::norm(cost2, cost, cv::NORM_INF), 0);
    }
    {
      cv::Mat a = img.clone();  // S is src, PR a view of it
      cv::Mat PL2, cost2, PR2 = a(cv::Rect(0, 0, a.cols, a.rows));
      dpsym::computeSymmetry(a, a, p, PL2, PR2, cost2);
      EXPECT_EQ(cv::norm(PL2, PL, cv::NORM_INF), 0);
      EXPECT_EQ(cv::norm(a, S, cv::NORM_INF), 0);  // S written last
    }
    {
      cv::Mat big(img.rows + 2, img.cols + 3, CV_16UC1, cv::Scalar(7777));  // PL a view into a larger matrix
      cv::Mat view = big(cv::Rect(1, 1, img.cols, img.rows));
      cv::Mat S2(img.size(), CV_16UC1, cv::Scalar(9)), PR2, cost2;
      dpsym::computeSymmetry(img, S2, p, view, PR2, cost2);
      EXPECT_EQ(view.ptr<uint16_t>(0), big.ptr<uint16_t>(1) + 1);  // written in place, not reallocated
      EXPECT_EQ(cv::norm(view, PL, cv::NORM_INF), 0);
      EXPECT_EQ(cv::norm(S2, S, cv::NORM_INF), 0);
      EXPECT_EQ(big.at<uint16_t>(0, 0), 7777);
      EXPECT_EQ(big.at<uint16_t>(img.rows + 1, img.cols + 2), 7777);
    }
  }
}

TEST(RefVsLibExtra, InfiniteThresholdIsAccepted) {
  // T >= 0 includes +inf: never stops, the result is the cheapest cell of B_n.
  cv::RNG rng(78);
  const cv::Mat img = randomImage(rng, 4, 25, CV_16U, 3, 0, 50);
  const SymmetryParams p =
      makeParams(kInf, 1, 0.5, 0.75, MaskType::Sector, 2, 0.5, cv::Mat(), 8, Border::Wrap, Orientation::Vertical);
  EXPECT_EQ(compareWithRef(img, p), 0);
}

TEST(RefVsLibExtra, HighDynamicRangeFloatIsAccumulatedInDouble) {
  // Every pixel is exact in float (k * 2^12 up to 2^24, or m / 8), but their
  // differences (e.g. 2^24 - 1/8) and sums need up to ~30 bits: exact in
  // double, not in float. Catches transitions or costs kept in float.
  cv::RNG rng(82);
  for (int run = 0; run < 16; ++run) {
    const int cn = run % 2 ? 3 : 1;
    const int W = rng.uniform(8, 33), H = rng.uniform(1, 5);
    cv::Mat img(H, W, CV_MAKETYPE(CV_32F, cn));
    for (int y = 0; y < H; ++y)
      for (int i = 0; i < W * cn; ++i)
        img.ptr<float>(y)[i] = rng.uniform(0, 2) ? static_cast<float>(rng.uniform(0, 4097) * 4096.0)
                                                 : static_cast<float>(rng.uniform(-64, 64) / 8.0);
    const double thresholds[] = {0, 4096.5, 16777216.5, 1e9, kInf};
    const MaskType mask = static_cast<MaskType>(rng.uniform(0, 3));
    const double T = thresholds[rng.uniform(0, 5)];  // one draw per statement, in this order
    const double w1 = 0.25 * rng.uniform(0, 9), w2 = 0.25 * rng.uniform(0, 9), w3 = 0.25 * rng.uniform(0, 9);
    const int band = rng.uniform(0, 4);
    const double sector = 0.25 * rng.uniform(0, 6);
    const int R = rng.uniform(1, 9);
    const SymmetryParams p = makeParams(T, w1, w2, w3, mask, band, sector, cv::Mat(), R,
                                        run % 4 < 2 ? Border::Wrap : Border::Clip,
                                        run % 8 < 4 ? Orientation::Vertical : Orientation::Horizontal);
    SCOPED_TRACE("run " + std::to_string(run) + " " + describe(p));
    EXPECT_EQ(compareWithRef(img, p), 0);
  }
}

TEST(RefVsLibExtra, NonContinuousInputRoi) {
  cv::RNG rng(79);
  const cv::Mat big = randomImage(rng, 12, 40, CV_8U, 3, 0, 6);
  const cv::Mat roi = big(cv::Rect(3, 2, 25, 7));
  ASSERT_FALSE(roi.isContinuous());
  for (Orientation o : {Orientation::Vertical, Orientation::Horizontal}) {
    const SymmetryParams p = makeParams(4.5, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 6, Border::Wrap, o);
    SCOPED_TRACE(describe(p));
    const LibOut a = runLib(roi, p);
    EXPECT_EQ(compareOutputs(roi, p, a), 0);
    const LibOut b = runLib(roi.clone(), p);
    EXPECT_EQ(cv::norm(a.S, b.S, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(a.cost, b.cost, cv::NORM_INF), 0.0);
  }
}

TEST(RefVsLibExtra, DetectorMatchesFunction) {
  cv::RNG rng(80);
  const cv::Mat img = randomImage(rng, 6, 30, CV_32F, 1, -20, 20);
  const SymmetryParams p =
      makeParams(3.5, 0.75, 1.25, 1, MaskType::Sector, 2, 0.25, cv::Mat(), 10, Border::Clip, Orientation::Vertical);
  cv::Ptr<dpsym::SymmetryDetector> det = dpsym::SymmetryDetector::create(p);
  LibOut d;
  det->compute(img, d.S, d.PL, d.PR, d.cost);
  EXPECT_EQ(compareOutputs(img, p, d), 0);
}

TEST(RefVsLibExtra, InputIsNotModified) {
  // src is an InputArray: its pixels must be left alone, whatever the shape
  // (square images are the interesting case for the Horizontal orientation).
  cv::RNG rng(81);
  const cv::Size sizes[] = {{1, 1}, {6, 6}, {9, 9}, {7, 5}, {5, 7}};
  for (const cv::Size& sz : sizes)
    for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_32FC3})
      for (Orientation o : {Orientation::Vertical, Orientation::Horizontal})
        for (int viaDetector = 0; viaDetector < 2; ++viaDetector) {
          const cv::Mat img = randomImage(rng, sz.height, sz.width, CV_MAT_DEPTH(type), CV_MAT_CN(type), 0, 9);
          const cv::Mat before = img.clone();
          const SymmetryParams p =
              makeParams(4, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 4, Border::Clip, o);
          cv::Mat S, PL, PR, C;
          if (viaDetector)
            dpsym::SymmetryDetector::create(p)->compute(img, S, PL, PR, C);
          else
            dpsym::computeSymmetry(img, S, p, PL, PR, C);
          EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0)
              << "input modified: " << sz << " type " << cv::typeToString(type) << " "
              << (o == Orientation::Horizontal ? "Horizontal" : "Vertical") << (viaDetector ? " (detector)" : "")
              << "\nbefore:\n" << before << "\nafter:\n" << img;
        }
}

// ------------------------------------------------ (c) hand-checked edge cases

TEST(EdgeCases, HandCheckedThresholdZero) {
  // T = 0: the first step whose best cost is > 0 is returned.
  //  x=0: n=0 -> (0,0) 0.   x=1: n=1, (1,1)=2,(1,0)=1,(0,1)=1 -> (1,0) 1 > 0.
  //  x=2: (1,1)=0, then (2,2)=0 at n=2 -> (2,2) 0.   x=3: (1,1)=2,(1,0)=1 -> (1,0) 1.
  //  x=4: n=1: (1,1)=5,(1,0)=1,(0,1)=6 -> (1,0) 1.  x=5: n=0.
  SymmetryParams p = exampleParams();
  p.threshold = 0;
  const cv::Mat img = row8u({1, 2, 3, 2, 1, 7});
  const std::vector<Expected> e = {{0, 0, 0}, {1, 0, 1}, {2, 2, 0}, {1, 0, 1}, {1, 0, 1}, {0, 0, 0}};
  expectRow(runLib(img, p), e);
  expectRefRow(img, p, e);
}

TEST(EdgeCases, HandCheckedStrictStop) {
  // I = 9 1 0 2 9, x = 2, n = 2, w = 1, band(2).
  // Step 1: C(1,1)=|1-2|=1, C(1,0)=|1-0|=1, C(0,1)=|0-2|=2: best (1,1) cost 1 (tie -> (1,1)).
  // Step 2: C(2,0)=10, C(0,2)=11, C(2,1)=8, C(1,2)=9, C(2,2)=C(1,1)+|9-9|=1.
  // T = 1: 1 is not > 1, continue -> (2,2) 1.  T = 0.5: stop at step 1 -> (1,1) 1.
  const cv::Mat img = row8u({9, 1, 0, 2, 9});
  SymmetryParams p = exampleParams();
  p.threshold = 1;
  // x=1: n=1, L1=9, R1=0: (1,1)=9, (1,0)=|9-1|=8, (0,1)=|1-0|=1 -> (0,1) 1.
  // x=3: n=1, L1=0, R1=9: (1,1)=9, (1,0)=|0-2|=2, (0,1)=|2-9|=7 -> (1,0) 2.
  std::vector<Expected> e = {{0, 0, 0}, {0, 1, 1}, {2, 2, 1}, {1, 0, 2}, {0, 0, 0}};
  expectRow(runLib(img, p), e);
  expectRefRow(img, p, e);
  p.threshold = 0.5;
  e[2] = {1, 1, 1};
  expectRow(runLib(img, p), e);
  expectRefRow(img, p, e);
}

TEST(EdgeCases, HandCheckedTieOrder) {
  // I = 0 1 2, x = 1: (1,1)=2, (1,0)=1, (0,1)=1 -> tie, (1,0) first.
  SymmetryParams p = exampleParams();
  expectRow(runLib(row8u({0, 1, 2}), p), {{0, 0, 0}, {1, 0, 1}, {0, 0, 0}});
  // mirrored: I = 2 1 0 with w3 = 0.5: (1,1)=0.5*2=1, (1,0)=1, (0,1)=1 -> (1,1) first.
  p.w3 = 0.5;
  expectRow(runLib(row8u({2, 1, 0}), p), {{0, 0, 0}, {1, 1, 1}, {0, 0, 0}});
  expectRefRow(row8u({2, 1, 0}), p, {{0, 0, 0}, {1, 1, 1}, {0, 0, 0}});
}

TEST(EdgeCases, HandCheckedSectorBoundaryIsInclusive) {
  // I = 0 0 3 0 5, x = 2, n = 2, sector(0.5): valid (0,0),(1,1),(2,1),(1,2),(2,2).
  // C(1,1)=0, C(2,1)=0+|0-0|=0, C(1,2)=0+|0-5|=5, C(2,2)=0+|0-5|=5 -> (2,1) 0.
  // sector(0.25): (2,1) invalid (1 > 0.5) -> (2,2) 5.
  const cv::Mat img = row8u({0, 0, 3, 0, 5});
  SymmetryParams p = makeParams(10, 1, 1, 1, MaskType::Sector, 2, 0.5, cv::Mat(), 64, Border::Clip,
                                Orientation::Vertical);
  // x=1: n=1, only (1,1) valid: |0-3|=3 -> (1,1) 3.  x=3: L1=3, R1=5: (1,1) 2.
  std::vector<Expected> e = {{0, 0, 0}, {1, 1, 3}, {2, 1, 0}, {1, 1, 2}, {0, 0, 0}};
  expectRow(runLib(img, p), e);
  expectRefRow(img, p, e);
  p.sector = 0.25;
  e[2] = {2, 2, 5};
  expectRow(runLib(img, p), e);
  expectRefRow(img, p, e);
}

TEST(EdgeCases, HandCheckedCustomMaskIsRowLColumnR) {
  // M[l][r]: row l, column r. Only (0,0) and (1,0) valid (M(1,0) = 1).
  // I = 0 5 9, x = 1: (1,0): |L1 - R0| = |0 - 5| = 5 -> (1,0) 5.
  // (Read transposed, (0,1) would give |5-9| = 4.)
  cv::Mat M(3, 3, CV_8UC1, cv::Scalar(0));
  M.at<uint8_t>(1, 0) = 1;
  const SymmetryParams p = makeParams(10, 1, 1, 1, MaskType::Custom, 2, 0.5, M, 2, Border::Clip,
                                      Orientation::Vertical);
  const std::vector<Expected> e = {{0, 0, 0}, {1, 0, 5}, {0, 0, 0}};
  expectRow(runLib(row8u({0, 5, 9}), p), e);
  expectRefRow(row8u({0, 5, 9}), p, e);
}

TEST(EdgeCases, WidthOne) {
  cv::RNG rng(1);
  const cv::Mat img = randomImage(rng, 7, 1, CV_8U, 3, 0, 256);
  for (Border b : {Border::Clip, Border::Wrap}) {
    // Vertical: every row has W = 1, n = 0 -> (0,0) with cost 0.
    SymmetryParams p = makeParams(5, 1, 1, 1, MaskType::None, 2, 0.5, cv::Mat(), 5, b, Orientation::Vertical);
    const LibOut o = runLib(img, p);
    EXPECT_EQ(cv::countNonZero(o.S), 0);
    EXPECT_EQ(cv::countNonZero(o.PL), 0);
    EXPECT_EQ(cv::countNonZero(o.PR), 0);
    EXPECT_EQ(cv::countNonZero(o.cost), 0);
    EXPECT_EQ(compareOutputs(img, p, o), 0);
    // Horizontal: a single column of length 7.
    p.orientation = Orientation::Horizontal;
    EXPECT_EQ(compareWithRef(img, p), 0);
  }
}

TEST(EdgeCases, WidthTwo) {
  cv::RNG rng(2);
  const cv::Mat img = randomImage(rng, 5, 2, CV_16U, 1, 0, 1000);
  // clip: n = min(R, x, 1-x) = 0 everywhere.
  SymmetryParams p = makeParams(5, 1, 1, 1, MaskType::Band, 0, 0.5, cv::Mat(), 5, Border::Clip, Orientation::Vertical);
  LibOut o = runLib(img, p);
  EXPECT_EQ(cv::countNonZero(o.S), 0);
  EXPECT_EQ(cv::countNonZero(o.cost), 0);
  EXPECT_EQ(compareOutputs(img, p, o), 0);
  p.orientation = Orientation::Horizontal;
  EXPECT_EQ(compareWithRef(img, p), 0);
}

TEST(EdgeCases, HeightOne) {
  cv::RNG rng(3);
  const cv::Mat img = randomImage(rng, 1, 33, CV_32F, 3, -30, 30);
  // Horizontal: every column has length 1 -> zeros.
  SymmetryParams p = makeParams(2.5, 1, 0.5, 1, MaskType::None, 2, 0.5, cv::Mat(), 8, Border::Wrap,
                                Orientation::Horizontal);
  const LibOut o = runLib(img, p);
  EXPECT_EQ(cv::countNonZero(o.S), 0);
  EXPECT_EQ(cv::countNonZero(o.cost), 0);
  EXPECT_EQ(compareOutputs(img, p, o), 0);
  p.orientation = Orientation::Vertical;
  EXPECT_EQ(compareWithRef(img, p), 0);
  p.border = Border::Clip;
  EXPECT_EQ(compareWithRef(img, p), 0);
}

TEST(EdgeCases, MaxRadiusZero) {
  cv::RNG rng(4);
  const cv::Mat img = randomImage(rng, 6, 20, CV_8U, 1, 0, 256);
  for (MaskType m : {MaskType::None, MaskType::Band, MaskType::Sector, MaskType::Custom})
    for (Border b : {Border::Clip, Border::Wrap})
      for (Orientation o : {Orientation::Vertical, Orientation::Horizontal}) {
        const cv::Mat custom = m == MaskType::Custom ? cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)) : cv::Mat();
        const SymmetryParams p = makeParams(100, 1, 1, 1, m, 2, 0.5, custom, 0, b, o);
        SCOPED_TRACE(describe(p));
        const LibOut out = runLib(img, p);
        EXPECT_EQ(cv::countNonZero(out.S), 0);
        EXPECT_EQ(cv::countNonZero(out.PL), 0);
        EXPECT_EQ(cv::countNonZero(out.PR), 0);
        EXPECT_EQ(cv::countNonZero(out.cost), 0);
      }
}

TEST(EdgeCases, ThresholdZeroRandom) {
  cv::RNG rng(5);
  for (int depth : {CV_8U, CV_16U, CV_32F}) {
    const cv::Mat img = randomImage(rng, 5, 30, depth, 1, 0, 3);
    for (Border b : {Border::Clip, Border::Wrap}) {
      const SymmetryParams p =
          makeParams(0, 1, 1, 1, MaskType::Band, 1, 0.5, cv::Mat(), 9, b, Orientation::Vertical);
      SCOPED_TRACE(describe(p));
      EXPECT_EQ(compareWithRef(img, p), 0);
    }
  }
}

TEST(EdgeCases, WrapTinyWidths) {
  // W = 1: n = 0 -> (0,0) 0.
  SymmetryParams p = makeParams(5, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 64, Border::Wrap,
                                Orientation::Vertical);
  expectRow(runLib(row8u({42}), p), {{0, 0, 0}});
  // W = 2: n = 1, L_1 = R_1 = the other pixel: (1,1) costs 0 -> (1,1) 0.
  expectRow(runLib(row8u({3, 200}), p), {{1, 1, 0}, {1, 1, 0}});
  // W = 3, I = 0 1 5, n = 1:
  //  x=0: L1=I[2]=5, R1=I[1]=1: (1,1)=4, (1,0)=5, (0,1)=1 -> (0,1) 1.
  //  x=1: L1=0, R1=5: (1,1)=5, (1,0)=1, (0,1)=4 -> (1,0) 1.
  //  x=2: L1=I[1]=1, R1=I[0]=0: (1,1)=1, (1,0)=4, (0,1)=5 -> (1,1) 1.
  const std::vector<Expected> e3 = {{0, 1, 1}, {1, 0, 1}, {1, 1, 1}};
  expectRow(runLib(row8u({0, 1, 5}), p), e3);
  expectRefRow(row8u({0, 1, 5}), p, e3);
  // Same on columns.
  p.orientation = Orientation::Horizontal;
  LibOut o = runLib(row8u({0, 1, 5}).t(), p);
  LibOut t{o.S.t(), o.PL.t(), o.PR.t(), o.cost.t()};
  expectRow(t, e3);
  // Random tiny widths, all masks, against the reference.
  cv::RNG rng(6);
  for (int W = 1; W <= 4; ++W)
    for (MaskType m : {MaskType::None, MaskType::Band, MaskType::Sector, MaskType::Custom}) {
      const cv::Mat img = randomImage(rng, 4, W, CV_8U, 3, 0, 8);
      const int R = 3;
      const SymmetryParams q = makeParams(6, 1, 0.75, 1, m, 1, 0.5,
                                          m == MaskType::Custom ? randomCustomMask(rng, R, 0.6) : cv::Mat(), R,
                                          Border::Wrap, Orientation::Vertical);
      SCOPED_TRACE("W=" + std::to_string(W) + " " + describe(q));
      EXPECT_EQ(compareWithRef(img, q), 0);
    }
}

TEST(EdgeCases, CustomMaskAllZerosOnlyOrigin) {
  cv::RNG rng(7);
  const cv::Mat img = randomImage(rng, 5, 24, CV_8U, 3, 0, 256);
  const int R = 6;
  for (Border b : {Border::Clip, Border::Wrap}) {
    const SymmetryParams p = makeParams(1000, 1, 1, 1, MaskType::Custom, 2, 0.5,
                                        cv::Mat(R + 1, R + 1, CV_8UC1, cv::Scalar(0)), R, b, Orientation::Vertical);
    const LibOut o = runLib(img, p);
    EXPECT_EQ(cv::countNonZero(o.S), 0);
    EXPECT_EQ(cv::countNonZero(o.PL), 0);
    EXPECT_EQ(cv::countNonZero(o.PR), 0);
    EXPECT_EQ(cv::countNonZero(o.cost), 0);
    EXPECT_EQ(compareOutputs(img, p, o), 0);
  }
}

TEST(EdgeCases, SymmetricConstantImage) {
  // All transitions 0: nothing exceeds T, every step's best is (k,k) by the
  // tie order -> PL = PR = n, cost 0.
  const int H = 4, W = 21, R = 7;
  for (int type : {CV_8UC1, CV_16UC3, CV_32FC1}) {
    const cv::Mat img(H, W, type, cv::Scalar::all(7));
    for (MaskType m : {MaskType::None, MaskType::Band, MaskType::Sector, MaskType::Custom})
      for (Border b : {Border::Clip, Border::Wrap}) {
        const cv::Mat custom = m == MaskType::Custom ? cv::Mat::eye(R + 1, R + 1, CV_8UC1) : cv::Mat();
        const SymmetryParams p = makeParams(0, 1, 1, 1, m, 0, 0, custom, R, b, Orientation::Vertical);
        SCOPED_TRACE(describe(p));
        const LibOut o = runLib(img, p);
        for (int y = 0; y < H; ++y)
          for (int x = 0; x < W; ++x) {
            const int n = b == Border::Wrap ? std::min(R, W / 2) : std::min({R, x, W - 1 - x});
            EXPECT_EQ(o.PL.at<uint16_t>(y, x), n) << "x=" << x;
            EXPECT_EQ(o.PR.at<uint16_t>(y, x), n) << "x=" << x;
            EXPECT_EQ(o.S.at<uint16_t>(y, x), 2 * n) << "x=" << x;
            EXPECT_EQ(o.cost.at<float>(y, x), 0.0f) << "x=" << x;
          }
        EXPECT_EQ(compareOutputs(img, p, o), 0);
      }
  }
}

TEST(EdgeCases, CustomMaskIgnoredUnlessCustom) {
  // "used when mask == Custom": a malformed customMask is irrelevant otherwise.
  SymmetryParams p = exampleParams();
  p.customMask = cv::Mat(2, 5, CV_32FC2, cv::Scalar::all(0));
  expectRow(runLib(workedExampleRow(), p), kWorkedExample);
}

// ------------------------------------------------------ (d) invalid input

// The message must name the argument: any one of its accepted spellings.
template <typename F>
void expectCvError(F&& f, std::initializer_list<int> codes, std::initializer_list<const char*> names,
                   const std::string& what) {
  dpsym_test::expectCvError(std::forward<F>(f), codes, names, what, /*anyWord=*/true);
}

const std::initializer_list<int> kValueErr = {cv::Error::StsBadArg, cv::Error::StsOutOfRange};
const std::initializer_list<int> kFormatErr = {cv::Error::StsUnsupportedFormat};
const std::initializer_list<int> kSizeErr = {cv::Error::StsBadSize};

void expectParamError(const SymmetryParams& p, std::initializer_list<int> codes,
                      std::initializer_list<const char*> names, const std::string& what) {
  const cv::Mat img = workedExampleRow();
  expectCvError(
      [&] {
        cv::Mat S;
        dpsym::computeSymmetry(img, S, p);
      },
      codes, names, what + " (computeSymmetry)");
  expectCvError(
      [&] {
        cv::Ptr<dpsym::SymmetryDetector> d = dpsym::SymmetryDetector::create(p);
        cv::Mat S;
        d->compute(img, S);
      },
      codes, names, what + " (create + compute)");
  expectCvError(
      [&] {
        cv::Ptr<dpsym::SymmetryDetector> d = dpsym::SymmetryDetector::create(exampleParams());
        d->setParams(p);
        cv::Mat S;
        d->compute(img, S);
      },
      codes, names, what + " (setParams + compute)");
}

void expectImageError(const cv::Mat& img, std::initializer_list<int> codes, const std::string& what) {
  const SymmetryParams p = exampleParams();
  expectCvError(
      [&] {
        cv::Mat S;
        dpsym::computeSymmetry(img, S, p);
      },
      codes, {"src", "image"}, what + " (computeSymmetry)");
  expectCvError(
      [&] {
        cv::Mat S;
        dpsym::SymmetryDetector::create(p)->compute(img, S);
      },
      codes, {"src", "image"}, what + " (detector)");
}

TEST(InvalidInput, Images) {
  expectImageError(cv::Mat(), {cv::Error::StsBadArg, cv::Error::StsOutOfRange, cv::Error::StsBadSize}, "empty");
  expectImageError(cv::Mat(2, 9, CV_64FC1, cv::Scalar(1)), kFormatErr, "CV_64F");
  expectImageError(cv::Mat(2, 9, CV_8SC1, cv::Scalar(1)), kFormatErr, "CV_8S");
  expectImageError(cv::Mat(2, 9, CV_8UC2, cv::Scalar::all(1)), kFormatErr, "2 channels");
  expectImageError(cv::Mat(2, 9, CV_8UC4, cv::Scalar::all(1)), kFormatErr, "4 channels");
  expectImageError(cv::Mat(2, 9, CV_32FC2, cv::Scalar::all(1)), kFormatErr, "CV_32F 2 channels");
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    cv::Mat img(3, 9, CV_32FC1, cv::Scalar(0.5));
    img.at<float>(1, 4) = bad;
    expectImageError(img, kValueErr, "CV_32FC1 pixel " + std::to_string(bad));
    cv::Mat img3(3, 9, CV_32FC3, cv::Scalar::all(0.5));
    img3.at<cv::Vec3f>(2, 8)[2] = bad;
    expectImageError(img3, kValueErr, "CV_32FC3 pixel " + std::to_string(bad));
  }
}

TEST(InvalidInput, Threshold) {
  SymmetryParams p = exampleParams();
  p.threshold = -0.5;
  expectParamError(p, kValueErr, {"threshold"}, "threshold -0.5");
  p.threshold = kNaN;
  expectParamError(p, kValueErr, {"threshold"}, "threshold NaN");
  p.threshold = -kInf;
  expectParamError(p, kValueErr, {"threshold"}, "threshold -inf");
}

TEST(InvalidInput, Weights) {
  for (int which = 1; which <= 3; ++which)
    for (double bad : {-0.25, kNaN, kInf, -kInf}) {
      SymmetryParams p = exampleParams();
      (which == 1 ? p.w1 : which == 2 ? p.w2 : p.w3) = bad;
      const std::string name = "w" + std::to_string(which);
      expectParamError(p, kValueErr, {name.c_str()}, name + " = " + std::to_string(bad));
    }
}

TEST(InvalidInput, BandSectorRadius) {
  SymmetryParams p = exampleParams();
  p.mask = MaskType::Band;
  p.band = -1;
  expectParamError(p, kValueErr, {"band"}, "band -1");

  for (double bad : {-0.25, kNaN}) {
    p = exampleParams();
    p.mask = MaskType::Sector;
    p.sector = bad;
    expectParamError(p, kValueErr, {"sector"}, "sector " + std::to_string(bad));
  }

  p = exampleParams();
  p.maxRadius = -1;
  expectParamError(p, kValueErr, {"max_radius", "maxRadius"}, "maxRadius -1");
}

TEST(InvalidInput, CustomMask) {
  const int R = 4;
  auto withMask = [&](const cv::Mat& m) {
    return makeParams(5, 1, 1, 1, MaskType::Custom, 2, 0.5, m, R, Border::Clip, Orientation::Vertical);
  };
  const std::initializer_list<const char*> names = {"custom_mask", "customMask"};
  expectParamError(withMask(cv::Mat(R, R, CV_8UC1, cv::Scalar(1))), kSizeErr, names, "mask RxR");
  expectParamError(withMask(cv::Mat(R + 1, R + 2, CV_8UC1, cv::Scalar(1))), kSizeErr, names, "mask (R+1)x(R+2)");
  expectParamError(withMask(cv::Mat(R + 2, R + 1, CV_8UC1, cv::Scalar(1))), kSizeErr, names, "mask (R+2)x(R+1)");
  expectParamError(withMask(cv::Mat(R + 1, R + 1, CV_32FC1, cv::Scalar(1))), kFormatErr, names, "mask CV_32F");
  expectParamError(withMask(cv::Mat(R + 1, R + 1, CV_8UC2, cv::Scalar::all(1))), kFormatErr, names,
                   "mask 2 channels");
  // An absent mask while mask == Custom: a size (or argument) error.
  expectParamError(withMask(cv::Mat()), {cv::Error::StsBadSize, cv::Error::StsBadArg}, names, "mask empty");
}

// -------------------------------------------------- (e) FileStorage round trip

std::string writeParamsYaml(const SymmetryParams& p) { return dpsym_test::yamlNode("params", p); }

SymmetryParams readParamsYaml(const std::string& yaml) {
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  // start from values that differ from every written one
  SymmetryParams q = makeParams(99.5, 9, 9, 9, MaskType::None, 77, 7.5, cv::Mat(), 33, Border::Clip,
                                Orientation::Vertical);
  q.read(fs["params"]);
  return q;
}

void expectSameParams(const SymmetryParams& a, const SymmetryParams& b) {
  EXPECT_EQ(a.threshold, b.threshold);
  EXPECT_EQ(a.w1, b.w1);
  EXPECT_EQ(a.w2, b.w2);
  EXPECT_EQ(a.w3, b.w3);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.band, b.band);
  EXPECT_EQ(a.sector, b.sector);
  EXPECT_EQ(a.maxRadius, b.maxRadius);
  EXPECT_EQ(a.border, b.border);
  EXPECT_EQ(a.orientation, b.orientation);
  EXPECT_EQ(a.customMask.empty(), b.customMask.empty());
  if (!a.customMask.empty() && !b.customMask.empty()) {
    EXPECT_EQ(a.customMask.type(), b.customMask.type());
    EXPECT_EQ(a.customMask.size(), b.customMask.size());
    if (a.customMask.type() == b.customMask.type() && a.customMask.size() == b.customMask.size()) {
      EXPECT_EQ(cv::norm(a.customMask, b.customMask, cv::NORM_INF), 0.0);
    }
  }
}

TEST(FileStorage, RoundTripAllEnumValues) {
  const MaskType masks[] = {MaskType::None, MaskType::Band, MaskType::Sector};
  int i = 0;
  for (MaskType m : masks)
    for (Border b : {Border::Clip, Border::Wrap})
      for (Orientation o : {Orientation::Vertical, Orientation::Horizontal}) {
        const SymmetryParams p =
            makeParams(2.5 + i, 0.25, 1.75, 0.5 + i, m, 3 + i, 0.375, cv::Mat(), 11 + i, b, o);
        ++i;
        const std::string yaml = writeParamsYaml(p);
        SCOPED_TRACE(yaml);
        expectSameParams(p, readParamsYaml(yaml));
      }
}

TEST(FileStorage, RoundTripIsExactForNonDyadicValues) {
  const SymmetryParams p = makeParams(0.1, 1.0 / 3, 2.0 / 7, 1e-3, MaskType::Sector, 0, 1.0 / 3, cv::Mat(), 0,
                                      Border::Clip, Orientation::Vertical);
  const std::string yaml = writeParamsYaml(p);
  SCOPED_TRACE(yaml);
  expectSameParams(p, readParamsYaml(yaml));
}

TEST(FileStorage, RoundTripCustomMask) {
  cv::RNG rng(9);
  const int R = 5;
  const SymmetryParams p = makeParams(12.5, 1.25, 0.75, 2, MaskType::Custom, 1, 0.625, randomCustomMask(rng, R, 0.5),
                                      R, Border::Wrap, Orientation::Horizontal);
  const std::string yaml = writeParamsYaml(p);
  SCOPED_TRACE(yaml);
  const SymmetryParams q = readParamsYaml(yaml);
  expectSameParams(p, q);
  // and the read parameters compute the same as the originals
  const cv::Mat img = randomImage(rng, 20, 4, CV_8U, 1, 0, 5);
  const LibOut a = runLib(img, p), b = runLib(img, q);
  EXPECT_EQ(cv::norm(a.S, b.S, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.cost, b.cost, cv::NORM_INF), 0.0);
  EXPECT_EQ(compareOutputs(img, q, b), 0);
}

TEST(FileStorage, UnknownMaskNameThrows) {
  const SymmetryParams p = exampleParams();
  std::string yaml = writeParamsYaml(p);
  // replace the written mask name (whatever its spelling) with an unknown one
  const std::string key = "mask:";
  const size_t at = yaml.find(key);
  ASSERT_NE(at, std::string::npos) << yaml;
  const size_t eol = yaml.find('\n', at);
  ASSERT_NE(eol, std::string::npos);
  yaml.replace(at, eol - at, "mask: no_such_mask");
  SCOPED_TRACE(yaml);
  cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  SymmetryParams q = exampleParams();
  EXPECT_THROW(q.read(fs["params"]), cv::Exception);
  try {
    q.read(fs["params"]);
  } catch (const cv::Exception& e) {
    EXPECT_NE(e.err.find("mask"), std::string::npos) << e.err;
  }
}

TEST(FileStorage, DetectorWriteRead) {
  cv::RNG rng(10);
  const int R = 3;
  const SymmetryParams p = makeParams(3.5, 0.5, 1, 1.5, MaskType::Custom, 1, 0.25, randomCustomMask(rng, R, 0.7), R,
                                      Border::Wrap, Orientation::Vertical);
  cv::Ptr<dpsym::SymmetryDetector> det = dpsym::SymmetryDetector::create(p);
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  out << "detector" << "{";
  det->write(out);
  out << "}";
  const std::string yaml = out.releaseAndGetString();
  SCOPED_TRACE(yaml);
  cv::FileStorage in(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  cv::Ptr<dpsym::SymmetryDetector> det2 = dpsym::SymmetryDetector::create(exampleParams());
  det2->read(in["detector"]);
  expectSameParams(p, det2->getParams());
}

TEST(Detector, GetSetParams) {
  const SymmetryParams p =
      makeParams(4.5, 0.25, 0.5, 0.75, MaskType::Sector, 4, 0.75, cv::Mat(), 9, Border::Wrap, Orientation::Horizontal);
  cv::Ptr<dpsym::SymmetryDetector> det = dpsym::SymmetryDetector::create(p);
  expectSameParams(p, det->getParams());
  det->setParams(exampleParams());
  expectSameParams(exampleParams(), det->getParams());
  // a rejected setParams keeps the previous parameters
  SymmetryParams bad = p;
  bad.w2 = -1;
  EXPECT_THROW(det->setParams(bad), cv::Exception);
  expectSameParams(exampleParams(), det->getParams());
  LibOut o;
  det->compute(workedExampleRow(), o.S, o.PL, o.PR, o.cost);
  expectRow(o, kWorkedExample);
}

// ---------------------------------------------------- (f) output allocation

TEST(OutputAllocation, PreallocatedOutputsAreReused) {
  cv::RNG rng(11);
  const cv::Mat img = randomImage(rng, 9, 17, CV_8U, 1, 0, 6);
  for (Orientation o : {Orientation::Vertical, Orientation::Horizontal}) {
    const SymmetryParams p = makeParams(5, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 6, Border::Clip, o);
    SCOPED_TRACE(describe(p));
    LibOut out;
    out.S.create(img.size(), CV_16UC1);
    out.PL.create(img.size(), CV_16UC1);
    out.PR.create(img.size(), CV_16UC1);
    out.cost.create(img.size(), CV_32FC1);
    out.S.setTo(12345);
    out.PL.setTo(12345);
    out.PR.setTo(12345);
    out.cost.setTo(-1);
    const uchar* s = out.S.data;
    const uchar* pl = out.PL.data;
    const uchar* pr = out.PR.data;
    const uchar* c = out.cost.data;
    dpsym::computeSymmetry(img, out.S, p, out.PL, out.PR, out.cost);
    EXPECT_EQ(out.S.data, s);
    EXPECT_EQ(out.PL.data, pl);
    EXPECT_EQ(out.PR.data, pr);
    EXPECT_EQ(out.cost.data, c);
    EXPECT_EQ(compareOutputs(img, p, out), 0);

    // S only, through the detector
    cv::Mat S2(img.size(), CV_16UC1, cv::Scalar(999));
    const uchar* s2 = S2.data;
    dpsym::SymmetryDetector::create(p)->compute(img, S2);
    EXPECT_EQ(S2.data, s2);
    EXPECT_EQ(cv::norm(S2, out.S, cv::NORM_INF), 0.0);
  }
}

TEST(OutputAllocation, WrongPreallocationIsReplaced) {
  cv::RNG rng(12);
  const cv::Mat img = randomImage(rng, 5, 14, CV_8U, 3, 0, 6);
  const SymmetryParams p =
      makeParams(5, 1, 1, 1, MaskType::Band, 2, 0.5, cv::Mat(), 6, Border::Clip, Orientation::Vertical);
  LibOut out;
  out.S = cv::Mat(3, 3, CV_8UC1, cv::Scalar(1));
  out.PL = cv::Mat(5, 14, CV_32FC1, cv::Scalar(1));
  out.PR = cv::Mat(14, 5, CV_16UC1, cv::Scalar(1));
  out.cost = cv::Mat(5, 14, CV_64FC1, cv::Scalar(1));
  dpsym::computeSymmetry(img, out.S, p, out.PL, out.PR, out.cost);
  EXPECT_EQ(compareOutputs(img, p, out), 0);
}

}  // namespace
