// What test_fp_contract.cpp needs from a translation unit compiled with
// contraction off (reference_uncontracted.cpp, -ffp-contract=off). Test-only.
#pragma once

#include <dpsym/symmetry.hpp>

#include <opencv2/core.hpp>

namespace dpsym_test {

// a * b + c with the product rounded first (two roundings).
double uncontractedMulAdd(double a, double b, double c);

// The plain-loop reference of reference_dps.hpp, every operation rounded on
// its own: the contract. S, PL, PR CV_32SC1, cost CV_64FC1.
void uncontractedReference(const cv::Mat& src, const dpsym::SymmetryParams& p, cv::Mat& S, cv::Mat& PL,
                           cv::Mat& PR, cv::Mat& cost);

}  // namespace dpsym_test
