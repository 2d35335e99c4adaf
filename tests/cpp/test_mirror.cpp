// Unit tests of the catadioptric models (spec/DPS.md section 6): the
// hyperboloid's world-point formula against the unified model with the
// converted (xi, gamma), the unified model against the Mei projection written
// out here, the inverse, the mirror region, parameter files and bad input.
//
// References are written from the spec and from the model's definition in
// this file; nothing expected is produced by the code under test.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/mirror.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "omni_test_util.hpp"

namespace {

using dpsym_test::expectCvError;
using dpsym_test::makeMirror;

using dpsym::HyperbolicMirror;
using dpsym::MirrorModel;
using dpsym::MirrorModelType;
using dpsym::MirrorRegion;
using dpsym::PolarUnwrap;
using dpsym::UnifiedModel;

const double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

UnifiedModel makeUnified(double fx, double fy, double s, double cx, double cy, cv::Vec4d D, double xi) {
  UnifiedModel u;
  u.K = cv::Matx33d(fx, s, cx, 0, fy, cy, 0, 0, 1);
  u.D = D;
  u.xi = xi;
  return u;
}

// Spec section 6, verbatim: x = X f (b^2 - c^2) / ((b^2 + c^2)(Z - c) - 2bc sqrt(X^2 + Y^2 + (Z - c)^2)).
cv::Point2d specWorldPoint(double a, double b, double f, double u0, double v0, double X, double Y, double Z) {
  const double c = std::sqrt(a * a + b * b);
  const double den = (b * b + c * c) * (Z - c) - 2 * b * c * std::sqrt(X * X + Y * Y + (Z - c) * (Z - c));
  return {u0 + X * f * (b * b - c * c) / den, v0 + Y * f * (b * b - c * c) / den};
}

// The Mei / cv::omnidir projection of a direction, written out.
cv::Point2d meiProject(const UnifiedModel& u, cv::Vec3d X) {
  const double n = std::sqrt(X[0] * X[0] + X[1] * X[1] + X[2] * X[2]);
  const double xs = X[0] / n, ys = X[1] / n, zs = X[2] / n;
  const double mx = xs / (zs + u.xi), my = ys / (zs + u.xi);
  const double k1 = u.D[0], k2 = u.D[1], p1 = u.D[2], p2 = u.D[3];
  const double r2 = mx * mx + my * my;
  const double radial = 1 + k1 * r2 + k2 * r2 * r2;
  const double dx = mx * radial + 2 * p1 * mx * my + p2 * (r2 + 2 * mx * mx);
  const double dy = my * radial + p1 * (r2 + 2 * my * my) + 2 * p2 * mx * my;
  return {u.K(0, 0) * dx + u.K(0, 1) * dy + u.K(0, 2), u.K(1, 1) * dy + u.K(1, 2)};
}

// ------------------------------------------------------------ hyperboloid

TEST(HyperbolicMirror, XiGammaAreTheSpecExpressions) {
  for (auto [a, b, f] : {std::tuple{30.0, 40.0, 600.0}, {28.1, 23.4, 410.0}, {10.0, 90.0, 1000.0}}) {
    const HyperbolicMirror m = makeMirror(a, b, f, 100, 80);
    const double c = std::sqrt(a * a + b * b);
    EXPECT_NEAR(m.c(), c, 1e-12);
    EXPECT_NEAR(m.xi(), 2 * b * c / (b * b + c * c), 1e-15);
    EXPECT_NEAR(m.gamma(), f * a * a / (b * b + c * c), 1e-12);
    EXPECT_GT(m.xi(), 0.0);
    EXPECT_LT(m.xi(), 1.0);
  }
}

TEST(HyperbolicMirror, ProjectIsTheSpecFormula) {
  cv::RNG rng(11);
  for (int i = 0; i < 2000; ++i) {
    const double a = rng.uniform(5.0, 60.0), b = rng.uniform(5.0, 60.0), f = rng.uniform(100.0, 1500.0);
    const double u0 = rng.uniform(50.0, 600.0), v0 = rng.uniform(50.0, 400.0);
    const HyperbolicMirror m = makeMirror(a, b, f, u0, v0);
    // world points around the mirror, seen from the focus below asin(xi) - 2 degrees
    const double c = m.c(), dist = rng.uniform(50.0, 5000.0), theta = rng.uniform(-kPi, kPi);
    const double phi = rng.uniform(-85.0, std::asin(m.xi()) * 180 / kPi - 2) * kPi / 180;
    const cv::Vec3d P(dist * std::cos(phi) * std::cos(theta), dist * std::cos(phi) * std::sin(theta),
                      c + dist * std::sin(phi));
    const cv::Point2d want = specWorldPoint(a, b, f, m.centre.x, m.centre.y, P[0], P[1], P[2]);
    const cv::Point2d got = m.project(P);
    EXPECT_NEAR(got.x, want.x, 1e-9 * (1 + std::abs(want.x))) << "i=" << i;
    EXPECT_NEAR(got.y, want.y, 1e-9 * (1 + std::abs(want.y))) << "i=" << i;
  }
}

// The check: the world-point formula and the unified model with the
// converted (xi, gamma) agree on random world points.
TEST(HyperbolicMirror, SpecFormulaEqualsUnifiedModelWithConvertedXiGamma) {
  cv::RNG rng(12);
  int compared = 0;
  for (int i = 0; i < 5000; ++i) {
    const double a = rng.uniform(5.0, 60.0), b = rng.uniform(5.0, 60.0), f = rng.uniform(100.0, 1500.0);
    const double u0 = rng.uniform(100.0, 500.0), v0 = rng.uniform(100.0, 400.0);
    const HyperbolicMirror m = makeMirror(a, b, f, u0, v0);
    const double c = std::sqrt(a * a + b * b);
    const double X = rng.uniform(-3000.0, 3000.0), Y = rng.uniform(-3000.0, 3000.0), Z = rng.uniform(-3000.0, 3000.0);
    const cv::Vec3d P(X, Y, Z);
    const double Zc = P[2] - c, dist = std::sqrt(P[0] * P[0] + P[1] * P[1] + Zc * Zc);
    const double xi = 2 * b * c / (b * b + c * c);
    if (Zc / dist > xi - 0.01) continue;  // not visible (or nearly at infinity)
    const cv::Point2d want = specWorldPoint(a, b, f, u0, v0, P[0], P[1], P[2]);
    const UnifiedModel u = dpsym::toUnified(m);
    EXPECT_NEAR(u.xi, xi, 1e-15);
    EXPECT_NEAR(u.K(0, 0), f * a * a / (b * b + c * c), 1e-12);
    // The direction from the mirror focus, in the unified frame (z = -Z).
    const cv::Point2d got = u.project(cv::Vec3d(P[0], P[1], -Zc));
    // The same through (theta, phi), the remapper's path.
    const cv::Point2d got2 = u.projectAngles(std::atan2(P[1], P[0]), std::atan2(Zc, std::hypot(P[0], P[1])));
    const double tol = 1e-8 * (1 + std::abs(want.x) + std::abs(want.y));
    EXPECT_NEAR(got.x, want.x, tol) << "i=" << i;
    EXPECT_NEAR(got.y, want.y, tol) << "i=" << i;
    EXPECT_NEAR(got2.x, want.x, tol) << "i=" << i;
    EXPECT_NEAR(got2.y, want.y, tol) << "i=" << i;
    ++compared;
  }
  EXPECT_GT(compared, 1000);
}

TEST(HyperbolicMirror, ImageRadiusIsGammaCosPhiOverXiMinusSinPhi) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 320, 240);
  const UnifiedModel u = dpsym::toUnified(m);
  const double xi = m.xi(), gamma = m.gamma();
  for (double phiDeg = -89; phiDeg < std::asin(xi) * 180 / kPi - 1; phiDeg += 3.7)
    for (double thetaDeg = -180; thetaDeg < 180; thetaDeg += 17.3) {
      const double phi = phiDeg * kPi / 180, theta = thetaDeg * kPi / 180;
      const double rho = gamma * std::cos(phi) / (xi - std::sin(phi));
      const cv::Point2d p = u.projectAngles(theta, phi);
      EXPECT_NEAR(p.x, 320 + rho * std::cos(theta), 1e-8 * (1 + rho)) << phiDeg << " " << thetaDeg;
      EXPECT_NEAR(p.y, 240 + rho * std::sin(theta), 1e-8 * (1 + rho)) << phiDeg << " " << thetaDeg;
    }
}

TEST(HyperbolicMirror, InvisibleWhereSinPhiAtLeastXi) {
  const HyperbolicMirror m = makeMirror(30, 40, 600, 320, 240);
  const double limit = std::asin(m.xi());
  const UnifiedModel u = dpsym::toUnified(m);
  EXPECT_TRUE(std::isnan(u.projectAngles(0.3, limit + 1e-9).x));
  EXPECT_TRUE(std::isnan(u.projectAngles(0.3, kPi / 2).y));
  EXPECT_TRUE(std::isfinite(u.projectAngles(0.3, limit - 1e-3).x));
  const double c = m.c();
  EXPECT_TRUE(std::isnan(m.project(cv::Vec3d(0, 0, c + 100)).x));  // straight up from the focus
  EXPECT_TRUE(std::isnan(m.project(cv::Vec3d(0, 0, c)).x));        // the focus itself
}

// ------------------------------------------------------------ unified model

TEST(UnifiedModel, ProjectIsTheMeiModel) {
  cv::RNG rng(21);
  for (int i = 0; i < 3000; ++i) {
    // one draw per statement: argument order is unspecified (and differs
    // between GCC on x86_64 and aarch64)
    const double fx = rng.uniform(100.0, 800.0), fy = rng.uniform(100.0, 800.0), skew = rng.uniform(-2.0, 2.0);
    const double cx = rng.uniform(200.0, 400.0), cy = rng.uniform(150.0, 300.0);
    const double k1 = rng.uniform(-0.3, 0.3), k2 = rng.uniform(-0.1, 0.1);
    const double p1 = rng.uniform(-0.01, 0.01), p2 = rng.uniform(-0.01, 0.01);
    const double xi = rng.uniform(0.0, 2.0);
    const UnifiedModel u = makeUnified(fx, fy, skew, cx, cy, cv::Vec4d(k1, k2, p1, p2), xi);
    const double X0 = rng.uniform(-5.0, 5.0), X1 = rng.uniform(-5.0, 5.0), X2 = rng.uniform(-5.0, 5.0);
    const cv::Vec3d X(X0, X1, X2);
    // visible: sin(phi) = -zs < xi, and before the fold zs = -1/xi when xi > 1
    const double zs = X[2] / cv::norm(X), limit = u.xi <= 1 ? u.xi : 1 / u.xi;
    if (-zs > limit - 0.05) {
      if (-zs >= limit) {
        EXPECT_FALSE(u.visible(X));
        EXPECT_TRUE(std::isnan(u.project(X).x));
      }
      continue;
    }
    EXPECT_TRUE(u.visible(X));
    const cv::Point2d want = meiProject(u, X), got = u.project(X);
    EXPECT_NEAR(got.x, want.x, 1e-9 * (1 + std::abs(want.x))) << "i=" << i;
    EXPECT_NEAR(got.y, want.y, 1e-9 * (1 + std::abs(want.y))) << "i=" << i;
  }
}

TEST(UnifiedModel, DirectionConvention) {
  // elevation up = away from the camera = -z; azimuth from +x towards +y
  const cv::Vec3d up = dpsym::directionFromAngles(0.0, kPi / 2);
  EXPECT_NEAR(up[2], -1.0, 1e-15);
  const cv::Vec3d d = dpsym::directionFromAngles(kPi / 2, 0.0);
  EXPECT_NEAR(d[0], 0.0, 1e-15);
  EXPECT_NEAR(d[1], 1.0, 1e-15);
  EXPECT_NEAR(d[2], 0.0, 1e-15);
  const auto [theta, phi] = dpsym::anglesFromDirection(cv::Vec3d(-1, -1, -std::sqrt(2.0)));
  EXPECT_NEAR(theta, -3 * kPi / 4, 1e-15);
  EXPECT_NEAR(phi, kPi / 4, 1e-15);
}

TEST(UnifiedModel, UnprojectInvertsProject) {
  cv::RNG rng(22);
  for (int i = 0; i < 3000; ++i) {
    const bool distorted = i % 2 == 1;
    const double fx = rng.uniform(150.0, 400.0), fy = rng.uniform(150.0, 400.0), skew = rng.uniform(-1.0, 1.0);
    cv::Vec4d D(0, 0, 0, 0);
    if (distorted) {
      const double k1 = rng.uniform(-0.2, 0.2), k2 = rng.uniform(-0.05, 0.05);
      const double p1 = rng.uniform(-0.005, 0.005), p2 = rng.uniform(-0.005, 0.005);
      D = cv::Vec4d(k1, k2, p1, p2);
    }
    const double xi = rng.uniform(0.3, 1.6);
    const UnifiedModel u = makeUnified(fx, fy, skew, 320, 240, D, xi);
    // directions whose normalised image radius stays moderate (|m| <= 1.2)
    const double theta = rng.uniform(-kPi, kPi);
    const double phi = rng.uniform(-kPi / 2 + 0.01, std::asin(u.xi <= 1 ? u.xi : 1 / u.xi) - 0.01);
    const double rn = std::cos(phi) / (u.xi - std::sin(phi));
    if (rn > 1.2) continue;
    // the radial distortion r (1 + k1 r^2 + k2 r^4) must still grow up to rn:
    // beyond its fold the inverse is not unique
    bool monotonic = true;
    for (double r = 0; r <= rn; r += rn / 50)
      monotonic = monotonic && 1 + 3 * u.D[0] * r * r + 5 * u.D[1] * r * r * r * r > 0.3;
    if (!monotonic) continue;
    const cv::Vec3d dir = dpsym::directionFromAngles(theta, phi);
    const cv::Vec3d back = u.unproject(u.project(dir));
    ASSERT_TRUE(std::isfinite(back[0])) << "i=" << i;
    const cv::Vec3d unit = back / cv::norm(back);
    EXPECT_LT(cv::norm(unit - dir), 1e-9) << "i=" << i << " dir " << dir << " back " << unit;
  }
}

TEST(UnifiedModel, UnprojectOutsideTheImageOfTheSphereIsNaN) {
  // xi > 1: the sphere's image is bounded by |m|^2 < 1/(xi^2 - 1)
  const UnifiedModel u = makeUnified(100, 100, 0, 0, 0, cv::Vec4d(0, 0, 0, 0), 2.0);
  const double mmax = 1 / std::sqrt(3.0);
  EXPECT_TRUE(std::isfinite(u.unproject(cv::Point2d(100 * mmax * 0.99, 0))[0]));
  EXPECT_TRUE(std::isnan(u.unproject(cv::Point2d(100 * mmax * 1.01, 0))[0]));
  const auto [theta, phi] = u.unprojectAngles(cv::Point2d(100 * mmax * 1.01, 0));
  EXPECT_TRUE(std::isnan(theta));
  EXPECT_TRUE(std::isnan(phi));
}

// Strong barrel distortion: r (1 + k1 r^2 + k2 r^4) grows up to r* and falls
// after it, so distorted radii past its maximum are the image of no direction
// on the invertible part (they are reached again only far outside, on a
// branch no calibration describes): NaN there, not a wrong direction.
TEST(UnifiedModel, UnprojectPastTheDistortionMaximumIsNaN) {
  const double k1 = -0.28, k2 = 0.025;
  const UnifiedModel u = makeUnified(200, 200, 0, 320, 240, cv::Vec4d(k1, k2, 0, 0), 0.75);
  // d/dr = 1 + 3 k1 r^2 + 5 k2 r^4 = 0 at the smaller root in r^2
  const double s = (-3 * k1 - std::sqrt(9 * k1 * k1 - 20 * k2)) / (10 * k2), r = std::sqrt(s);
  const double rdMax = r * (1 + k1 * s + k2 * s * s);
  for (double angle : {0.0, 1.0, 2.5, -2.0}) {
    const cv::Point2d dirn(std::cos(angle), std::sin(angle));
    const cv::Point2d inside = cv::Point2d(320, 240) + 200 * 0.99 * rdMax * dirn;
    const cv::Vec3d d = u.unproject(inside);
    ASSERT_TRUE(std::isfinite(d[0])) << angle;
    EXPECT_LT(cv::norm(u.project(d) - inside), 1e-6) << angle;
    for (double past : {1.01, 1.1, 1.5}) {
      const cv::Point2d p = cv::Point2d(320, 240) + 200 * past * rdMax * dirn;
      EXPECT_TRUE(std::isnan(u.unproject(p)[0])) << angle << " " << past << " " << u.unproject(p);
    }
  }
  // the outer branch: a radius that the distortion reaches again past its
  // minimum (r (1 + k1 r^2 + k2 r^4) at r = 3) is not returned either
  const double far = 3 * (1 + k1 * 9 + k2 * 81);
  ASSERT_GT(far, rdMax);
  EXPECT_TRUE(std::isnan(u.unproject(cv::Point2d(320 + 200 * far, 240))[0]));
}

// ------------------------------------------------------------ region, polar

TEST(MirrorRegion, MaskAndContainsAreTheAnnulus) {
  MirrorRegion r;
  r.centre = cv::Point2d(20.3, 15.8);
  r.innerRadius = 4.5;
  r.outerRadius = 12.25;
  const cv::Mat m = r.mask(cv::Size(41, 33));
  ASSERT_EQ(m.type(), CV_8UC1);
  ASSERT_EQ(m.size(), cv::Size(41, 33));
  int inside = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const double d2 = (x - 20.3) * (x - 20.3) + (y - 15.8) * (y - 15.8);
      const bool in = d2 >= 4.5 * 4.5 && d2 <= 12.25 * 12.25;
      EXPECT_EQ(m.at<uchar>(y, x), in ? 255 : 0) << x << "," << y;
      EXPECT_EQ(r.contains(cv::Point2d(x, y)), in);
      inside += in;
    }
  EXPECT_NEAR(inside, kPi * (12.25 * 12.25 - 4.5 * 4.5), 25);
}

TEST(MirrorRegion, BadRadiiAndCentre) {
  MirrorRegion r;
  r.centre = cv::Point2d(10, 10);
  r.innerRadius = 0;
  r.outerRadius = 0;
  expectCvError([&] { r.validate(); }, cv::Error::StsBadArg, "outer_radius");
  r.outerRadius = -5;
  expectCvError([&] { r.validate(); }, cv::Error::StsBadArg, "outer_radius");
  r.outerRadius = 5;
  r.innerRadius = -1;
  expectCvError([&] { r.validate(); }, cv::Error::StsBadArg, "inner_radius");
  r.innerRadius = 5;
  expectCvError([&] { r.validate(); }, cv::Error::StsBadArg, "larger than inner_radius");
  r.innerRadius = 0;
  r.outerRadius = kNaN;
  expectCvError([&] { r.validate(); }, cv::Error::StsBadArg, "outer_radius");
  r.outerRadius = 5;
  EXPECT_NO_THROW(r.validate(cv::Size(20, 20)));
  r.centre = cv::Point2d(20, 10);  // x must be < width
  expectCvError([&] { r.validate(cv::Size(20, 20)); }, cv::Error::StsOutOfRange, "outside the 20x20 image");
  r.centre = cv::Point2d(10, -0.5);
  expectCvError([&] { r.validate(cv::Size(20, 20)); }, cv::Error::StsOutOfRange, "region centre");
}

TEST(PolarUnwrap, ValidateAndRegion) {
  PolarUnwrap p;
  p.centre = cv::Point2d(5, 6);
  p.innerRadius = 2;
  p.outerRadius = 9;
  EXPECT_NO_THROW(p.validate());
  const MirrorRegion r = p.region();
  EXPECT_EQ(r.centre, cv::Point2d(5, 6));
  EXPECT_EQ(r.innerRadius, 2);
  EXPECT_EQ(r.outerRadius, 9);
  const PolarUnwrap q = PolarUnwrap::fromRegion(r);
  EXPECT_EQ(q.outerRadius, 9);
  p.outerRadius = 0;
  expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "outer_radius");
  p.outerRadius = 2;
  expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "larger than inner_radius");
  p.innerRadius = -0.1;
  expectCvError([&] { p.validate(); }, cv::Error::StsBadArg, "inner_radius");
}

// ------------------------------------------------------------ bad models

TEST(Models, BadParametersNameTheField) {
  HyperbolicMirror h = makeMirror(30, 40, 600, 320, 240);
  EXPECT_NO_THROW(h.validate());
  h.a = 0;
  expectCvError([&] { h.validate(); }, cv::Error::StsBadArg, "a must be");
  h.a = 30;
  h.b = -1;
  expectCvError([&] { h.validate(); }, cv::Error::StsBadArg, "b must be");
  h.b = 40;
  h.f = kNaN;
  expectCvError([&] { h.validate(); }, cv::Error::StsBadArg, "f must be");
  h.f = 600;
  h.centre.x = std::numeric_limits<double>::infinity();
  expectCvError([&] { h.validate(); }, cv::Error::StsBadArg, "u0");

  UnifiedModel u = makeUnified(300, 300, 0, 320, 240, cv::Vec4d(0, 0, 0, 0), 0.9);
  EXPECT_NO_THROW(u.validate());
  u.xi = -0.1;
  expectCvError([&] { u.validate(); }, cv::Error::StsBadArg, "xi");
  u.xi = 0.9;
  u.K(0, 0) = 0;
  expectCvError([&] { u.validate(); }, cv::Error::StsBadArg, "fx");
  u.K(0, 0) = 300;
  u.K(2, 2) = 2;
  expectCvError([&] { u.validate(); }, cv::Error::StsBadArg, "0 0 1");
  u.K(2, 2) = 1;
  u.D[1] = kNaN;
  expectCvError([&] { u.validate(); }, cv::Error::StsBadArg, "D[1]");

  MirrorModel m = PolarUnwrap();
  m.polar.outerRadius = -3;
  expectCvError([&] { m.validate(); }, cv::Error::StsBadArg, "outer_radius");
}

// ------------------------------------------------------------ parameter files

TEST(Models, FileStorageRoundTrip) {
  MirrorModel h = makeMirror(31.5, 42.25, 612.5, 319.5, 241.25);
  MirrorModel u = makeUnified(301.5, 299.25, 0.5, 322.5, 238.75, cv::Vec4d(-0.25, 0.125, 0.001, -0.002), 0.875);
  PolarUnwrap pu;
  pu.centre = cv::Point2d(300.5, 200.25);
  pu.innerRadius = 41.5;
  pu.outerRadius = 222.75;
  MirrorModel p = pu;
  for (const MirrorModel& m : {h, u, p}) {
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "model" << "{";
    m.write(fs);
    fs << "}";
    const std::string text = fs.releaseAndGetString();
    cv::FileStorage in(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    MirrorModel back;  // default: unified
    back.read(in["model"]);
    ASSERT_EQ(back.type, m.type) << text;
    EXPECT_EQ(back.hyperbolic.a, m.hyperbolic.a);
    switch (m.type) {
      case MirrorModelType::Hyperbolic:
        EXPECT_EQ(back.hyperbolic.a, 31.5);
        EXPECT_EQ(back.hyperbolic.b, 42.25);
        EXPECT_EQ(back.hyperbolic.f, 612.5);
        EXPECT_EQ(back.hyperbolic.centre, cv::Point2d(319.5, 241.25));
        break;
      case MirrorModelType::Unified:
        EXPECT_EQ(cv::norm(cv::Mat(back.unified.K), cv::Mat(m.unified.K), cv::NORM_INF), 0.0) << text;
        EXPECT_EQ(back.unified.D, cv::Vec4d(-0.25, 0.125, 0.001, -0.002)) << text;
        EXPECT_EQ(back.unified.xi, 0.875);
        break;
      case MirrorModelType::Polar:
        EXPECT_EQ(back.polar.centre, cv::Point2d(300.5, 200.25));
        EXPECT_EQ(back.polar.innerRadius, 41.5);
        EXPECT_EQ(back.polar.outerRadius, 222.75);
        break;
    }
  }
}

// A file in the layout of OpenCV's omni_calibration sample (xi written as a
// number; cv::omnidir::calibrate's own xi output is a 1x1 matrix).
TEST(UnifiedModel, ReadsTheOmniCalibrationSampleLayout) {
  const std::string text =
      "%YAML:1.0\n---\n"
      "calibration_time: \"now\"\n"
      "flags: 0\n"
      "camera_matrix: !!opencv-matrix\n"
      "   rows: 3\n   cols: 3\n   dt: d\n"
      "   data: [ 1.1e+03, 1.5, 6.4e+02, 0., 1.2e+03, 4.8e+02, 0., 0., 1. ]\n"
      "distortion_coefficients: !!opencv-matrix\n"
      "   rows: 1\n   cols: 4\n   dt: d\n"
      "   data: [ -0.35, 0.12, 1.e-3, -2.e-3 ]\n"
      "xi: 1.75\n"
      "rms: 0.3\n";
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  UnifiedModel u;
  u.read(fs.root());
  EXPECT_EQ(u.K(0, 0), 1100);
  EXPECT_EQ(u.K(0, 1), 1.5);
  EXPECT_EQ(u.K(0, 2), 640);
  EXPECT_EQ(u.K(1, 1), 1200);
  EXPECT_EQ(u.K(1, 2), 480);
  EXPECT_EQ(u.D, cv::Vec4d(-0.35, 0.12, 1e-3, -2e-3));
  EXPECT_EQ(u.xi, 1.75);
  EXPECT_NO_THROW(u.validate());

  const std::string matrixXi =
      "%YAML:1.0\n---\n"
      "xi: !!opencv-matrix\n   rows: 1\n   cols: 1\n   dt: d\n   data: [ 0.625 ]\n";
  cv::FileStorage fs2(matrixXi, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  u.read(fs2.root());
  EXPECT_EQ(u.xi, 0.625);
  EXPECT_EQ(u.K(0, 0), 1100);  // absent keys keep their values
}

TEST(Models, UnknownModelTypeIsAnError) {
  cv::FileStorage fs("%YAML:1.0\n---\nmodel: { type: parabolic }\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  MirrorModel m;
  expectCvError([&] { m.read(fs["model"]); }, cv::Error::StsBadArg, "'hyperbolic', 'unified', 'polar'");
}

}  // namespace
