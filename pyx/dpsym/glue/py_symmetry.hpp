// Glue for the DPS binding: numpy-backed outputs (the parameters go through
// py_params.hpp like every parameter struct).
#ifndef DPSYM_PY_SYMMETRY_HPP
#define DPSYM_PY_SYMMETRY_HPP

#include <string>

#include <dpsym/symmetry.hpp>

#include "py_errors.hpp"

namespace dpsym_py {

// DPS into preallocated numpy outputs (rows x cols, C-contiguous).
inline void computeSymmetry(const void* src, int rows, int cols, int type, const dpsym::SymmetryParams& p,
                            void* S, void* PL, void* PR, void* cost) {
    cv::Mat s = wrap(S, rows, cols, CV_16UC1), pl = wrap(PL, rows, cols, CV_16UC1),
            pr = wrap(PR, rows, cols, CV_16UC1), c = wrap(cost, rows, cols, CV_32FC1);
    const cv::Mat image = wrap(src, rows, cols, type);
    dpsym::detail::checkImage(image, "image");  // the Python argument's name in messages
    dpsym::computeSymmetry(image, s, p, pl, pr, c);
    checkNotMoved(s, S, "S");
    checkNotMoved(pl, PL, "PL");
    checkNotMoved(pr, PR, "PR");
    checkNotMoved(c, cost, "cost");
}

}  // namespace dpsym_py

#endif
