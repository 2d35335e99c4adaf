# Declarations shared by the extension modules: the few cv::Mat members the
# glue needs, the C++ -> Python exception translation, and the View
# (glue/py_view.hpp) through which every image and signature vector reaches
# the glue, filled by image_arg (arguments), new_array (outputs) or view_of.
from libcpp cimport bool
from libcpp.string cimport string
cimport numpy as cnp

cdef extern from "opencv2/core.hpp" namespace "cv" nogil:
    cdef cppclass Mat:
        Mat()
        int rows
        int cols
        unsigned char* data
        bool empty()
        int type()
        Mat clone()

cdef extern from "opencv2/core/hal/interface.h" nogil:
    enum:
        CV_8U
        CV_64F
    int CV_MAKETYPE(int depth, int channels)

cdef extern from "glue/py_errors.hpp" namespace "dpsym_py":
    cdef void raise_py_error()

cdef extern from "glue/py_view.hpp" namespace "dpsym_py" nogil:
    cdef cppclass View:
        void* data
        int rows, cols, type
        Mat mat()


# A name argument (mask, border, ...) as the std::string the glue takes.
cdef inline string to_name(s, what):
    if not isinstance(s, str):
        raise TypeError(f"{what} must be a str, got {type(s).__name__}")
    if "\0" in s:
        raise ValueError(f"{what} must not contain a NUL character, got {s!r}")
    return s.encode("utf-8", "surrogatepass")  # any str reaches the C++ message, which names it


# Fills *out from `arr`, a C-contiguous array of OpenCV depth `depth`:
# (H, W) or (H, W, C) is H x W with C channels, (W,) is 1 x W. Returns `arr`:
# the caller holds it while C++ uses *out.
cdef inline object view_of(cnp.ndarray arr, int depth, View* out):
    cdef int nd = arr.ndim
    out.data = cnp.PyArray_DATA(arr)
    out.rows = arr.shape[0] if nd > 1 else 1
    out.cols = arr.shape[1] if nd > 1 else arr.shape[0]
    out.type = CV_MAKETYPE(depth, arr.shape[2] if nd == 3 else 1)
    return arr


# An image argument (checked and made C-contiguous by _convert.as_cv_image;
# `name` names it in errors) as a View; returns the array to hold.
cdef inline object image_arg(image, str name, View* out):
    from ._convert import as_cv_image
    arr, depth = as_cv_image(image, name)
    return view_of(arr, depth, out)


# A new output array, numpy.empty(shape, dtype), as a View; returns it.
cdef inline object new_array(shape, dtype, View* out):
    from ._convert import new_cv_array
    arr, depth = new_cv_array(shape, dtype)
    return view_of(arr, depth, out)


# A glue function of doubles and a width (columnBearings, shiftHeadings: n
# values in, n out) applied to `values`, a number (returns a float) or an
# array of any shape (returns float64 of its shape); an empty array still
# checks the width. The one owner of that shape handling.
ctypedef void (*doubles_of_width)(const double*, long long, int, double*) except +raise_py_error nogil


cdef inline object map_doubles(values, int W, doubles_of_width fn):
    import numpy as np
    flat = np.asarray(values, dtype=np.float64).reshape(-1)
    u = np.ascontiguousarray(flat if flat.size else np.zeros(1))
    out = np.empty(u.shape[0], np.float64)
    cdef long long n = u.shape[0]
    cdef const double* pu = <const double*>cnp.PyArray_DATA(u)
    cdef double* po = <double*>cnp.PyArray_DATA(out)
    with nogil:
        fn(pu, n, W, po)
    if np.ndim(values) == 0:
        return float(out[0])
    return out[:flat.size].reshape(np.shape(values))
