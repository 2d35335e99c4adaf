// The one view of a numpy image or signature vector the glue takes (filled
// by _cv.pxd's image_arg, new_array and view_of).
#ifndef DPSYM_PY_VIEW_HPP
#define DPSYM_PY_VIEW_HPP

#include <opencv2/core.hpp>

namespace dpsym_py {

// A C-contiguous numpy array as OpenCV sees it: (H, W) or (H, W, C) is H x W
// with C channels, a 1-D (W,) is 1 x W; `type` comes from the dtype and the
// channels. A null `data` is "no array" (an optional input or an output not
// wanted): mat() is then empty.
struct View {
    void* data = nullptr;
    int rows = 0, cols = 0, type = 0;

    // A header over the array's memory: no copy, must not outlive the array.
    cv::Mat mat() const { return data ? cv::Mat(rows, cols, type, data) : cv::Mat(); }
};

// Outputs are preallocated numpy arrays: the C++ call must have written into
// them, not reallocated (nothing to check for an output not wanted).
inline void checkNotMoved(const cv::Mat& m, const View& v, const char* name) {
    if (v.data && m.data != v.data)
        CV_Error_(cv::Error::StsInternal, ("output %s was reallocated by the C++ call", name));
}

// A C++ result copied into a preallocated output of its size and type.
inline void copyInto(const cv::Mat& m, View& out, const char* name) {
    cv::Mat o = out.mat();
    m.copyTo(o);
    checkNotMoved(o, out, name);
}

}  // namespace dpsym_py

#endif
