// dpsym's unified model and panorama tables against OpenCV's own
// implementation of the model, cv::omnidir (opencv_contrib module ccalib,
// Debian libopencv-contrib-dev): projectPoints, undistortPoints and
// initUndistortRectifyMap with RECTIFY_CYLINDRICAL for the same (K, D, xi)
// and an equivalent output geometry.
//
// Test-only dependency: this executable links opencv_ccalib, the library
// itself uses only core + imgproc.
#include <gtest/gtest.h>

#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>

#include <dpsym/panorama.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using dpsym::PanoramaParams;
using dpsym::PanoramaRemapper;
using dpsym::RowMapping;
using dpsym::UnifiedModel;

const double kPi = 3.14159265358979323846;

// Draws in a fixed order (one statement each): C++ leaves the order of
// function arguments unspecified, and GCC evaluates them differently on
// x86_64 and aarch64, which would draw other models on each.
UnifiedModel randomModel(cv::RNG& rng, bool distorted) {
  const double f = rng.uniform(150.0, 450.0);
  const double fx = f * rng.uniform(0.97, 1.03);
  const double skew = rng.uniform(-1.5, 1.5);
  const double cx = rng.uniform(300.0, 340.0);
  const double fy = f * rng.uniform(0.97, 1.03);
  const double cy = rng.uniform(220.0, 260.0);
  UnifiedModel u;
  u.K = cv::Matx33d(fx, skew, cx, 0, fy, cy, 0, 0, 1);
  if (distorted) {
    const double k1 = rng.uniform(-0.3, 0.1);
    const double k2 = rng.uniform(-0.05, 0.1);
    const double p1 = rng.uniform(-0.004, 0.004);
    const double p2 = rng.uniform(-0.004, 0.004);
    u.D = cv::Vec4d(k1, k2, p1, p2);
  } else {
    u.D = cv::Vec4d(0, 0, 0, 0);
  }
  u.xi = rng.uniform(0.6, 1.6);
  return u;
}

cv::Point2d omnidirProject(const UnifiedModel& u, const cv::Vec3d& X) {
  std::vector<cv::Vec3d> in{X};
  std::vector<cv::Vec2d> out;
  cv::omnidir::projectPoints(in, out, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(u.K), u.xi, cv::Mat(u.D));
  return cv::Point2d(out[0][0], out[0][1]);
}

// The cv::omnidir "new camera matrix" P of RECTIFY_CYLINDRICAL that gives the
// dpsym geometry: omnidir maps the pixel (j, i) to theta = (j - cx)/fx, h =
// (i - cy)/fy and the direction (cos theta, sin theta, h). In dpsym's
// conventions (docs/omnidirectional.md) column j has image azimuth offset -+
// bearing, bearing = (j + 0.5) 2pi/W - pi, and row i has tan(elevation) =
// tan(max) - (i + 0.5)(tan(max) - tan(min))/H with direction z = -sin(elevation),
// i.e. h = -tan(elevation).
cv::Matx33d equivalentP(const PanoramaParams& p) {
  const double s = p.flip ? -1.0 : 1.0, W = p.width, off = p.azimuthOffset * kPi / 180;
  // theta(j) = off + s ((j + 0.5) 2pi/W - pi) = (j - cx) / fx
  const double fx = s * W / (2 * kPi);
  const double cx = -fx * (off + s * (kPi / W - kPi));
  // h(i) = (i + 0.5) dt - tan(max) = (i - cy) / fy
  const double hi = std::tan(p.maxElevation * kPi / 180), lo = std::tan(p.minElevation * kPi / 180);
  const double dt = (hi - lo) / p.height;
  const double fy = 1 / dt, cy = hi / dt - 0.5;
  return cv::Matx33d(fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

TEST(Omnidir, ProjectMatchesProjectPoints) {
  cv::RNG rng(51);
  for (int k = 0; k < 20; ++k) {
    const UnifiedModel u = randomModel(rng, k % 2 == 1);
    std::vector<cv::Vec3d> X;
    while (X.size() < 200) {
      const double x = rng.uniform(-3.0, 3.0);
      const double y = rng.uniform(-3.0, 3.0);
      const double z = rng.uniform(-3.0, 3.0);
      const cv::Vec3d v(x, y, z);
      if (u.visible(v)) X.push_back(v);
    }
    std::vector<cv::Vec2d> want;
    cv::omnidir::projectPoints(X, want, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(u.K), u.xi, cv::Mat(u.D));
    for (size_t i = 0; i < X.size(); ++i) {
      const cv::Point2d got = u.project(X[i]);
      EXPECT_NEAR(got.x, want[i][0], 1e-9 * (1 + std::abs(want[i][0]))) << "model " << k << " point " << i;
      EXPECT_NEAR(got.y, want[i][1], 1e-9 * (1 + std::abs(want[i][1]))) << "model " << k << " point " << i;
    }
  }
}

// dpsym's unproject is held to its own round trip (project after unproject
// lands on the pixel) tightly, and to cv::omnidir::undistortPoints only as
// closely as that function's own answer reprojects onto the pixel: its solver
// runs a fixed number of iterations and does not converge on strongly
// distorted models (seen on aarch64: 2e-3 px), so a fixed tolerance would
// test OpenCV's convergence, not dpsym.
TEST(Omnidir, UnprojectMatchesUndistortPoints) {
  cv::RNG rng(52);
  int compared = 0, roundTrips = 0;
  for (int k = 0; k < 20; ++k) {
    const UnifiedModel u = randomModel(rng, k % 2 == 1);
    std::vector<cv::Vec2d> px;
    for (int i = 0; i < 200; ++i) {
      const double x = rng.uniform(170.0, 470.0);
      const double y = rng.uniform(90.0, 390.0);
      px.emplace_back(x, y);
    }
    // OpenCV 4.6's undistortPoints lifts the point to the sphere and returns
    // its perspective projection (Xs/Zs, Ys/Zs) (later releases return
    // Xs/(Zs + xi)); it is defined for Zs > 0
    std::vector<cv::Vec2d> want;
    cv::omnidir::undistortPoints(px, want, cv::Mat(u.K), cv::Mat(u.D), cv::Mat(1, 1, CV_64F, cv::Scalar(u.xi)),
                                 cv::Mat::eye(3, 3, CV_64F));
    for (size_t i = 0; i < px.size(); ++i) {
      const cv::Point2d p(px[i][0], px[i][1]);
      const cv::Vec3d d = u.unproject(p);
      if (!std::isfinite(d[0])) continue;
      const double ownResidual = cv::norm(omnidirProject(u, d) - p);
      EXPECT_LT(ownResidual, 1e-6) << "model " << k << " point " << i;
      ++roundTrips;

      if (!std::isfinite(want[i][0])) continue;
      const cv::Vec3d s = d / cv::norm(d);
      if (s[2] < 0.2) continue;
      const cv::Vec3d w(want[i][0], want[i][1], 1.0);
      const double cvResidual = cv::norm(omnidirProject(u, w) - p);
      if (cvResidual > 1e-2) continue;  // far from converged: nothing to compare with
      // Both answers reproject within their residuals of p, so they are within
      // |J^-1| (own + cv residual) of each other in normalised coordinates,
      // J the Jacobian of the projection at OpenCV's answer (central differences).
      const double h = 1e-5;
      const cv::Point2d dx = (omnidirProject(u, w + cv::Vec3d(h, 0, 0)) - omnidirProject(u, w - cv::Vec3d(h, 0, 0))) / (2 * h);
      const cv::Point2d dy = (omnidirProject(u, w + cv::Vec3d(0, h, 0)) - omnidirProject(u, w - cv::Vec3d(0, h, 0))) / (2 * h);
      const cv::Matx22d J(dx.x, dy.x, dx.y, dy.y);
      const double invNorm = cv::norm(J.inv(), cv::NORM_L2);  // Frobenius >= spectral norm
      const double tol = 2 * invNorm * (ownResidual + cvResidual) + 1e-9 * (1 + cv::norm(w));
      EXPECT_NEAR(s[0] / s[2], want[i][0], tol) << "model " << k << " point " << i << " cv residual " << cvResidual;
      EXPECT_NEAR(s[1] / s[2], want[i][1], tol) << "model " << k << " point " << i << " cv residual " << cvResidual;
      ++compared;
    }
  }
  EXPECT_GT(roundTrips, 3000);
  EXPECT_GT(compared, 1000);
}

// The check: the remap tables equal initUndistortRectifyMap with
// RECTIFY_CYLINDRICAL to a small fraction of a pixel.
TEST(Omnidir, CylindricalTablesMatchInitUndistortRectifyMap) {
  cv::RNG rng(53);
  const cv::Size imageSize(640, 480);
  int compared = 0;
  for (int k = 0; k < 24; ++k) {
    const UnifiedModel u = randomModel(rng, k % 3 != 0);
    PanoramaParams p;
    p.width = 360 + 120 * (k % 4);
    p.height = 60 + 20 * (k % 3);
    p.minElevation = rng.uniform(-70.0, -30.0);
    p.maxElevation = rng.uniform(0.0, 30.0);
    p.rows = RowMapping::Cylindrical;
    p.azimuthOffset = rng.uniform(-360.0, 360.0);
    p.flip = k % 2 == 0;
    auto r = PanoramaRemapper::create(u, imageSize, p);
    cv::Mat mx, my;
    r->maps(mx, my);
    const cv::Mat valid = r->validMask();

    cv::Mat ox, oy;
    cv::omnidir::initUndistortRectifyMap(cv::Mat(u.K), cv::Mat(u.D), cv::Mat(1, 1, CV_64F, cv::Scalar(u.xi)),
                                         cv::Mat::eye(3, 3, CV_64F), cv::Mat(equivalentP(p)),
                                         cv::Size(p.width, p.height), CV_32FC1, ox, oy,
                                         cv::omnidir::RECTIFY_CYLINDRICAL);
    ASSERT_EQ(ox.size(), mx.size());
    double worst = 0;
    int n = 0, inside = 0;
    for (int i = 0; i < p.height; ++i)
      for (int j = 0; j < p.width; ++j) {
        const float x = ox.at<float>(i, j), y = oy.at<float>(i, j);
        const bool inImage = x >= -0.5f && x < 639.5f && y >= -0.5f && y < 479.5f;
        const double el = p.elevation(i) * kPi / 180;
        const bool visible = std::sin(el) < (u.xi <= 1 ? u.xi : 1 / u.xi);
        inside += visible && inImage;
        if (!valid.at<uchar>(i, j)) {
          // dpsym leaves out only what is off the image or not visible
          EXPECT_TRUE(!visible || !inImage) << "model " << k << " pixel " << j << "," << i << " omnidir " << x
                                            << "," << y;
          continue;
        }
        worst = std::max({worst, std::abs(double(mx.at<float>(i, j)) - x), std::abs(double(my.at<float>(i, j)) - y)});
        ++n;
      }
    EXPECT_LT(worst, 1e-3) << "model " << k << " K " << u.K << " D " << u.D << " xi " << u.xi;
    // coverage from the geometry of the drawn model, not a fixed share: every
    // visible pixel that omnidir maps into the image is valid in dpsym (and
    // most models show a large part of the panorama, see `compared` below)
    EXPECT_GE(n, inside) << "model " << k;
    EXPECT_GT(inside, 0) << "model " << k << " sees nothing of the image: a useless draw";
    compared += n;

    // the fixed-point tables: omnidir rounds from double, dpsym converts the
    // float tables; both are the same 1/32-pixel grid
    cv::Mat o1, o2, d1, d2;
    cv::omnidir::initUndistortRectifyMap(cv::Mat(u.K), cv::Mat(u.D), cv::Mat(1, 1, CV_64F, cv::Scalar(u.xi)),
                                         cv::Mat::eye(3, 3, CV_64F), cv::Mat(equivalentP(p)),
                                         cv::Size(p.width, p.height), CV_16SC2, o1, o2,
                                         cv::omnidir::RECTIFY_CYLINDRICAL);
    r->fixedMaps(d1, d2);
    int differ = 0;
    for (int i = 0; i < p.height; ++i)
      for (int j = 0; j < p.width; ++j) {
        if (!valid.at<uchar>(i, j)) continue;
        const cv::Vec2s a = o1.at<cv::Vec2s>(i, j), b = d1.at<cv::Vec2s>(i, j);
        const int fa = o2.at<ushort>(i, j), fb = d2.at<ushort>(i, j);
        const double ax = a[0] + (fa % 32) / 32.0, ay = a[1] + (fa / 32) / 32.0;
        const double bx = b[0] + (fb % 32) / 32.0, by = b[1] + (fb / 32) / 32.0;
        ASSERT_LE(std::max(std::abs(ax - bx), std::abs(ay - by)), 1 / 32.0 + 1e-9) << j << "," << i;
        differ += (a != b || fa != fb);
      }
    EXPECT_LT(differ, p.width * p.height / 100) << "model " << k;
  }
  EXPECT_GT(compared, 100000);
}

}  // namespace
