// C++ -> Python exception translation shared by the extension modules.
#ifndef DPSYM_PY_ERRORS_HPP
#define DPSYM_PY_ERRORS_HPP

#include <Python.h>

#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

#include <dpsym/detail/errors.hpp>

namespace dpsym_py {

// A Python str of `msg`, whatever bytes it holds (a file's or a path's):
// invalid UTF-8 becomes \xNN escapes, never a UnicodeDecodeError.
inline PyObject* message(const std::string& msg) {
    return PyUnicode_DecodeUTF8(msg.data(), static_cast<Py_ssize_t>(msg.size()), "backslashreplace");
}

inline void setError(PyObject* type, const std::string& msg) {
    PyObject* text = message(msg.empty() ? std::string("(no message)") : msg);
    if (!text) return;  // MemoryError already set
    PyErr_SetObject(type, text);
    Py_DECREF(text);
}

// Thrown by the glue when a Python exception is already set (a signal
// handler raised during an interruptible call): raise_py_error keeps it.
struct PythonErrorSet {};

// Turns the C++ exception being handled into a Python one, keeping the C++
// message: wrong type or shape -> TypeError, bad value -> ValueError, the rest
// -> RuntimeError (MemoryError for bad_alloc). dpsym's own checks (raised in
// a dpsym header) give their message, which names the argument; an exception
// raised inside OpenCV its kind, message and function (messageOf in
// dpsym/detail/errors.hpp, as the programs print). Used as Cython's `except +`
// handler; Cython calls it with the GIL held.
inline void raise_py_error() {
    try {
        throw;
    } catch (const PythonErrorSet&) {
        if (!PyErr_Occurred()) setError(PyExc_SystemError, "a Python error was reported but none is set");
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
            case cv::Error::StsNoMem:
                type = PyExc_MemoryError;
                break;
            default:
                break;
        }
        setError(type, dpsym::detail::messageOf(e));
    } catch (const std::bad_alloc& e) {
        setError(PyExc_MemoryError, std::string("out of memory: a C++ allocation failed (") + e.what() + ")");
    } catch (const std::length_error& e) {
        setError(PyExc_MemoryError, std::string("a size too large to allocate (") + e.what() + ")");
    } catch (const std::invalid_argument& e) {
        setError(PyExc_ValueError, e.what());
    } catch (const std::exception& e) {
        setError(PyExc_RuntimeError, e.what());
    } catch (...) {
        setError(PyExc_RuntimeError, "unknown C++ exception");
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
