// Symmetry axes: non-maxima suppression of S along rows (docs/DPS.md section 2).
//
//   cv::Mat N;
//   dpsym::rowMaxima(S, N, /*radius=*/1, dpsym::Border::Wrap);  // N = S on the axes, 0 elsewhere
//
// In a parameter file (node "axes"), the border may be "follow_symmetry": the
// stage then uses the border of the DPS stage (a panorama uses wrap everywhere).
#ifndef DPSYM_AXES_HPP
#define DPSYM_AXES_HPP

#include <climits>
#include <utility>

#include <opencv2/core.hpp>

#include "detail/errors.hpp"
#include "detail/names.hpp"
#include "symmetry.hpp"

namespace dpsym {

// The border of a stage after DPS (axes, hysteresis) in the parameters of a
// pipeline: FollowSymmetry takes SymmetryParams::border, Clip and Wrap are
// explicit.
enum class StageBorder { FollowSymmetry, Clip, Wrap };

namespace detail {
inline constexpr std::pair<StageBorder, const char*> kStageBorderNames[] = {
    {StageBorder::FollowSymmetry, "follow_symmetry"}, {StageBorder::Clip, "clip"}, {StageBorder::Wrap, "wrap"}};
}  // namespace detail

// The border a stage uses when the DPS stage uses `symmetryBorder`.
inline Border resolveBorder(StageBorder b, Border symmetryBorder) {
    switch (b) {
        case StageBorder::Clip: return Border::Clip;
        case StageBorder::Wrap: return Border::Wrap;
        case StageBorder::FollowSymmetry: break;
    }
    return symmetryBorder;
}

struct AxesParams {
    int radius = 1;
    StageBorder border = StageBorder::FollowSymmetry;

    static constexpr const char* kTypeName = "AxesParams";
    static constexpr const char* kNodeName = "axes";

    template <class Self, class Visit>
    static void fields(Self& s, Visit&& v) {
        v(s.radius, "radius", accept::atLeast(1), "q >= 1: an axis dominates the neighbourhood |x' - x| <= q (clamped, no error: a q "
          "of W or more is the whole row)");
        v(s.border, "border", detail::kStageBorderNames, "clip, wrap, or follow_symmetry: the DPS border");
    }
    void validate() const { validateFields(*this); }
    void read(const cv::FileNode& fn) { readFields(*this, fn); }
    void write(cv::FileStorage& fs) const { writeFields(*this, fs); }
};

// The axes image N of a symmetry image S (single channel CV_8U, CV_16U or
// CV_32F; N has S's size and type): N = S at the centre of every plateau of a
// row that is a strict local maximum (both outside neighbours smaller),
// positive, and not smaller than any S within `radius` columns; 0 elsewhere.
// Under wrap, rows are circular (plateaus and windows continue across the seam).
inline void rowMaxima(cv::InputArray S, cv::OutputArray N, int radius = 1, Border border = Border::Clip);

// The same with the parameters of a pipeline; `symmetryBorder` is the DPS
// border that StageBorder::FollowSymmetry refers to.
inline void rowMaxima(cv::InputArray S, cv::OutputArray N, const AxesParams& params, Border symmetryBorder) {
    params.validate();
    rowMaxima(S, N, params.radius, resolveBorder(params.border, symmetryBorder));
}

}  // namespace dpsym

#include "detail/axes_impl.hpp"

#endif
