# The DPS parameters' C++ struct, for the extension modules that hold one
# (a pipeline copies its SymmetryParams directly).
from ._cv cimport Mat, raise_py_error

cdef extern from "dpsym/symmetry.hpp" namespace "dpsym" nogil:
    cdef cppclass CSymmetryParams "dpsym::SymmetryParams":
        CSymmetryParams()
        double threshold, w1, w2, w3
        int band, maxRadius
        double sector
        Mat customMask
        void validate() except +raise_py_error
