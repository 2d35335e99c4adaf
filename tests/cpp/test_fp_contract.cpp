// The DPS contract holds in a translation unit that the compiler is free to
// contract (a*b + c -> one fused multiply-add): this file is compiled with
// -ffp-contract=fast, plus -mfma on x86_64 (tests/meson.build builds it only
// where the CPU has FMA), as a consumer compiling the header with
// -march=native would, and as GCC does by default on aarch64.
//
// Three checks, so that the test can fail for the right reason:
//  1. contraction really happens in this file (else the test proves nothing);
//  2. on the inputs used, contraction changes the plain-loop reference's
//     answer (the inputs can tell a fused kernel from an unfused one);
//  3. dpsym's kernel, compiled here, still equals the reference compiled with
//     contraction off (reference_uncontracted.cpp), exactly.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <dpsym/symmetry.hpp>

#include "fp_contract_probe.hpp"
#include "reference_dps.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

namespace {

using dpsym::Border;
using dpsym::MaskType;
using dpsym::Orientation;
using dpsym::SymmetryParams;

__attribute__((noinline)) double contractedMulAdd(double a, double b, double c) { return a * b + c; }

TEST(FpContract, ThisFileIsCompiledWithContraction) {
  // (1 + 2^-27)^2 - 1 = 2^-26 + 2^-54 exactly; rounding the product first loses 2^-54
  volatile double a = 1.0 + std::ldexp(1.0, -27), c = -1.0;
  EXPECT_EQ(dpsym_test::uncontractedMulAdd(a, a, c), std::ldexp(1.0, -26));
  EXPECT_EQ(contractedMulAdd(a, a, c), std::ldexp(1.0, -26) + std::ldexp(1.0, -54))
      << "this file is not compiled with fused multiply-add: the test below proves nothing";
}

struct Case {
  cv::Mat image;
  SymmetryParams params;
  std::string what;
};

// Random rows with non-dyadic weights and thresholds, small integer or float
// pixels: products like 0.7 * 3 are inexact, so fused and unfused sums differ
// in the last bit, and the many equal-cost paths of small integer images turn
// that into different ties.
std::vector<Case> cases() {
  std::vector<Case> out;
  cv::RNG rng(20261216);
  const double weights[] = {0.3, 0.7, 1.1, 0.1, 1.0 / 3.0};
  const MaskType masks[] = {MaskType::None, MaskType::Band, MaskType::Sector};
  for (int run = 0; run < 300; ++run) {
    const int rows = rng.uniform(1, 4);
    const int cols = rng.uniform(8, 40);
    const int type = run % 3 == 0 ? CV_32FC1 : (run % 3 == 1 ? CV_8UC1 : CV_8UC3);
    cv::Mat img(rows, cols, type);
    if (type == CV_32FC1) {
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) img.at<float>(y, x) = static_cast<float>(rng.uniform(0.0, 6.0));
    } else {
      rng.fill(img, cv::RNG::UNIFORM, 0, 6);
    }
    SymmetryParams p;
    p.w1 = weights[rng.uniform(0, 5)];
    p.w2 = weights[rng.uniform(0, 5)];
    p.w3 = weights[rng.uniform(0, 5)];
    p.threshold = rng.uniform(0.5, 12.0);
    p.mask = masks[rng.uniform(0, 3)];
    p.band = rng.uniform(0, 4);
    p.sector = 0.3 + 0.1 * rng.uniform(0, 5);
    p.maxRadius = rng.uniform(2, 20);
    p.border = rng.uniform(0, 2) ? Border::Wrap : Border::Clip;
    p.orientation = Orientation::Vertical;
    out.push_back({img, p, "run " + std::to_string(run)});
  }
  return out;
}

int countDifferences(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a != b); }

TEST(FpContract, InputsDistinguishFusedFromUnfusedArithmetic) {
  int differing = 0;
  for (const Case& c : cases()) {
    cv::Mat S0, PL0, PR0, cost0, S1, PL1, PR1, cost1;
    dpsym_test::uncontractedReference(c.image, c.params, S0, PL0, PR0, cost0);
    dpsym_test::refSymmetry(c.image, c.params, S1, PL1, PR1, cost1);  // contracted here
    differing += countDifferences(PL0, PL1) + countDifferences(PR0, PR1) > 0;
  }
  EXPECT_GT(differing, 0) << "contraction changed no reference result: the inputs are too weak";
}

TEST(FpContract, KernelCompiledWithContractionMatchesUncontractedReference) {
  for (const char* kernel : {"scalar", "auto"})  // the reference kernel and the lockstep one
  for (const Case& c : cases()) {
    setenv("DPSYM_KERNEL", kernel, 1);
    SCOPED_TRACE(c.what + " kernel " + kernel);
    cv::Mat S0, PL0, PR0, cost0;
    dpsym_test::uncontractedReference(c.image, c.params, S0, PL0, PR0, cost0);
    cv::Mat S, PL, PR, cost;
    dpsym::computeSymmetry(c.image, S, c.params, PL, PR, cost);
    cv::Mat PL32, PR32, cost32;
    PL.convertTo(PL32, CV_32S);
    PR.convertTo(PR32, CV_32S);
    cost0.convertTo(cost32, CV_32F);
    ASSERT_EQ(countDifferences(PL32, PL0), 0);
    ASSERT_EQ(countDifferences(PR32, PR0), 0);
    ASSERT_EQ(countDifferences(cost, cost32), 0);
  }
  unsetenv("DPSYM_KERNEL");
}

}  // namespace
