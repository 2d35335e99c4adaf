# cython: language_level=3
"""The base of every parameter and model class.

A subclass names its C++ struct (``_type = "SymmetryParams"``); its fields,
keywords and properties come from that struct's field table
(``dpsym/params.hpp``), so a field declared once in C++ appears here with no
code. Value semantics follow from the fields: equality, repr and pickling.
Every class is mutable (setters convert and type-check; ``validate()``, which
the constructor and every algorithm call, checks the values). A nested struct
(``PipelineParams().symmetry``) is a view: setting its fields changes the
parent.
"""

from cython.operator cimport dereference as deref
from libc.string cimport memcpy
cimport numpy as cnp

import os

import numpy as np

from ._cv cimport CV_8U, View, to_name, view_of
from ._convert import as_bool, as_float, as_int, too_large

cnp.import_array()

cdef extern from "glue/py_params_types.hpp" namespace "dpsym_py":
    shared_ptr[AnyParams] makeParams(const string&) except +raise_py_error

# C++ type name -> Python class
_classes = {}


def field_table(str type_name):
    """The fields of a C++ parameter struct: a list of dicts (name, kind, doc,
    accepts, type, choices), in declaration order."""
    cdef shared_ptr[AnyParams] h = makeParams(type_name.encode())
    out = []
    for f in deref(h).fields():
        out.append(dict(name=f.name.decode(), kind=f.kind.decode(), doc=f.doc.decode(),
                        accepts=f.accepts.decode(), type=f.type.decode(),
                        choices=[c.decode() for c in f.choices]))
    return out


def _pair(value, name, convert):
    try:
        x, y = value
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be two numbers, got {value!r}") from None
    return convert(x, name), convert(y, name)


def _numbers(value, name, shape):
    what = "a 3x3 matrix" if shape == (3, 3) else "4 numbers"
    if isinstance(value, (str, bytes)) or (isinstance(value, np.ndarray) and value.dtype.kind not in "iuf"):
        raise TypeError(f"{name} must be {what}, got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64, order="C")
    except OverflowError as e:  # an integer too large for a double
        ints = [v for v in np.asarray(value, dtype=object).reshape(-1) if isinstance(v, int)]
        if not ints:
            raise TypeError(f"{name} must be {what}, got {value!r} ({e})") from None
        raise too_large(max(ints, key=abs), name, f"{what} of finite numbers") from None
    except (TypeError, ValueError) as e:
        raise TypeError(f"{name} must be {what}, got {value!r} ({e})") from None
    if shape == (4,):
        arr = arr.reshape(-1)
    if arr.shape != shape:
        raise TypeError(f"{name} must be {what}, got shape {np.shape(value)}")
    return arr


cdef FieldValue _to_c(dict info, value) except *:
    cdef FieldValue v
    cdef View mask
    cdef str kind = info["kind"], name = info["name"]
    v.kind = kind.encode()
    if kind == "float":
        v.number = as_float(value, name, info["accepts"])
    elif kind == "int":
        v.integer = as_int(value, name, info["accepts"])
    elif kind == "bool":
        v.flag = as_bool(value, name)
    elif kind == "enum":
        v.text = to_name(value, name)
    elif kind == "point":
        v.numbers = list(_pair(value, name, lambda x, n: as_float(x, n, info["accepts"])))
    elif kind == "size":
        v.numbers = list(_pair(value, name, as_int))
    elif kind == "matrix":
        v.numbers = list(_numbers(value, name, (3, 3)).reshape(-1))
    elif kind == "vector":
        v.numbers = list(_numbers(value, name, (4,)))
    elif kind == "mask":
        if value is not None:
            arr = np.asarray(value)
            if arr.dtype == np.bool_:
                arr = arr.astype(np.uint8)
            if arr.dtype != np.uint8 or arr.ndim != 2:
                raise TypeError(f"{name} must be a 2-D uint8 or bool array, got {arr.dtype} "
                                f"with shape {arr.shape}")
            arr = view_of(np.ascontiguousarray(arr), CV_8U, &mask)
            v.mask = mask.mat().clone()  # owns its pixels
    elif kind == "params":
        cls = _classes.get(info["type"])
        if not isinstance(value, ParamsBase) or (<ParamsBase>value).h.get() == NULL \
                or deref((<ParamsBase>value).h).typeName().decode() != info["type"]:
            raise TypeError(f"{name} must be a dpsym.{cls.__name__ if cls else info['type']}, "
                            f"got {type(value).__name__}")
        v.nested = (<ParamsBase>value).h
    else:
        raise TypeError(f"{name} cannot be set from Python")
    return v


cdef object _to_python(FieldValue& v):
    cdef str kind = v.kind.decode()
    if kind == "float":
        return v.number
    if kind == "int":
        return v.integer
    if kind == "bool":
        return v.flag
    if kind == "enum":
        return v.text.decode()
    if kind == "point":
        return (v.numbers[0], v.numbers[1])
    if kind == "size":
        return (int(v.numbers[0]), int(v.numbers[1]))
    if kind == "matrix":
        return np.array(v.numbers, dtype=np.float64).reshape(3, 3)
    if kind == "vector":
        return np.array(v.numbers, dtype=np.float64)
    if kind == "mask":
        if v.mask.empty():
            return None
        out = np.empty((v.mask.rows, v.mask.cols), np.uint8)
        memcpy(cnp.PyArray_DATA(out), v.mask.data, v.mask.rows * v.mask.cols)
        return out
    if kind == "params":
        return wrap_params(v.nested)
    raise TypeError(f"a field of kind {kind!r} has no Python value")


def _validate(ParamsBase p):
    deref(p.h).validate()


def _save(ParamsBase p, bytes path):
    deref(p.h).save(path)


def _load(ParamsBase p, bytes path):
    deref(p.h).load(path)


def _copy_into(ParamsBase dst, ParamsBase src):
    dst.h = deref(src.h).copy()


def _field_property(dict info):
    cdef str name = info["name"]
    cdef string key = name.encode()

    def fget(ParamsBase self):
        cdef FieldValue v = deref(self.h).get(key)
        return _to_python(v)

    def fset(ParamsBase self, value):
        cdef FieldValue v = _to_c(info, value)
        deref(self.h).set(key, v)

    doc = info["doc"] + (f" ({info['accepts']})" if info["accepts"] else "")
    if info["choices"]:
        doc += " One of " + ", ".join(repr(c) for c in info["choices"]) + "."
    return property(fget, fset, doc=doc)


def _same(a, b):
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)
                and a.shape == b.shape and bool(np.array_equal(a, b)))
    return a == b


def _show(v):
    if isinstance(v, np.ndarray):
        return repr(v.tolist()) if v.size <= 16 else f"array(shape={v.shape}, dtype={v.dtype})"
    return repr(v)


def _rebuild(cls, fields):
    obj = cls.__new__(cls)
    for k, v in fields.items():
        setattr(obj, k, v)
    obj.validate()
    return obj


cdef class ParamsBase:
    """The C++ struct of a :class:`Params`."""

    def __cinit__(self, *args, **kwargs):
        t = getattr(type(self), "_type", None)
        if t is None:
            raise TypeError(f"{type(self).__name__} names no C++ parameter struct")
        self.h = makeParams(t.encode())


class Params(ParamsBase):
    """Base of the dpsym parameter and model classes (see the module doc)."""

    _type = None    # the C++ struct, set by each subclass
    _names = ()     # its fields, in table order

    def __init__(self, **fields):
        """Keywords: the fields (see the class doc); the rest keep their defaults."""
        for k, v in fields.items():
            if k not in type(self)._names:
                raise TypeError(f"{type(self).__name__}() got an unexpected keyword argument {k!r}; "
                                f"fields are {', '.join(type(self)._names)}")
            setattr(self, k, v)
        self.validate()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        t = cls.__dict__.get("_type")
        if t is None:
            return  # a user's subclass: the parent's fields
        infos = field_table(t)
        for info in infos:
            if info["name"] not in cls.__dict__:  # a class may define a field's property itself
                setattr(cls, info["name"], _field_property(info))
        cls._names = tuple(info["name"] for info in infos)
        _classes[t] = cls

    def validate(self):
        """Raise ValueError/TypeError naming the first invalid field."""
        _validate(self)

    @classmethod
    def _given(cls, params, keywords, what):
        """`params`, or a new one from `keywords` (this class's fields) when it
        is None: how a function takes its parameters one way or the other."""
        unknown = set(keywords) - set(cls._names)
        if unknown:
            raise TypeError(f"unknown keyword(s) {', '.join(sorted(unknown))}; the {what} keywords "
                            f"are {', '.join(cls._names)}")
        if params is None:
            return cls(**keywords)
        if keywords:
            raise TypeError(f"pass either params or {what} keywords, not both "
                            f"(got params and {', '.join(keywords)})")
        return params

    def save(self, path):
        """Write to an OpenCV FileStorage file (.yml, .xml, .json by the
        extension), readable by the C++ struct's loader."""
        _save(self, os.fsencode(path))

    @classmethod
    def load(cls, path):
        """Read a file written by ``save`` (or by C++); absent keys keep the defaults."""
        p = cls.__new__(cls)
        _load(p, os.fsencode(path))
        return p

    def copy(self):
        """An independent copy (a nested view's copy belongs to no parent)."""
        p = type(self).__new__(type(self))
        _copy_into(p, self)
        return p

    def _fields(self):
        return {name: getattr(self, name) for name in type(self)._names}

    def __eq__(self, other):
        if not isinstance(other, type(self)) and not isinstance(self, type(other)):
            return NotImplemented
        a, b = self._fields(), other._fields()
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)

    def __ne__(self, other):
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else not eq

    __hash__ = None  # mutable

    def __repr__(self):
        return (f"{type(self).__name__}("
                + ", ".join(f"{k}={_show(v)}" for k, v in self._fields().items()) + ")")

    def __reduce__(self):
        return (_rebuild, (type(self), self._fields()))


cdef void* params_struct(object obj, str type_name, str what) except NULL:
    if not isinstance(obj, ParamsBase) or deref((<ParamsBase>obj).h).typeName().decode() != type_name:
        cls = _classes.get(type_name)
        raise TypeError(f"{what} must be a dpsym.{cls.__name__ if cls else type_name}, "
                        f"got {type(obj).__name__}")
    return deref((<ParamsBase>obj).h).raw()


cdef object wrap_params(shared_ptr[AnyParams] h):
    cls = _classes[deref(h).typeName().decode()]
    cdef ParamsBase p = cls.__new__(cls)
    p.h = h
    return p


cdef object params_copy(const void* src, str type_name):
    cls = _classes[type_name]
    cdef ParamsBase p = cls.__new__(cls)
    deref(p.h).assign(src)
    return p
