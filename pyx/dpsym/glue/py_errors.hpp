// C++ -> Python exception translation shared by the extension modules.
#ifndef DPSYM_PY_ERRORS_HPP
#define DPSYM_PY_ERRORS_HPP

#include <Python.h>

#include <exception>
#include <new>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace dpsym_py {

// Turns the C++ exception being handled into a Python one, keeping the C++
// message: wrong type or shape -> TypeError, bad value -> ValueError, the rest
// -> RuntimeError (MemoryError for bad_alloc). Used as Cython's `except +`
// handler; Cython calls it with the GIL held.
inline void raise_py_error() {
    try {
        throw;
    } catch (const cv::Exception& e) {
        PyObject* type = PyExc_RuntimeError;
        switch (e.code) {
            case cv::Error::StsUnsupportedFormat:
            case cv::Error::StsBadSize:
            case cv::Error::StsUnmatchedSizes:
            case cv::Error::StsUnmatchedFormats:
            case cv::Error::BadDepth:
            case cv::Error::BadNumChannels:
                type = PyExc_TypeError;
                break;
            case cv::Error::StsBadArg:
            case cv::Error::StsOutOfRange:
            case cv::Error::StsBadFlag:
                type = PyExc_ValueError;
                break;
            default:
                break;
        }
        PyErr_SetString(type, e.err.c_str());
    } catch (const std::bad_alloc&) {
        PyErr_NoMemory();
    } catch (const std::invalid_argument& e) {
        PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::exception& e) {
        PyErr_SetString(PyExc_RuntimeError, e.what());
    } catch (...) {
        PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
    }
}

// *p of a C++ object behind a Python one (class `pyClass`). p is null when
// the Python object's __init__ did not run (__new__ alone, or a subclass not
// calling it): a RuntimeError, not a crash.
template <class T>
T& initialised(const cv::Ptr<T>& p, const char* pyClass) {
    if (!p)
        CV_Error_(cv::Error::StsError, ("%s is not initialised: its __init__ did not run (a subclass's __init__ "
                                        "must call super().__init__())",
                                        pyClass));
    return *p;
}

}  // namespace dpsym_py

#endif
