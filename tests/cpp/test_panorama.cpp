// Unit tests of dpsym::PanoramaRemapper: the output geometry (bearings per
// spec section 5, rows, offset, handedness flip) written out here, the tables
// against the spec's image radius, a render -> unwarp round trip through the
// forward model, the point inverse, fill and validity, the fixed-point tables,
// parameter files and bad input.
//
// The comparison with cv::omnidir::initUndistortRectifyMap is test_omnidir.cpp.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <dpsym/panorama.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "omni_test_util.hpp"

namespace {

using dpsym_test::expectCvError;
using dpsym_test::makeMirror;

using dpsym::HyperbolicMirror;
using dpsym::MirrorModel;
using dpsym::MirrorRegion;
using dpsym::PanoramaParams;
using dpsym::PanoramaRemapper;
using dpsym::PolarUnwrap;
using dpsym::RowMapping;
using dpsym::UnifiedModel;

const double kPi = 3.14159265358979323846;
const double kDeg = kPi / 180;

PanoramaParams makeParams(int width, int height, double minEl, double maxEl, RowMapping rows, double offset,
                          bool flip) {
  PanoramaParams p;
  p.width = width;
  p.height = height;
  p.minElevation = minEl;
  p.maxElevation = maxEl;
  p.rows = rows;
  p.azimuthOffset = offset;
  p.flip = flip;
  p.fill = 0;
  p.interpolation = dpsym::Interpolation::Linear;
  return p;
}

MirrorRegion makeRegion(double cx, double cy, double inner, double outer) {
  MirrorRegion r;
  r.centre = cv::Point2d(cx, cy);
  r.innerRadius = inner;
  r.outerRadius = outer;
  return r;
}

// ---- the documented conventions, written out (docs/omnidirectional.md)

// Image azimuth (radians) of panorama column u: bearing (u + 0.5) * 360 / W - 180,
// image azimuth = offset - bearing (flip) or offset + bearing.
double refAzimuth(double u, int W, double offsetDeg, bool flip) {
  const double bearing = (u + 0.5) * 360.0 / W - 180.0;
  return (flip ? offsetDeg - bearing : offsetDeg + bearing) * kDeg;
}

// Elevation (radians) of panorama row v: top edge maxEl, bottom edge minEl.
double refElevation(double v, int H, double minEl, double maxEl, RowMapping rows) {
  const double t = (v + 0.5) / H;
  if (rows == RowMapping::Equiangular) return (maxEl + t * (minEl - maxEl)) * kDeg;
  const double hi = std::tan(maxEl * kDeg), lo = std::tan(minEl * kDeg);
  return std::atan(hi + t * (lo - hi));
}

// Spec section 6: rho = gamma cos(phi) / (xi - sin(phi)).
cv::Point2d refHyperbolicPoint(const HyperbolicMirror& m, double theta, double phi) {
  const double c = std::sqrt(m.a * m.a + m.b * m.b);
  const double xi = 2 * m.b * c / (m.b * m.b + c * c), gamma = m.f * m.a * m.a / (m.b * m.b + c * c);
  const double rho = gamma * std::cos(phi) / (xi - std::sin(phi));
  return {m.centre.x + rho * std::cos(theta), m.centre.y + rho * std::sin(theta)};
}

// The elevation seen at image radius rho: the root of rho = gamma cos(phi) / (xi - sin(phi))
// with xi - sin(phi) > 0, sin(phi) = (r^2 xi - sqrt(1 + r^2 (1 - xi^2))) / (1 + r^2), r = rho / gamma.
double refHyperbolicElevation(const HyperbolicMirror& m, double rho) {
  const double c = std::sqrt(m.a * m.a + m.b * m.b);
  const double xi = 2 * m.b * c / (m.b * m.b + c * c), gamma = m.f * m.a * m.a / (m.b * m.b + c * c);
  const double r = rho / gamma;
  return std::asin((r * r * xi - std::sqrt(1 + r * r * (1 - xi * xi))) / (1 + r * r));
}

// ------------------------------------------------------------ geometry

TEST(PanoramaParams, BearingsAndRowsFollowTheConventions) {
  for (bool flip : {true, false})
    for (double offset : {0.0, 37.5, -270.0}) {
      const PanoramaParams p = makeParams(720, 90, -40, 20, RowMapping::Equiangular, offset, flip);
      EXPECT_DOUBLE_EQ(p.bearing(0), -179.75);
      EXPECT_DOUBLE_EQ(p.bearing(719), 179.75);
      EXPECT_DOUBLE_EQ(p.bearing(359.5), 0.0);  // bearing 0 between columns 359 and 360
      for (double u : {0.0, 17.0, 359.5, 500.25, 719.0}) {
        EXPECT_NEAR(p.imageAzimuth(u), refAzimuth(u, 720, offset, flip), 1e-12);
        EXPECT_NEAR(p.column(p.bearing(u)), u, 1e-9);
        EXPECT_NEAR(p.columnOfImageAzimuth(refAzimuth(u, 720, offset, flip)), u, 1e-9);
        // any multiple of 360 degrees lands on the same column
        EXPECT_NEAR(p.columnOfImageAzimuth(refAzimuth(u, 720, offset, flip) + 4 * kPi), u, 1e-9);
      }
      EXPECT_NEAR(p.column(180.0), -0.5, 1e-12);  // the seam: left edge of column 0
      EXPECT_NEAR(p.column(-180.0), -0.5, 1e-12);
    }
  PanoramaParams e = makeParams(720, 120, -40, 20, RowMapping::Equiangular, 0, true);
  EXPECT_DOUBLE_EQ(e.elevation(-0.5), 20.0);  // top edge of row 0
  EXPECT_DOUBLE_EQ(e.elevation(119.5), -40.0);
  EXPECT_DOUBLE_EQ(e.elevation(0), 19.75);
  PanoramaParams c = makeParams(100, 50, -60, 30, RowMapping::Cylindrical, 0, true);
  for (double v : {-0.5, 0.0, 10.0, 33.3, 49.0, 49.5}) {
    EXPECT_NEAR(c.elevation(v) * kDeg, refElevation(v, 50, -60, 30, RowMapping::Cylindrical), 1e-12);
    EXPECT_NEAR(c.rowOfElevation(c.elevation(v)), v, 1e-9);
    EXPECT_NEAR(e.rowOfElevation(e.elevation(v)), v, 1e-9);
  }
}

// Just below -180 degrees the column is -tiny + width, which rounds to width:
// it must still lie in [-0.5, width - 0.5).
TEST(PanoramaParams, ColumnStaysInRangeAtTheSeam) {
  for (int width : {360, 720, 1000, 7}) {
    const PanoramaParams p = makeParams(width, 90, -40, 20, RowMapping::Equiangular, 0, true);
    for (double b : {std::nextafter(-180.0, -1e9), std::nextafter(180.0, 1e9), std::nextafter(-540.0, -1e9),
                     std::nextafter(-180.0, 0.0), -180.0, 180.0}) {
      const double x = p.column(b);
      EXPECT_GE(x, -0.5) << "width " << width << " bearing " << b;
      EXPECT_LT(x, width - 0.5) << "width " << width << " bearing " << b;
    }
  }
}

// ------------------------------------------------------------ tables

TEST(PanoramaRemapper, HyperbolicTablesAreTheSpecRadius) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 321.3, 238.6);
  for (RowMapping rows : {RowMapping::Equiangular, RowMapping::Cylindrical})
    for (bool flip : {true, false}) {
      const PanoramaParams p = makeParams(360, 64, -55, 25, rows, 71.0, flip);
      auto r = PanoramaRemapper::create(m, cv::Size(640, 480), p);
      cv::Mat mx, my;
      r->maps(mx, my);
      ASSERT_EQ(mx.type(), CV_32FC1);
      ASSERT_EQ(mx.size(), cv::Size(360, 64));
      const cv::Mat valid = r->validMask();
      int checked = 0;
      for (int v = 0; v < 64; ++v)
        for (int u = 0; u < 360; ++u) {
          const cv::Point2d want = refHyperbolicPoint(m, refAzimuth(u, 360, 71.0, flip),
                                                      refElevation(v, 64, -55, 25, rows));
          const bool inImage = want.x >= -0.5 && want.x < 639.5 && want.y >= -0.5 && want.y < 479.5;
          ASSERT_EQ(valid.at<uchar>(v, u) != 0, inImage) << u << "," << v;
          if (!inImage) {
            EXPECT_EQ(mx.at<float>(v, u), dpsym::kOutsideMap);
            EXPECT_EQ(my.at<float>(v, u), dpsym::kOutsideMap);
            continue;
          }
          ASSERT_NEAR(mx.at<float>(v, u), want.x, 2e-4) << u << "," << v;
          ASSERT_NEAR(my.at<float>(v, u), want.y, 2e-4) << u << "," << v;
          ++checked;
        }
      EXPECT_GT(checked, 360 * 40);
    }
}

TEST(PanoramaRemapper, PolarTablesAreLinearInRadius) {
  PolarUnwrap pu;
  pu.centre = cv::Point2d(200.5, 150.25);
  pu.innerRadius = 30;
  pu.outerRadius = 140;
  for (bool flip : {true, false}) {
    // elevation fields are unused by a polar unwrap (even invalid ones)
    const PanoramaParams p = makeParams(400, 55, 50, -50, RowMapping::Cylindrical, -12.5, flip);
    auto r = PanoramaRemapper::create(pu, cv::Size(400, 300), p);
    cv::Mat mx, my;
    r->maps(mx, my);
    for (int v = 0; v < 55; ++v)
      for (int u = 0; u < 400; ++u) {
        const double rho = 140 - (v + 0.5) / 55 * (140 - 30), theta = refAzimuth(u, 400, -12.5, flip);
        ASSERT_NEAR(mx.at<float>(v, u), 200.5 + rho * std::cos(theta), 1e-4) << u << "," << v;
        ASSERT_NEAR(my.at<float>(v, u), 150.25 + rho * std::sin(theta), 1e-4) << u << "," << v;
      }
    EXPECT_EQ(cv::countNonZero(r->validMask()), 400 * 55);
  }
}

// Render a raw image from a known panorama with the forward model, unwarp it
// and get the panorama back, except near the mirror rim.
TEST(PanoramaRemapper, RenderUnwarpRoundTripHyperbolic) {
  const HyperbolicMirror m = makeMirror(30, 40, 620, 318.7, 241.2);
  const cv::Size imageSize(640, 480);
  const double minEl = -50, maxEl = 18, rimEl = 12, offset = 23;
  const double rimRadius = std::hypot(refHyperbolicPoint(m, 0, rimEl * kDeg).x - m.centre.x,
                                      refHyperbolicPoint(m, 0, rimEl * kDeg).y - m.centre.y);
  // the known panorama: a smooth function of bearing and elevation (radians)
  auto g = [](double bearing, double phi) { return 128 + 60 * std::sin(3 * bearing) + 40 * std::cos(4 * phi); };
  for (bool flip : {true, false})
    for (RowMapping rows : {RowMapping::Equiangular, RowMapping::Cylindrical}) {
      cv::Mat raw(imageSize, CV_32FC1, cv::Scalar(0));
      for (int y = 0; y < raw.rows; ++y)
        for (int x = 0; x < raw.cols; ++x) {
          const double dx = x - m.centre.x, dy = y - m.centre.y, rho = std::hypot(dx, dy);
          if (rho > rimRadius) continue;  // outside the mirror: black
          const double theta = std::atan2(dy, dx) / kDeg;
          const double bearing = (flip ? offset - theta : theta - offset) * kDeg;
          raw.at<float>(y, x) = static_cast<float>(g(bearing, refHyperbolicElevation(m, rho)));
        }
      PanoramaParams p = makeParams(720, 100, minEl, maxEl, rows, offset, flip);
      p.fill = -1;
      auto r = PanoramaRemapper::create(m, imageSize, p, makeRegion(m.centre.x, m.centre.y, 0, rimRadius));
      cv::Mat pano;
      r->remap(raw, pano);
      ASSERT_EQ(pano.type(), CV_32FC1);
      ASSERT_EQ(pano.size(), cv::Size(720, 100));
      double worst = 0;
      int compared = 0, filled = 0;
      for (int v = 0; v < 100; ++v) {
        const double phi = refElevation(v, 100, minEl, maxEl, rows);
        if (phi > rimEl * kDeg) {  // above the rim: outside the region, fill
          for (int u = 0; u < 720; ++u) filled += pano.at<float>(v, u) == -1.0f;
          continue;
        }
        const double rho = std::hypot(refHyperbolicPoint(m, 0, phi).x - m.centre.x,
                                      refHyperbolicPoint(m, 0, phi).y - m.centre.y);
        if (rho > rimRadius - 2) continue;  // bilinear reads across the rim
        for (int u = 0; u < 720; ++u) {
          const double bearing = ((u + 0.5) * 360.0 / 720 - 180) * kDeg;
          worst = std::max(worst, std::abs(pano.at<float>(v, u) - g(bearing, phi)));
          ++compared;
        }
      }
      EXPECT_LT(worst, 0.25) << "flip " << flip << " rows " << static_cast<int>(rows);
      EXPECT_GT(compared, 720 * 80);
      EXPECT_GT(filled, 720 * 5);
      const int aboveRim = static_cast<int>(std::ceil(r->getParams().rowOfElevation(rimEl)));
      EXPECT_EQ(filled, 720 * aboveRim);
    }
}

TEST(PanoramaRemapper, RenderUnwarpRoundTripPolar) {
  PolarUnwrap pu;
  pu.centre = cv::Point2d(160.4, 119.7);
  pu.innerRadius = 20;
  pu.outerRadius = 110;
  auto g = [](double bearing, double rho) { return 100 + 50 * std::cos(2 * bearing + 0.3) + 0.5 * rho; };
  cv::Mat raw(240, 320, CV_32FC1);
  for (int y = 0; y < raw.rows; ++y)
    for (int x = 0; x < raw.cols; ++x) {
      const double dx = x - pu.centre.x, dy = y - pu.centre.y;
      raw.at<float>(y, x) = static_cast<float>(g(-std::atan2(dy, dx), std::hypot(dx, dy)));  // flip, offset 0
    }
  auto r = PanoramaRemapper::create(pu, raw.size(), makeParams(360, 45, -40, 20, RowMapping::Equiangular, 0, true));
  cv::Mat pano;
  r->remap(raw, pano);
  double worst = 0;
  for (int v = 0; v < 45; ++v)
    for (int u = 0; u < 360; ++u) {
      const double bearing = ((u + 0.5) - 180) * kDeg, rho = 110 - (v + 0.5) * 2;
      worst = std::max(worst, std::abs(pano.at<float>(v, u) - g(bearing, rho)));
    }
  EXPECT_LT(worst, 0.3);
}

// ------------------------------------------------------------ inverse

TEST(PanoramaRemapper, ToImageIsTheTableAndToPanoramaItsInverse) {
  UnifiedModel u;
  u.K = cv::Matx33d(210, 0.8, 322, 0, 205, 236, 0, 0, 1);
  u.D = cv::Vec4d(-0.08, 0.01, 0.002, -0.001);
  u.xi = 0.92;
  PolarUnwrap pu;
  pu.centre = cv::Point2d(320, 240);
  pu.innerRadius = 30;
  pu.outerRadius = 200;
  const std::vector<MirrorModel> models{MirrorModel(makeMirror(30, 40, 600, 320, 240)), MirrorModel(u),
                                        MirrorModel(pu)};
  cv::RNG rng(31);
  for (const MirrorModel& model : models)
    for (bool flip : {true, false}) {
      const PanoramaParams p = makeParams(500, 80, -45, 15, RowMapping::Cylindrical, 140, flip);
      auto r = PanoramaRemapper::create(model, cv::Size(640, 480), p);
      cv::Mat mx, my;
      r->maps(mx, my);
      const cv::Mat valid = r->validMask();
      for (int v = 0; v < 80; v += 7)
        for (int u2 = 0; u2 < 500; u2 += 13) {
          if (!valid.at<uchar>(v, u2)) {
          continue;
        }
          const cv::Point2d q = r->toImage(cv::Point2d(u2, v));
          EXPECT_NEAR(q.x, mx.at<float>(v, u2), 1e-3);
          EXPECT_NEAR(q.y, my.at<float>(v, u2), 1e-3);
        }
      std::vector<cv::Point2d> pts, back;
      for (int i = 0; i < 500; ++i) {
        const double x = rng.uniform(-0.5, 499.5), y = rng.uniform(-0.5, 79.5);  // in this order
        pts.emplace_back(x, y);
      }
      std::vector<cv::Point2d> img;
      r->toImage(pts, img);
      r->toPanorama(img, back);
      ASSERT_EQ(back.size(), pts.size());
      for (size_t i = 0; i < pts.size(); ++i) {
        EXPECT_NEAR(img[i].x, r->toImage(pts[i]).x, 1e-9);
        double dx = std::abs(back[i].x - pts[i].x);
        dx = std::min(dx, 500 - dx);  // wrapped at the seam
        EXPECT_LT(dx, 1e-6) << "model " << static_cast<int>(model.type) << " " << pts[i] << " -> " << img[i]
                            << " -> " << back[i];
        EXPECT_NEAR(back[i].y, pts[i].y, 1e-6);
        EXPECT_GE(back[i].x, -0.5);
        EXPECT_LT(back[i].x, 499.5);
      }
      // float points keep their type
      std::vector<cv::Point2f> fpts{cv::Point2f(10.f, 20.f)}, fimg;
      r->toImage(fpts, fimg);
      ASSERT_EQ(fimg.size(), 1u);
      EXPECT_NEAR(fimg[0].x, r->toImage(cv::Point2d(10, 20)).x, 1e-3);
    }
}

TEST(PanoramaRemapper, ToPanoramaOfTheSpecPoint) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 320, 240);
  const PanoramaParams p = makeParams(720, 120, -40, 20, RowMapping::Equiangular, 90, true);
  auto r = PanoramaRemapper::create(m, cv::Size(640, 480), p);
  // image azimuth 90 degrees (straight down on screen) = bearing 0 = x 359.5
  const cv::Point2d down = refHyperbolicPoint(m, 90 * kDeg, -10 * kDeg);
  const cv::Point2d q = r->toPanorama(down);
  EXPECT_NEAR(q.x, 359.5, 1e-9);
  EXPECT_NEAR(q.y, 59.5, 1e-9);  // -10 degrees: the middle of [-40, 20]
  // flip: image azimuth 80 degrees is bearing +10 (to the right)
  EXPECT_NEAR(r->toPanorama(refHyperbolicPoint(m, 80 * kDeg, 0)).x, 379.5, 1e-9);
  EXPECT_NEAR(r->toPanorama(refHyperbolicPoint(m, 80 * kDeg, 0)).y, 39.5, 1e-9);
}

// ------------------------------------------------------------ fill, maps, remap

TEST(PanoramaRemapper, PixelsThatSeeNoMirrorAreFill) {
  // the mirror centre near the corner: most of the disc is off the image
  const HyperbolicMirror m = makeMirror(30, 40, 600, 60, 50);
  PanoramaParams p = makeParams(360, 60, -50, 40, RowMapping::Equiangular, 0, true);
  p.fill = 77;
  auto r = PanoramaRemapper::create(m, cv::Size(320, 240), p);
  cv::Mat frame(240, 320, CV_8UC3);
  cv::randu(frame, 0, 256);
  cv::Mat pano;
  r->remap(frame, pano);
  ASSERT_EQ(pano.type(), CV_8UC3);
  const cv::Mat valid = r->validMask();
  const int nValid = cv::countNonZero(valid);
  EXPECT_GT(nValid, 1000);
  EXPECT_LT(nValid, 360 * 60 / 2);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 360; ++u)
      if (!valid.at<uchar>(v, u)) {
        ASSERT_EQ(pano.at<cv::Vec3b>(v, u), cv::Vec3b(77, 77, 77)) << u << "," << v;
      }
}

TEST(PanoramaRemapper, RowsAboveTheVisibleLimitAreFill) {
  // xi = 0.9756: up to 77.3 degrees; f small so that rows up to 74 degrees stay on the image
  const HyperbolicMirror m = makeMirror(30, 40, 10, 320, 240);
  PanoramaParams p = makeParams(180, 90, -60, 89, RowMapping::Equiangular, 0, true);
  p.fill = 5;
  auto r = PanoramaRemapper::create(m, cv::Size(640, 480), p);
  const cv::Mat valid = r->validMask();
  const double limit = std::asin(m.xi()) / kDeg;
  for (int v = 0; v < 90; ++v) {
    const double el = refElevation(v, 90, -60, 89, RowMapping::Equiangular) / kDeg;
    if (el >= limit) {
      EXPECT_EQ(cv::countNonZero(valid.row(v)), 0) << "row " << v << " el " << el;
    } else if (el < limit - 3) {
      EXPECT_EQ(cv::countNonZero(valid.row(v)), 180) << "row " << v << " el " << el;
    }
  }
}

TEST(PanoramaRemapper, FixedPointTablesAndRemapAgreeWithFloatTables) {
  const HyperbolicMirror m = makeMirror(28, 35, 550, 300.3, 244.9);
  cv::Mat frame(480, 640, CV_8UC1);
  cv::RNG rng(41);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, cv::Size(5, 5), 1.5);
  for (auto interp : {dpsym::Interpolation::Nearest, dpsym::Interpolation::Linear, dpsym::Interpolation::Cubic}) {
    PanoramaParams p = makeParams(720, 120, -45, 15, RowMapping::Equiangular, 0, true);
    p.interpolation = interp;
    p.fill = 9;
    auto r = PanoramaRemapper::create(m, frame.size(), p);
    cv::Mat mx, my, m1, m2;
    r->maps(mx, my);
    r->fixedMaps(m1, m2);
    ASSERT_EQ(m1.type(), CV_16SC2);
    if (interp == dpsym::Interpolation::Nearest) {
      EXPECT_TRUE(m2.empty());
      for (int v = 0; v < 120; ++v)
        for (int u = 0; u < 720; ++u) {
          const cv::Vec2s s = m1.at<cv::Vec2s>(v, u);
          ASSERT_EQ(s[0], cvRound(mx.at<float>(v, u)));
          ASSERT_EQ(s[1], cvRound(my.at<float>(v, u)));
        }
    } else {
      ASSERT_EQ(m2.type(), CV_16UC1);
      for (int v = 0; v < 120; ++v)
        for (int u = 0; u < 720; ++u) {
          const cv::Vec2s s = m1.at<cv::Vec2s>(v, u);
          const int a = m2.at<ushort>(v, u);
          ASSERT_LE(std::abs(s[0] + (a % 32) / 32.0 - mx.at<float>(v, u)), 1 / 64.0 + 1e-6);
          ASSERT_LE(std::abs(s[1] + (a / 32) / 32.0 - my.at<float>(v, u)), 1 / 64.0 + 1e-6);
        }
    }
    cv::Mat pano, want;
    r->remap(frame, pano);
    cv::remap(frame, want, mx, my, dpsym::detail::cvInterpolation(interp), cv::BORDER_CONSTANT, cv::Scalar(9));
    EXPECT_LE(cv::norm(pano, want, cv::NORM_INF), 1.0);
    cv::Mat once;
    dpsym::remapToPanorama(frame, once, m, p);
    EXPECT_EQ(cv::norm(once, pano, cv::NORM_INF), 0.0);
  }
}

TEST(PanoramaRemapper, FootprintHoldsEveryValidSourcePoint) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 320, 240);
  auto r = PanoramaRemapper::create(m, cv::Size(640, 480), makeParams(360, 60, -40, 10, RowMapping::Equiangular, 0, true));
  const MirrorRegion f = r->footprint();
  EXPECT_EQ(f.centre, cv::Point2d(320, 240));
  const double rlo = std::hypot(refHyperbolicPoint(m, 0, refElevation(59, 60, -40, 10, RowMapping::Equiangular)).x - 320, 0);
  const double rhi = std::hypot(refHyperbolicPoint(m, 0, refElevation(0, 60, -40, 10, RowMapping::Equiangular)).x - 320, 0);
  EXPECT_LE(f.innerRadius, rlo);
  EXPECT_GE(f.innerRadius, rlo - 2.01);
  EXPECT_GE(f.outerRadius, rhi);
  EXPECT_LE(f.outerRadius, rhi + 2.01);
}

// ------------------------------------------------------------ parameter files

TEST(PanoramaParams, FileStorageRoundTrip) {
  PanoramaParams p = makeParams(512, 77, -33.5, 12.25, RowMapping::Cylindrical, 271.5, false);
  p.fill = 42;
  p.interpolation = dpsym::Interpolation::Cubic;
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "panorama" << "{";
  p.write(fs);
  fs << "}";
  const std::string text = fs.releaseAndGetString();
  cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  PanoramaParams q;
  q.read(in["panorama"]);
  EXPECT_EQ(q.width, 512);
  EXPECT_EQ(q.height, 77);
  EXPECT_EQ(q.minElevation, -33.5);
  EXPECT_EQ(q.maxElevation, 12.25);
  EXPECT_EQ(q.rows, RowMapping::Cylindrical);
  EXPECT_EQ(q.azimuthOffset, 271.5);
  EXPECT_FALSE(q.flip);
  EXPECT_EQ(q.fill, 42);
  EXPECT_EQ(q.interpolation, dpsym::Interpolation::Cubic);
  EXPECT_NE(text.find("rows: cylindrical"), std::string::npos) << text;

  cv::FileStorage bad("%YAML:1.0\n---\np: { interpolation: lanczos }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  expectCvError([&] { q.read(bad["p"]); }, cv::Error::StsBadArg, "'nearest', 'linear', 'cubic'");
}

// ------------------------------------------------------------ bad input

TEST(PanoramaRemapper, BadInputIsAClearError) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 320, 240);
  const cv::Size size(640, 480);
  const PanoramaParams ok = makeParams(360, 60, -40, 20, RowMapping::Equiangular, 0, true);
  EXPECT_NO_THROW(PanoramaRemapper::create(m, size, ok));

  // centre outside the image
  expectCvError([&] { PanoramaRemapper::create(makeMirror(30, 40, 600, 640, 240), size, ok); },
                cv::Error::StsOutOfRange, "model centre");
  expectCvError([&] { PanoramaRemapper::create(makeMirror(30, 40, 600, 320, -1), size, ok); },
                cv::Error::StsOutOfRange, "outside the 640x480 image");
  expectCvError([&] { PanoramaRemapper::create(m, size, ok, makeRegion(700, 240, 0, 100)); },
                cv::Error::StsOutOfRange, "region centre");
  // zero or negative radii
  expectCvError([&] { PanoramaRemapper::create(m, size, ok, makeRegion(320, 240, 0, 0)); }, cv::Error::StsBadArg,
                "outer_radius");
  expectCvError([&] { PanoramaRemapper::create(m, size, ok, makeRegion(320, 240, -5, 100)); },
                cv::Error::StsBadArg, "inner_radius");
  PolarUnwrap pu;
  pu.centre = cv::Point2d(320, 240);
  pu.innerRadius = 10;
  pu.outerRadius = -100;
  expectCvError([&] { PanoramaRemapper::create(pu, size, ok); }, cv::Error::StsBadArg, "outer_radius");
  // sin(phi) >= xi over the whole elevation range
  const double limit = std::asin(m.xi()) / kDeg;
  expectCvError([&] { PanoramaRemapper::create(m, size, makeParams(360, 60, limit + 0.01, 89, RowMapping::Equiangular, 0, true)); },
                cv::Error::StsOutOfRange, "no elevation of");
  UnifiedModel u;  // xi = 0: nothing above the horizon
  u.xi = 0;
  expectCvError([&] { PanoramaRemapper::create(u, size, makeParams(360, 60, 0, 30, RowMapping::Equiangular, 0, true)); },
                cv::Error::StsOutOfRange, "sin(elevation) < xi");
  EXPECT_NO_THROW(PanoramaRemapper::create(u, size, makeParams(360, 60, -80, 30, RowMapping::Equiangular, 0, true)));
  // mismatched frame size and type
  auto r = PanoramaRemapper::create(m, size, ok);
  cv::Mat pano;
  expectCvError([&] { r->remap(cv::Mat(size.height, size.width + 1, CV_8UC1, cv::Scalar(0)), pano); },
                cv::Error::StsUnmatchedSizes, "frame is 641x480 but the remapper was built for 640x480");
  expectCvError([&] { r->remap(cv::Mat(size, CV_64FC1, cv::Scalar(0)), pano); }, cv::Error::StsUnsupportedFormat,
                "frame has depth");
  expectCvError([&] { r->remap(cv::Mat(), pano); }, cv::Error::StsBadArg, "frame is empty");
  // bad geometry
  expectCvError([&] { PanoramaRemapper::create(m, size, makeParams(0, 60, -40, 20, RowMapping::Equiangular, 0, true)); },
                cv::Error::StsOutOfRange, "width");
  expectCvError([&] { PanoramaRemapper::create(m, size, makeParams(360, 60, 20, 20, RowMapping::Equiangular, 0, true)); },
                cv::Error::StsBadArg, "smaller than max_elevation");
  expectCvError([&] { PanoramaRemapper::create(m, size, makeParams(360, 60, -90, 20, RowMapping::Cylindrical, 0, true)); },
                cv::Error::StsOutOfRange, "(-90, 90)");
  expectCvError([&] { PanoramaRemapper::create(m, cv::Size(0, 480), ok); }, cv::Error::StsBadSize, "image size");
  // a panorama that sees nothing of the image
  expectCvError([&] { PanoramaRemapper::create(makeMirror(30, 40, 600, 320, 240), size, ok, makeRegion(320, 240, 0, 5)); },
                cv::Error::StsBadArg, "no pixel of the 360x60 panorama");
  // points of an unsupported type
  std::vector<cv::Point3f> p3{cv::Point3f(1, 2, 3)};
  std::vector<cv::Point2f> out;
  expectCvError([&] { r->toImage(p3, out); }, cv::Error::StsUnsupportedFormat, "panorama_points");
}

}  // namespace
