# Parameter structs seen through their field tables (glue/py_params.hpp):
# the base class of every parameter and model class, and the typed access
# the other extension modules use to reach a C++ struct.
from libcpp cimport bool as cbool
from libcpp.memory cimport shared_ptr
from libcpp.string cimport string
from libcpp.vector cimport vector

from ._cv cimport Mat, raise_py_error

cdef extern from "glue/py_params.hpp" namespace "dpsym_py" nogil:
    cdef cppclass FieldInfo:
        string name, kind, doc, accepts, type
        vector[string] choices
    cdef cppclass AnyParams
    cdef cppclass FieldValue:
        string kind
        double number
        long long integer
        cbool flag
        string text
        vector[double] numbers
        Mat mask
        shared_ptr[AnyParams] nested
    cdef cppclass AnyParams:
        const char* typeName()
        vector[FieldInfo] fields() except +raise_py_error
        FieldValue get(const string&) except +raise_py_error
        void set(const string&, const FieldValue&) except +raise_py_error
        void validate() except +raise_py_error
        void save(const string&) except +raise_py_error
        void load(const string&) except +raise_py_error
        shared_ptr[AnyParams] copy() except +raise_py_error
        void assign(const void*) except +raise_py_error
        void* raw()

# The C++ side of every Params object (Params itself is a Python class, so
# that it can set up its subclasses' properties in __init_subclass__).
cdef class ParamsBase:
    cdef shared_ptr[AnyParams] h

# The C++ struct of `obj`, which must be a Params of C++ type `type_name`
# (TypeError naming `what` otherwise).
cdef void* params_struct(object obj, str type_name, str what) except NULL
# A Python object of the class registered for h's C++ type, holding h itself
# (a view when h points into another struct).
cdef object wrap_params(shared_ptr[AnyParams] h)
# A Python object holding a copy of the C++ struct at `p`, of type `type_name`.
cdef object params_copy(const void* p, str type_name)
