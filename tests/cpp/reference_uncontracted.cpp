// The DPS reference compiled with -ffp-contract=off (tests/meson.build), in
// a namespace of its own so that its inline functions stay apart from the
// copy test_fp_contract.cpp compiles with contraction on. Test-only.
#define DPSYM_TEST_REF_NS dpsym_test_uncontracted
#include "reference_dps.hpp"

#include "fp_contract_probe.hpp"

namespace dpsym_test {

double uncontractedMulAdd(double a, double b, double c) { return a * b + c; }

void uncontractedReference(const cv::Mat& src, const dpsym::SymmetryParams& p, cv::Mat& S, cv::Mat& PL,
                           cv::Mat& PR, cv::Mat& cost) {
  dpsym_test_uncontracted::refSymmetry(src, p, S, PL, PR, cost);
}

}  // namespace dpsym_test
