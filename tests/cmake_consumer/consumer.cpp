// Runs the worked example of spec/DPS.md section 1 through the installed
// headers and checks it against the values printed in the spec; and that a
// requested stop (dpsym/stop.hpp) ends a computation with dpsym::Stopped.
#include <cstdio>

#include <dpsym/dpsym.hpp>

int main() {
    unsigned char row[] = {5, 3, 1, 4, 9, 4, 1, 3, 5, 7, 0, 0, 2};
    const int expectedPL[] = {0, 1, 2, 1, 4, 5, 4, 4, 2, 3, 0, 1, 0};
    const int expectedPR[] = {0, 0, 1, 3, 4, 3, 4, 2, 3, 2, 2, 0, 0};
    const float expectedCost[] = {0, 2, 2, 5, 0, 5, 8, 8, 6, 6, 2, 0, 0};

    dpsym::SymmetryParams p;
    p.threshold = 5;
    p.w1 = p.w2 = p.w3 = 1;
    p.mask = dpsym::MaskType::Band;
    p.band = 2;
    p.maxRadius = 64;
    p.border = dpsym::Border::Clip;
    p.orientation = dpsym::Orientation::Vertical;

    cv::Mat S, PL, PR, cost;
    dpsym::SymmetryDetector::create(p)->compute(cv::Mat(1, 13, CV_8U, row), S, PL, PR, cost);

    int failures = 0;
    for (int x = 0; x < 13; ++x) {
        const int pl = PL.at<ushort>(0, x), pr = PR.at<ushort>(0, x);
        const float c = cost.at<float>(0, x);
        if (pl != expectedPL[x] || pr != expectedPR[x] || c != expectedCost[x] || S.at<ushort>(0, x) != pl + pr) {
            std::printf("x=%d: got (%d,%d) cost %g, spec says (%d,%d) cost %g\n", x, pl, pr, c,
                        expectedPL[x], expectedPR[x], expectedCost[x]);
            ++failures;
        }
    }
    std::printf("dpsym %s: worked example %s\n", DPSYM_VERSION_STRING, failures ? "FAILED" : "ok");

    const dpsym::StopToken stop;
    stop.requestStop();
    bool stopped = false;
    try {
        const dpsym::StopScope scope(stop);
        dpsym::computeSymmetry(cv::Mat(1, 13, CV_8U, row), S, p);
    } catch (const dpsym::Stopped&) {
        stopped = true;
    }
    std::printf("requested stop: %s\n", stopped ? "ok, dpsym::Stopped" : "FAILED, the call ran");
    failures += stopped ? 0 : 1;
    return failures ? 1 : 0;
}
