// libFuzzer: computeSymmetry on arbitrary bytes as images of random shapes,
// types and parameters. A cv::Exception is a refusal (fine); anything else
// (a crash, ASan or UBSan report, another exception) is a finding, and so is
// a result of the kernel that runs (DPSYM_KERNEL, else the widest) that
// differs by one bit from the scalar reference kernel's.
#include <dpsym/dpsym.hpp>

#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_input.hpp"

namespace {

struct Result {
    cv::Mat S, PL, PR, cost;
};

bool sameBits(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return false;
    for (int y = 0; y < a.rows; ++y)
        if (std::memcmp(a.ptr(y), b.ptr(y), a.cols * a.elemSize())) return false;
    return true;
}

// computeSymmetry with the scalar reference kernel, DPSYM_KERNEL restored after.
Result scalarReference(const cv::Mat& img, const dpsym::SymmetryParams& p) {
    const char* const original = std::getenv("DPSYM_KERNEL");
    const bool had = original != nullptr;
    const std::string kept = had ? original : "";
    Result r;
    setenv("DPSYM_KERNEL", "scalar", 1);
    dpsym::computeSymmetry(img, r.S, p, r.PL, r.PR, r.cost);
    if (had) setenv("DPSYM_KERNEL", kept.c_str(), 1);
    else unsetenv("DPSYM_KERNEL");
    return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FuzzInput in{data, size};
    const int rows = in.range(0, 6), cols = in.range(0, 80), cn = in.range(1, 4);
    const int depth = fuzzDepth(in);
    dpsym::SymmetryParams p;
    p.threshold = in.number(2000);
    p.w1 = in.number(4);
    p.w2 = in.number(4);
    p.w3 = in.number(4);
    p.mask = static_cast<dpsym::MaskType>(in.range(0, 4));
    p.band = in.range(-1, 40);
    p.sector = in.number(2);
    p.maxRadius = in.range(-1, 48);
    p.border = static_cast<dpsym::Border>(in.range(0, 1));
    p.orientation = static_cast<dpsym::Orientation>(in.range(0, 1));
    if (p.mask == dpsym::MaskType::Custom && p.maxRadius >= 0) {
        const int side = p.maxRadius + in.range(0, 2);
        p.customMask = in.image(side, side, CV_8UC1);
    }
    const cv::Mat img = in.image(rows, cols, CV_MAKETYPE(depth, cn));
    // the matching costs (docs/costs.md) from the bytes after the pixels, so
    // inputs that end with the pixels keep the absolute cost and defaults;
    // a zero byte keeps a field's default
    p.cost = static_cast<dpsym::MatchingCost>(in.range(0, 3));
    p.censusRadius = 1 + in.range(0, 3);  // 4: refused
    p.endAtSaturation = in.byte() & 1;
    auto maybe = [&](double& field, double scale) {
        if (in.byte()) field = in.number(scale);
    };
    maybe(p.saturationLevel, 300);
    maybe(p.logEpsilon, 10);
    maybe(p.logScale, 64);
    maybe(p.normalizeSigma, 12);
    Result r;
    try {
        dpsym::computeSymmetry(img, r.S, p, r.PL, r.PR, r.cost);
    } catch (const cv::Exception&) {
        return 0;  // refused
    }
    // the contract's invariants: S = PL + PR, both within the effective radius
    if (r.S.size() != img.size() || r.S.type() != CV_16UC1) __builtin_trap();
    for (int y = 0; y < r.S.rows; ++y)
        for (int x = 0; x < r.S.cols; ++x)
            if (r.S.at<ushort>(y, x) != r.PL.at<ushort>(y, x) + r.PR.at<ushort>(y, x) ||
                r.PL.at<ushort>(y, x) > p.maxRadius || r.PR.at<ushort>(y, x) > p.maxRadius)
                __builtin_trap();
    // and the scalar reference, bit for bit (it accepts what the fast kernels accept)
    const Result ref = scalarReference(img, p);
    if (!sameBits(r.PL, ref.PL) || !sameBits(r.PR, ref.PR) || !sameBits(r.cost, ref.cost)) __builtin_trap();
    return 0;
}
