// libFuzzer: computeSymmetry on arbitrary bytes as images of random shapes,
// types and parameters. A cv::Exception is a refusal (fine); anything else
// (a crash, ASan or UBSan report, another exception) is a finding.
#include <dpsym/dpsym.hpp>

#include "fuzz_input.hpp"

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
    try {
        cv::Mat S, PL, PR, cost;
        dpsym::computeSymmetry(img, S, p, PL, PR, cost);
        // the contract's invariants: S = PL + PR, both within the effective radius
        if (S.size() != img.size() || S.type() != CV_16UC1) __builtin_trap();
        for (int y = 0; y < S.rows; ++y)
            for (int x = 0; x < S.cols; ++x)
                if (S.at<ushort>(y, x) != PL.at<ushort>(y, x) + PR.at<ushort>(y, x) ||
                    PL.at<ushort>(y, x) > p.maxRadius || PR.at<ushort>(y, x) > p.maxRadius)
                    __builtin_trap();
    } catch (const cv::Exception&) {
    }
    return 0;
}
