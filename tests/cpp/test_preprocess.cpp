// Unit tests of the pre-processing (mirror region, median, equalisation over
// the mirror region) and the mirror-disc estimate.
//
// References: the equalisation formula written out as loops, compositions of
// plain OpenCV calls, synthetic mirror images with a known disc.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/preprocess.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "omni_test_util.hpp"

namespace {

using dpsym_test::expectCvError;
using dpsym_test::makeParams;
using dpsym_test::makeRegion;

using dpsym::MirrorRegion;
using dpsym::PreprocessParams;

// Equalisation over the masked pixels, from the formula: h = histogram of the
// masked pixels, N their count, i0 the first non-empty bin;
// out = floor((cdf(v) - h[i0]) * 255 / (N - h[i0]) + 0.5); a constant region stays.
cv::Mat refEqualize(const cv::Mat& src, const cv::Mat& mask) {
  std::vector<double> h(256, 0);
  double N = 0;
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x)
      if (mask.empty() || mask.at<uchar>(y, x)) {
        h[src.at<uchar>(y, x)] += 1;
        N += 1;
      }
  int i0 = 0;
  while (i0 < 256 && h[i0] == 0) ++i0;
  cv::Mat out = src.clone();
  if (i0 == 256 || h[i0] == N) return out;
  std::vector<double> cdf(256, 0);
  double sum = 0;
  for (int i = 0; i < 256; ++i) cdf[i] = (sum += h[i]);
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x)
      if (mask.empty() || mask.at<uchar>(y, x)) {
        const int v = src.at<uchar>(y, x);
        out.at<uchar>(y, x) = static_cast<uchar>(std::floor((cdf[v] - h[i0]) * 255 / (N - h[i0]) + 0.5));
      }
  return out;
}

// A grey image whose values are strongly skewed (most pixels dark).
cv::Mat skewedImage(cv::Size size, cv::RNG& rng) {
  cv::Mat img(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double u = rng.uniform(0.0, 1.0);
      img.at<uchar>(y, x) = static_cast<uchar>(std::min(255.0, 20 + 180 * u * u * u));
    }
  return img;
}

// ------------------------------------------------------------ extraction

TEST(Preprocess, ExtractMirrorRegionKeepsTheAnnulusOnly) {
  cv::Mat img(60, 80, CV_8UC3);
  cv::randu(img, 0, 256);
  const MirrorRegion r = makeRegion(41.5, 28.25, 7, 25);
  cv::Mat out;
  dpsym::extractMirrorRegion(img, out, r, 3);
  ASSERT_EQ(out.type(), CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double d = std::hypot(x - 41.5, y - 28.25);
      const cv::Vec3b want = d >= 7 && d <= 25 ? img.at<cv::Vec3b>(y, x) : cv::Vec3b(3, 3, 3);
      ASSERT_EQ(out.at<cv::Vec3b>(y, x), want) << x << "," << y;
    }
}

// ------------------------------------------------------------ equalisation

TEST(Preprocess, MaskedEqualizationIsTheFormula) {
  cv::RNG rng(61);
  for (int k = 0; k < 6; ++k) {
    const cv::Mat img = skewedImage(cv::Size(97, 71), rng);
    const cv::Mat mask = makeRegion(48 + k, 35 - k, 5 * k, 30 + k).mask(img.size());
    cv::Mat out;
    dpsym::equalizeHistMasked(img, mask, out);
    const cv::Mat want = refEqualize(img, mask);
    EXPECT_EQ(cv::norm(out, want, cv::NORM_INF), 0.0) << "k=" << k;
    // outside the mask: unchanged
    cv::Mat outside;
    cv::bitwise_not(mask, outside);
    EXPECT_EQ(cv::norm(out, img, cv::NORM_INF, outside), 0.0);
  }
  // no mask: cv::equalizeHist (which rounds with a float scale)
  const cv::Mat img = skewedImage(cv::Size(64, 48), rng);
  cv::Mat out, want;
  dpsym::equalizeHistMasked(img, cv::noArray(), out);
  cv::equalizeHist(img, want);
  EXPECT_LE(cv::norm(out, want, cv::NORM_INF), 1.0);
  EXPECT_EQ(cv::norm(out, refEqualize(img, cv::Mat()), cv::NORM_INF), 0.0);
}

// The histogram inside the mirror region is flat: the cumulative share of
// output values <= v follows v/255 to within the largest single input level.
TEST(Preprocess, MaskedEqualizationHistogramIsFlatInsideTheRegion) {
  cv::RNG rng(62);
  cv::Mat img = skewedImage(cv::Size(320, 240), rng);
  const MirrorRegion region = makeRegion(160, 120, 20, 110);
  const cv::Mat mask = region.mask(img.size());
  img.setTo(0, ~mask);  // the black outside
  cv::Mat out;
  dpsym::equalizeHistMasked(img, mask, out);

  std::vector<double> hin(256, 0), hout(256, 0);
  double N = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (mask.at<uchar>(y, x)) {
        hin[img.at<uchar>(y, x)] += 1;
        hout[out.at<uchar>(y, x)] += 1;
        N += 1;
      }
  const double maxBin = *std::max_element(hin.begin(), hin.end()) / N;
  double cdf = 0, worst = 0;
  for (int v = 0; v < 256; ++v) {
    cdf += hout[v] / N;
    worst = std::max(worst, std::abs(cdf - v / 255.0));
  }
  EXPECT_LT(worst, maxBin + 2.0 / 255) << "max input bin share " << maxBin;
  // and the output spans the whole range inside
  double lo, hi;
  cv::minMaxLoc(out, &lo, &hi, nullptr, nullptr, mask);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 255);

  // without the mask the black outside skews it: inside is no longer flat
  cv::Mat global;
  cv::equalizeHist(img, global);
  double gcdf = 0, gworst = 0;
  std::vector<double> hg(256, 0);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (mask.at<uchar>(y, x)) hg[global.at<uchar>(y, x)] += 1;
  for (int v = 0; v < 256; ++v) {
    gcdf += hg[v] / N;
    gworst = std::max(gworst, std::abs(gcdf - v / 255.0));
  }
  EXPECT_GT(gworst, 0.1);
}

TEST(Preprocess, OutsideTheRegionDoesNotChangeTheResult) {
  cv::RNG rng(63);
  const MirrorRegion region = makeRegion(100.5, 80, 15, 70);
  cv::Mat a = skewedImage(cv::Size(200, 160), rng);
  cv::Mat b = a.clone(), c = a.clone();
  const cv::Mat mask = region.mask(a.size());
  cv::Mat noise(a.size(), CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  noise.copyTo(b, ~mask);
  c.setTo(255, ~mask);
  const cv::Mat inside = region.mask(a.size());
  // equalisation alone
  cv::Mat ea, eb, ec;
  dpsym::equalizeHistMasked(a, mask, ea);
  dpsym::equalizeHistMasked(b, mask, eb);
  dpsym::equalizeHistMasked(c, mask, ec);
  EXPECT_EQ(cv::norm(ea, eb, cv::NORM_INF, inside), 0.0);
  EXPECT_EQ(cv::norm(ea, ec, cv::NORM_INF, inside), 0.0);
  // the whole chain (extraction first, so the median sees the same zeros)
  const PreprocessParams p = makeParams(true, true, true, 5, true);
  cv::Mat pa, pb, pc;
  dpsym::preprocessFrame(a, pa, p, region);
  dpsym::preprocessFrame(b, pb, p, region);
  dpsym::preprocessFrame(c, pc, p, region);
  EXPECT_EQ(cv::norm(pa, pb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(pa, pc, cv::NORM_INF), 0.0);
}

TEST(Preprocess, ColourEqualizationWorksOnLuma) {
  cv::RNG rng(64);
  cv::Mat img(80, 100, CV_8UC3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 120);
  const cv::Mat mask = makeRegion(50, 40, 0, 35).mask(img.size());
  cv::Mat out;
  dpsym::equalizeHistMasked(img, mask, out);
  cv::Mat ycc, planes[3];
  cv::cvtColor(img, ycc, cv::COLOR_BGR2YCrCb);
  cv::split(ycc, planes);
  planes[0] = refEqualize(planes[0], mask);
  cv::merge(planes, 3, ycc);
  cv::Mat want;
  cv::cvtColor(ycc, want, cv::COLOR_YCrCb2BGR);
  img.copyTo(want, ~mask);
  EXPECT_EQ(cv::norm(out, want, cv::NORM_INF), 0.0);
}

// ------------------------------------------------------------ the chain

TEST(Preprocess, StepsRunInThePapersOrderAndEachIsSwitchable) {
  cv::RNG rng(65);
  cv::Mat bgr(120, 160, CV_8UC3);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 200);
  const MirrorRegion region = makeRegion(80, 60, 10, 50);
  const cv::Mat mask = region.mask(bgr.size());
  for (int bits = 0; bits < 16; ++bits) {
    const bool gray = bits & 1, extract = bits & 2, median = bits & 4, equalize = bits & 8;
    const PreprocessParams p = makeParams(gray, extract, median, 5, equalize);
    cv::Mat out;
    dpsym::preprocessFrame(bgr, out, p, region);
    // reference: the same steps with plain OpenCV calls, in order
    cv::Mat want;
    if (gray)
      cv::cvtColor(bgr, want, cv::COLOR_BGR2GRAY);
    else
      want = bgr.clone();
    if (extract) want.setTo(cv::Scalar::all(0), ~mask);
    if (median) cv::medianBlur(want, want, 5);
    if (median && extract) want.setTo(cv::Scalar::all(0), ~mask);  // the outside stays 0
    if (equalize) {
      if (want.channels() == 1) {
        want = refEqualize(want, mask);
      } else {
        cv::Mat e;
        dpsym::equalizeHistMasked(want, mask, e);  // colour path checked above
        want = e;
      }
    }
    ASSERT_EQ(out.type(), want.type()) << "bits " << bits;
    EXPECT_EQ(cv::norm(out, want, cv::NORM_INF), 0.0) << "bits " << bits;
    EXPECT_NE(out.data, bgr.data);
  }
  // median before extraction would differ: the order matters (and the outside is 0 either way)
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  cv::Mat other, ours;
  cv::medianBlur(g, other, 5);
  other.setTo(0, ~mask);
  dpsym::preprocessFrame(bgr, ours, makeParams(true, true, true, 5, false), region);
  EXPECT_GT(cv::norm(ours, other, cv::NORM_INF), 0.0);
}

// The documented property itself, not a composition of the same calls: with
// extract_region every pixel outside the region is 0 whatever follows it
// (the median reaches across the rim); without it, and without the median,
// the outside is the (grey) input.
TEST(Preprocess, OutsideTheRegionIsZeroForEverySwitchCombination) {
  cv::RNG rng(67);
  cv::Mat noisy(120, 160, CV_8UC3);
  rng.fill(noisy, cv::RNG::UNIFORM, 1, 256);
  const cv::Mat flat(21, 21, CV_8UC3, cv::Scalar::all(200));  // the reviewer's case
  const std::vector<std::pair<cv::Mat, MirrorRegion>> cases{{noisy, makeRegion(80, 60, 10, 50)},
                                                            {flat, makeRegion(10, 10, 3, 8)}};
  for (const auto& [bgr, region] : cases) {
    const cv::Mat outside = ~region.mask(bgr.size());
    for (int bits = 0; bits < 16; ++bits) {
      const bool gray = bits & 1, extract = bits & 2, median = bits & 4, equalize = bits & 8;
      for (int ksize : {3, 5, 9}) {
        cv::Mat out;
        dpsym::preprocessFrame(bgr, out, makeParams(gray, extract, median, ksize, equalize), region);
        if (extract) {
          int nonZero = 0;
          for (int y = 0; y < out.rows; ++y)
            for (int x = 0; x < out.cols; ++x)
              for (int c = 0; c < out.channels(); ++c)
                nonZero += outside.at<uchar>(y, x) && out.ptr<uchar>(y)[x * out.channels() + c] != 0;
          EXPECT_EQ(nonZero, 0) << "bits " << bits << " ksize " << ksize << " size " << bgr.size();
        } else if (!median) {
          cv::Mat in;
          if (gray)
            cv::cvtColor(bgr, in, cv::COLOR_BGR2GRAY);
          else
            in = bgr;
          EXPECT_EQ(cv::norm(out, in, cv::NORM_INF, outside), 0.0) << "bits " << bits;
        }
      }
    }
  }
}

TEST(Preprocess, BadInputIsAClearError) {
  cv::Mat img(100, 120, CV_8UC1, cv::Scalar(5));
  cv::Mat out;
  const PreprocessParams p = makeParams(true, true, true, 3, true);
  expectCvError([&] { dpsym::preprocessFrame(img, out, p, makeRegion(60, 50, 0, 0)); }, cv::Error::StsBadArg,
                "outer_radius");
  expectCvError([&] { dpsym::preprocessFrame(img, out, p, makeRegion(60, 50, -2, 30)); }, cv::Error::StsBadArg,
                "inner_radius");
  expectCvError([&] { dpsym::preprocessFrame(img, out, p, makeRegion(120, 50, 0, 30)); },
                cv::Error::StsOutOfRange, "outside the 120x100 image");
  expectCvError([&] { dpsym::preprocessFrame(img, out, makeParams(true, true, true, 4, true), makeRegion(60, 50, 0, 30)); },
                cv::Error::StsOutOfRange, "median_ksize");
  expectCvError([&] { dpsym::preprocessFrame(cv::Mat(10, 10, CV_16UC1), out, p, makeRegion(5, 5, 0, 3)); },
                cv::Error::StsUnsupportedFormat, "expected CV_8UC1 or CV_8UC3");
  // a region is not needed when nothing uses it
  EXPECT_NO_THROW(dpsym::preprocessFrame(img, out, makeParams(true, false, true, 3, false), makeRegion(-1, -1, 0, 0)));
  expectCvError([&] { dpsym::equalizeHistMasked(img, cv::Mat(99, 120, CV_8UC1), out); },
                cv::Error::StsUnmatchedSizes, "mask is 120x99");
  expectCvError([&] { dpsym::extractMirrorRegion(img, out, makeRegion(10, 10, 5, 5)); }, cv::Error::StsBadArg,
                "larger than inner_radius");
  // fill: finite, as PanoramaParams::fill
  for (double fill : {std::nan(""), HUGE_VAL, -HUGE_VAL})
    expectCvError([&] { dpsym::extractMirrorRegion(img, out, makeRegion(60, 50, 0, 30), fill); },
                  cv::Error::StsBadArg, "fill must be a finite number");
}

// ------------------------------------------------------------ disc estimate

// A synthetic catadioptric image: textured disc (the mirror) with a bright
// rim ring, darker background, noise; the disc may be cut by the border.
cv::Mat syntheticMirror(cv::Size size, cv::Point2d c, double r, cv::RNG& rng) {
  cv::Mat img(size, CV_8UC1);
  cv::Mat texture(size.height / 8 + 1, size.width / 8 + 1, CV_8UC1);
  rng.fill(texture, cv::RNG::UNIFORM, 40, 200);
  cv::resize(texture, texture, size, 0, 0, cv::INTER_LINEAR);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double d = std::hypot(x - c.x, y - c.y);
      // anti-aliased edge: coverage of the disc over the pixel
      const double cover = std::min(1.0, std::max(0.0, r - d + 0.5));
      const double inside = texture.at<uchar>(y, x), outside = 225;
      img.at<uchar>(y, x) = cv::saturate_cast<uchar>(cover * inside + (1 - cover) * outside + rng.gaussian(3));
    }
  return img;
}

TEST(EstimateMirrorRegion, FindsASyntheticDisc) {
  cv::RNG rng(66);
  struct Case {
    cv::Size size;
    cv::Point2d c;
    double r;
  };
  const std::vector<Case> cases{{{640, 480}, {322.4, 236.7}, 201.3},
                                {{640, 480}, {310.8, 221.2}, 262.5},  // cut at top and bottom, like the sample
                                {{340, 288}, {178.6, 146.1}, 139.2},
                                {{500, 500}, {260.0, 240.0}, 180.0}};
  for (const Case& k : cases) {
    const cv::Mat img = syntheticMirror(k.size, k.c, k.r, rng);
    const MirrorRegion est = dpsym::estimateMirrorRegion(img);
    EXPECT_NEAR(est.centre.x, k.c.x, 1.0) << k.c << " r " << k.r;
    EXPECT_NEAR(est.centre.y, k.c.y, 1.0) << k.c << " r " << k.r;
    EXPECT_NEAR(est.outerRadius, k.r, 1.0) << k.c << " r " << k.r;
    EXPECT_EQ(est.innerRadius, 0.0);
    cv::Mat bgr;
    cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
    const MirrorRegion est3 = dpsym::estimateMirrorRegion(bgr);
    EXPECT_NEAR(est3.centre.x, est.centre.x, 1e-9);
  }
}

// Noise has no rim: Hough finds some circle in it, which is no edge.
TEST(EstimateMirrorRegion, FailsOnNoise) {
  cv::RNG rng(68);
  const auto failsOn = [](const cv::Mat& img) {
    expectCvError([&] { dpsym::estimateMirrorRegion(img); }, cv::Error::StsError, "no mirror rim found");
  };
  cv::Mat uniform(200, 300, CV_8UC1), normal(480, 640, CV_8UC1), uniformLarge(480, 640, CV_8UC1), smooth;
  rng.fill(uniform, cv::RNG::UNIFORM, 0, 256);  // the reviewer's case
  rng.fill(normal, cv::RNG::NORMAL, 128, 40);
  rng.fill(uniformLarge, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(uniformLarge(cv::Rect(0, 0, 320, 240)), smooth, cv::Size(0, 0), 3);  // smooth texture
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  failsOn(uniform);
  failsOn(normal);
  failsOn(uniformLarge);
  failsOn(smooth);
}

TEST(EstimateMirrorRegion, FailsClearly) {
  cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  expectCvError([&] { dpsym::estimateMirrorRegion(flat); }, cv::Error::StsError, "no mirror rim found");
  expectCvError([&] { dpsym::estimateMirrorRegion(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))); }, cv::Error::StsBadSize,
                "too small");
  expectCvError([&] { dpsym::estimateMirrorRegion(flat, 100, 50); }, cv::Error::StsBadArg, "max_radius");
}

// ------------------------------------------------------------ CLAHE and the noise estimate

// claheMasked from its definition: the mask's bounding box (plain loops), the
// pixels of the box outside the mask set to the rounded mean of those inside,
// cv::createCLAHE on the box, the result copied into the mask.
cv::Mat refClahe(const cv::Mat& src, const cv::Mat& mask, double clip, int tiles) {
  int x0 = src.cols, y0 = src.rows, x1 = -1, y1 = -1;
  double sum = 0, n = 0;
  for (int y = 0; y < src.rows; ++y)
    for (int x = 0; x < src.cols; ++x)
      if (mask.at<uchar>(y, x)) {
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        sum += src.at<uchar>(y, x);
        n += 1;
      }
  cv::Mat out = src.clone();
  if (n == 0) return out;
  const int fill = static_cast<int>(std::floor(sum / n + 0.5));
  cv::Mat box(y1 - y0 + 1, x1 - x0 + 1, CV_8UC1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      box.at<uchar>(y - y0, x - x0) = mask.at<uchar>(y, x) ? src.at<uchar>(y, x) : static_cast<uchar>(fill);
  cv::Mat eq;
  cv::createCLAHE(clip, cv::Size(tiles, tiles))->apply(box, eq);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (mask.at<uchar>(y, x)) out.at<uchar>(y, x) = eq.at<uchar>(y - y0, x - x0);
  return out;
}

TEST(Preprocess, ClaheIsOpenCVsOnTheRegionsBox) {
  cv::RNG rng(12);
  const cv::Mat img = skewedImage(cv::Size(120, 100), rng);
  const MirrorRegion region = makeRegion(70, 45, 8, 38);
  const cv::Mat mask = region.mask(img.size());
  for (double clip : {1.0, 2.0, 4.0})
    for (int tiles : {1, 4, 8}) {
      cv::Mat out;
      dpsym::claheMasked(img, mask, out, clip, tiles);
      EXPECT_EQ(cv::norm(out, refClahe(img, mask, clip, tiles), cv::NORM_INF), 0.0) << clip << " " << tiles;
      cv::Mat whole, expected;
      dpsym::claheMasked(img, cv::noArray(), whole, clip, tiles);
      cv::createCLAHE(clip, cv::Size(tiles, tiles))->apply(img, expected);
      EXPECT_EQ(cv::norm(whole, expected, cv::NORM_INF), 0.0);
    }
  // the outside does not change the result, and stays as it was
  cv::Mat other = img.clone(), a, b;
  other.setTo(cv::Scalar(250), ~mask);
  dpsym::claheMasked(img, mask, a);
  dpsym::claheMasked(other, mask, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF, mask), 0.0);
  EXPECT_EQ(cv::norm(b, other, cv::NORM_INF, ~mask), 0.0);
  // an empty region leaves the image as it is
  cv::Mat none;
  dpsym::claheMasked(img, cv::Mat::zeros(img.size(), CV_8UC1), none);
  EXPECT_EQ(cv::norm(none, img, cv::NORM_INF), 0.0);
}

TEST(Preprocess, EqualizationChoiceInTheFrameSteps) {
  cv::RNG rng(13);
  const cv::Mat img = skewedImage(cv::Size(120, 100), rng);
  const MirrorRegion region = makeRegion(60, 50, 5, 40);
  const cv::Mat mask = region.mask(img.size());
  PreprocessParams p = makeParams(true, true, true, 3, true);
  p.equalization = dpsym::Equalization::Clahe;
  p.claheClip = 3.0;
  p.claheTiles = 4;
  cv::Mat out, inside(img.size(), CV_8UC1, cv::Scalar(0)), med;
  dpsym::preprocessFrame(img, out, p, region);
  img.copyTo(inside, mask);
  cv::medianBlur(inside, med, 3);
  med.setTo(cv::Scalar(0), ~mask);
  EXPECT_EQ(cv::norm(out, refClahe(med, mask, 3.0, 4), cv::NORM_INF), 0.0);
  // global stays the paper's equalisation
  p.equalization = dpsym::Equalization::Global;
  dpsym::preprocessFrame(img, out, p, region);
  EXPECT_EQ(cv::norm(out, refEqualize(med, mask), cv::NORM_INF), 0.0);
  // a file without the new keys (written before them) keeps global
  cv::FileStorage fs("%YAML:1.0\n---\npreprocess: { equalize: 1, median_ksize: 5 }\n",
                     cv::FileStorage::READ | cv::FileStorage::MEMORY);
  PreprocessParams q;
  q.equalization = dpsym::Equalization::Global;
  q.read(fs["preprocess"]);
  EXPECT_EQ(q.equalization, dpsym::Equalization::Global);
  EXPECT_EQ(q.medianKsize, 5);
  cv::FileStorage fs2("%YAML:1.0\n---\npreprocess: { equalization: clahe, clahe_clip: 1.5, clahe_tiles: 3 }\n",
                      cv::FileStorage::READ | cv::FileStorage::MEMORY);
  q.read(fs2["preprocess"]);
  EXPECT_EQ(q.equalization, dpsym::Equalization::Clahe);
  EXPECT_EQ(q.claheClip, 1.5);
  EXPECT_EQ(q.claheTiles, 3);
  q.claheClip = 0;
  expectCvError([&] { q.validate(); }, {cv::Error::StsBadArg, cv::Error::StsOutOfRange}, {"clahe_clip"}, "clip 0");
  q.claheClip = 2;
  q.claheTiles = 0;
  expectCvError([&] { q.validate(); }, {cv::Error::StsBadArg, cv::Error::StsOutOfRange}, {"clahe_tiles"}, "tiles 0");
  expectCvError([&] { dpsym::claheMasked(img, mask, out, -1.0, 8); }, cv::Error::StsOutOfRange, "clahe_clip");
}

// The noise estimate from its definition: the sorted absolute neighbour
// differences, element (n-1)/2, over 0.6745 sqrt(2).
double refNoise(const cv::Mat& img) {
  std::vector<double> d;
  const int cn = img.channels();
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x + 1 < img.cols; ++x)
      for (int c = 0; c < cn; ++c) {
        double a, b;
        if (img.depth() == CV_8U) {
          a = img.ptr<uchar>(y)[x * cn + c], b = img.ptr<uchar>(y)[(x + 1) * cn + c];
        } else if (img.depth() == CV_16U) {
          a = img.ptr<ushort>(y)[x * cn + c], b = img.ptr<ushort>(y)[(x + 1) * cn + c];
        } else {
          a = img.ptr<float>(y)[x * cn + c], b = img.ptr<float>(y)[(x + 1) * cn + c];
        }
        d.push_back(std::abs(b - a));
      }
  std::sort(d.begin(), d.end());
  return d[(d.size() - 1) / 2] / (0.6745 * std::sqrt(2.0));
}

TEST(EstimateNoise, IsTheScaledMedianOfNeighbourDifferences) {
  cv::RNG rng(14);
  for (int type : {CV_8UC1, CV_8UC3, CV_16UC1, CV_32FC1})
    for (int i = 0; i < 4; ++i) {
      cv::Mat img(rng.uniform(1, 9), rng.uniform(2, 30), type);
      rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(i == 0 ? 2 : 200));
      EXPECT_EQ(dpsym::estimateNoise(img), refNoise(img)) << type << " " << i;
    }
  // Gaussian noise of sigma 6 on a smooth ramp with a few edges: about 6
  cv::Mat f(120, 400, CV_32FC1);
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) f.at<float>(y, x) = static_cast<float>(0.2 * x + (x % 50 == 0 ? 80 : 0));
  cv::Mat noise(f.size(), CV_32FC1);
  rng.fill(noise, cv::RNG::NORMAL, 0, 6);
  EXPECT_NEAR(dpsym::estimateNoise(f + noise), 6.0, 0.4);
  expectCvError([&] { dpsym::estimateNoise(cv::Mat(5, 1, CV_8UC1)); }, cv::Error::StsBadSize, "2 columns");
  expectCvError([&] { dpsym::estimateNoise(cv::Mat(5, 5, CV_64FC1)); }, cv::Error::StsUnsupportedFormat, "CV_8U");
}

}  // namespace
