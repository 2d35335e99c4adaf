// libFuzzer: the stages after DPS on arbitrary inputs: rowMaxima,
// hysteresis, the signature, the motion functions, the bearing tracker (its
// parameters and time steps too: every track it returns must be finite),
// and the matching costs' images (computeCostImage: under wrap the image of
// a circularly shifted input must be the shifted image, bit for bit).
#include <cmath>

#include <dpsym/dpsym.hpp>

#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FuzzInput in{data, size};
    const int stage = in.range(0, 7);
    const int rows = in.range(0, 8), cols = in.range(0, 96);
    try {
        switch (stage) {
            case 0: {
                const cv::Mat S = in.image(rows, cols, CV_MAKETYPE(fuzzDepth(in), in.range(1, 2)));
                cv::Mat N;
                dpsym::rowMaxima(S, N, in.range(-2, 200), static_cast<dpsym::Border>(in.range(0, 1)));
                break;
            }
            case 1: {
                const double low = in.number(500), high = in.number(500);
                const cv::Mat N = in.image(rows, cols, CV_MAKETYPE(fuzzDepth(in), in.range(1, 2)));
                cv::Mat H;
                dpsym::hysteresis(N, H, low, high, static_cast<dpsym::Border>(in.range(0, 1)), in.byte() & 1);
                break;
            }
            case 2: {
                const cv::Mat H = in.image(rows, cols, CV_MAKETYPE(fuzzDepth(in), 1));
                cv::Mat s;
                dpsym::computeSignature(H, s);
                break;
            }
            case 3: {
                cv::Mat a = in.image(1, cols, CV_64FC1), b = in.image(1, in.byte() & 1 ? cols : in.range(0, 96), CV_64FC1);
                cv::Mat e, sm;
                dpsym::signatureError(a, b, e);
                dpsym::smoothError(e, sm, in.range(-1, 60));
                const dpsym::MotionRoi roi = dpsym::motionRoi(e, in.range(-1, 100), in.range(-1, 50), sm);
                (void)roi;
                dpsym::motionRois(sm, in.range(-1, 100), in.range(-1, 8), in.range(-1, 50));
                break;
            }
            case 4: {
                const cv::Mat a = in.image(rows, cols, CV_MAKETYPE(fuzzDepth(in), 1));
                const cv::Mat b = in.image(rows, in.byte() & 1 ? cols : in.range(0, 96), a.type());
                cv::Mat d;
                dpsym::symmetryDifference(a, b, d);
                break;
            }
            case 6: {  // the tracker with fuzzed parameters and time steps
                dpsym::TrackerParams tp;
                tp.processNoise = in.number(2e6);
                tp.measurementNoise = in.number(200);
                tp.gate = in.number(10);
                tp.birthHits = in.range(0, 6);
                tp.birthWindow = in.range(0, 8);
                tp.maxMisses = in.range(0, 12);
                tp.initialVelocityStd = in.number(2e6);
                tp.maxTracks = in.range(0, 6);
                cv::Ptr<dpsym::BearingTracker> t;
                try {
                    t = dpsym::BearingTracker::create(tp);
                } catch (const cv::Exception&) {
                    break;  // refused
                }
                for (int frame = 0; frame < 12 && in.size; ++frame) {
                    std::vector<dpsym::BearingMeasurement> ms(in.range(0, 4));
                    for (auto& m : ms) m = {in.number(400) - 200, in.number(1e4)};
                    const double dt = in.byte() & 1 ? in.number(2e6) : in.number(1);
                    std::vector<dpsym::BearingTrack> out;
                    try {
                        out = t->update(ms, dt);
                    } catch (const cv::Exception&) {
                        continue;  // refused, the tracks as they were
                    }
                    int last = 0;
                    for (const dpsym::BearingTrack& tr : out)
                        if (!std::isfinite(tr.bearing) || !std::isfinite(tr.velocity) ||
                            !std::isfinite(tr.bearingStd) || !std::isfinite(tr.velocityStd) || tr.bearing < -180 ||
                            tr.bearing >= 180 || tr.id <= last)
                            __builtin_trap();  // a track that is not a number, or out of order
                        else
                            last = tr.id;
                }
                break;
            }
            case 7: {  // the matching costs' images
                dpsym::SymmetryParams p;
                p.cost = static_cast<dpsym::MatchingCost>(in.range(0, 3));
                p.border = static_cast<dpsym::Border>(in.range(0, 1));
                p.orientation = static_cast<dpsym::Orientation>(in.range(0, 1));
                p.censusRadius = in.range(0, 4);
                auto maybe = [&](double& field, double scale) {
                    if (in.byte()) field = in.number(scale);
                };
                maybe(p.logEpsilon, 20);
                maybe(p.logScale, 1100);
                if (in.byte() & 1) p.normalizeSigma = in.number(1100);  // the whole range, and past it
                const int depth = fuzzDepth(in);  // in this order (a macro's operands have none)
                const int cn = in.range(1, 3);
                const cv::Mat img = in.image(rows, cols, CV_MAKETYPE(depth, cn));
                cv::Mat q;
                try {
                    dpsym::computeCostImage(img, q, p);
                } catch (const cv::Exception&) {
                    break;  // refused
                }
                if (q.size() != img.size()) __builtin_trap();
                if (p.border == dpsym::Border::Wrap && !img.empty()) {
                    // shift-equivariance along the patterns (columns, or rows when horizontal)
                    const bool vertical = p.orientation == dpsym::Orientation::Vertical;
                    const int n = vertical ? img.cols : img.rows;
                    const int k = 1 + in.range(0, 95) % n;
                    auto roll = [&](const cv::Mat& m) {
                        cv::Mat out(m.size(), m.type());
                        for (int i = 0; i < n; ++i) {
                            const int j = (i + k) % n;
                            if (vertical) m.col(i).copyTo(out.col(j));
                            else m.row(i).copyTo(out.row(j));
                        }
                        return out;
                    };
                    cv::Mat qs;
                    dpsym::computeCostImage(roll(img), qs, p);
                    const cv::Mat want = roll(q);
                    // normalized: OpenCV's filters may round a column of a SIMD block and one of
                    // the scalar tail differently, so one level (docs/costs.md: Q to about 1 level)
                    const double slack = p.cost == dpsym::MatchingCost::Normalized ? 1 : 0;
                    if (qs.size() != want.size() || qs.type() != want.type() ||
                        cv::norm(qs, want, cv::NORM_INF) > slack)
                        __builtin_trap();  // wrap is not a circle
                }
                break;
            }
            default: {
                dpsym::TrackerParams tp;
                cv::Ptr<dpsym::BearingTracker> t = dpsym::BearingTracker::create(tp);
                for (int frame = 0; frame < 8 && in.size; ++frame) {
                    std::vector<dpsym::BearingMeasurement> ms(in.range(0, 4));
                    for (auto& m : ms) m = {in.number(400) - 200, in.number(1e4)};
                    t->update(ms, in.number(1));
                }
            }
        }
    } catch (const cv::Exception&) {
    }
    return 0;
}
