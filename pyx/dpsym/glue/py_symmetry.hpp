// Glue for the DPS binding: numpy-backed outputs (the parameters go through
// py_params.hpp like every parameter struct).
#ifndef DPSYM_PY_SYMMETRY_HPP
#define DPSYM_PY_SYMMETRY_HPP

#include <string>

#include <dpsym/symmetry.hpp>

#include "py_interrupt.hpp"
#include "py_view.hpp"

namespace dpsym_py {

// DPS into preallocated numpy outputs (S, PL, PR uint16, cost float32; the
// image's rows x cols); Ctrl-C stops it (py_interrupt.hpp).
inline void computeSymmetry(const View& src, const dpsym::SymmetryParams& p, View& S, View& PL, View& PR,
                            View& cost) {
    cv::Mat s = S.mat(), pl = PL.mat(), pr = PR.mat(), c = cost.mat();
    const cv::Mat image = src.mat();
    dpsym::detail::checkImage(image, "image");  // the Python argument's name in messages
    interruptible(dpsCellBound(p, image.rows, image.cols), [&] { dpsym::computeSymmetry(image, s, p, pl, pr, c); });
    checkNotMoved(s, S, "S");
    checkNotMoved(pl, PL, "PL");
    checkNotMoved(pr, PR, "PR");
    checkNotMoved(c, cost, "cost");
}

// Channels of the cost image of `src` (validates both).
inline int costChannels(const View& src, const dpsym::SymmetryParams& p) {
    const cv::Mat image = src.mat();
    dpsym::detail::checkImage(image, "image");
    p.validate();
    return dpsym::detail::costChannels(p, image.channels());
}

// The cost image into a preallocated output of its size and type.
inline void costImage(const View& src, const dpsym::SymmetryParams& p, View& dst) {
    const cv::Mat image = src.mat();
    dpsym::detail::checkImage(image, "image");
    cv::Mat q;
    dpsym::computeCostImage(image, q, p);
    copyInto(q, dst, "cost image");
}

}  // namespace dpsym_py

#endif
