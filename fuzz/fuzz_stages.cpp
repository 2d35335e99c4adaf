// libFuzzer: the stages after DPS on arbitrary inputs: rowMaxima,
// hysteresis, the signature, the motion functions and the bearing tracker.
#include <dpsym/dpsym.hpp>

#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    FuzzInput in{data, size};
    const int stage = in.range(0, 5);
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
