# Declarations shared by the extension modules: the few cv::Mat members the
# glue needs and the C++ -> Python exception translation.
from libcpp cimport bool
from libcpp.string cimport string

cdef extern from "opencv2/core.hpp" namespace "cv" nogil:
    cdef cppclass Mat:
        Mat()
        int rows
        int cols
        unsigned char* data
        bool empty()
        int type()
        Mat clone()

cdef extern from "glue/py_errors.hpp" namespace "dpsym_py":
    cdef void raise_py_error()


# A name argument (mask, border, ...) as the std::string the glue takes.
cdef inline string to_name(s, what):
    if not isinstance(s, str):
        raise TypeError(f"{what} must be a str, got {type(s).__name__}")
    return s.encode()
