// Hysteresis threshold of the axes image (docs/DPS.md section 3).
//
//   cv::Mat H;
//   dpsym::hysteresis(N, H, /*low=*/8, /*high=*/16, dpsym::Border::Wrap);  // grey values kept
//   dpsym::hysteresis(N, H, 8, 16, dpsym::Border::Wrap, /*binary=*/true);  // CV_8U 255 kept
//
// A pixel is kept when N >= high, or when N >= low and an 8-connected path of
// pixels with N >= low joins it to a pixel with N >= high; under wrap the left
// and right image edges are adjacent (the panorama seam).
#ifndef DPSYM_HYSTERESIS_HPP
#define DPSYM_HYSTERESIS_HPP

#include <opencv2/core.hpp>

#include "axes.hpp"
#include "detail/errors.hpp"
#include "detail/names.hpp"

namespace dpsym {

struct HysteresisParams {
    double low = 8.0;
    double high = 16.0;
    StageBorder border = StageBorder::FollowSymmetry;
    bool binary = false;

    static constexpr const char* kTypeName = "HysteresisParams";
    static constexpr const char* kNodeName = "hysteresis";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.low, "low", accept::finite(), "pixels >= low are kept when 8-connected to a pixel >= high");
        v(s.high, "high", accept::finite(), "pixels >= high are kept (low <= high)");
        v(s.border, "border", detail::kStageBorderNames, "clip, wrap, or follow_symmetry: the DPS border");
        v(s.binary, "binary", "output uint8 255 where kept, instead of the axes' values");
    }
    void validate() const {
        validateFields(*this);
        if (low > high) DPSYM_FAIL(cv::Error::StsBadArg, "low must be <= high, got low=%g > high=%g", low, high);
    }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// Hysteresis threshold of N (single channel CV_8U, CV_16U or CV_32F), low <= high.
// H has N's size; its type is N's (kept pixels hold N) or, when `binary`,
// CV_8U (kept pixels hold 255); everything else is 0.
inline void hysteresis(cv::InputArray N, cv::OutputArray H, double low, double high,
                       Border border = Border::Clip, bool binary = false);

// The same with the parameters of a pipeline; `symmetryBorder` is the DPS
// border that StageBorder::FollowSymmetry refers to.
inline void hysteresis(cv::InputArray N, cv::OutputArray H, const HysteresisParams& params,
                       Border symmetryBorder) {
    params.validate();
    hysteresis(N, H, params.low, params.high, resolveBorder(params.border, symmetryBorder), params.binary);
}

}  // namespace dpsym

#include "detail/hysteresis_impl.hpp"

#endif
