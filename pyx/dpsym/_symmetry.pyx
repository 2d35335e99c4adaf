# cython: language_level=3, boundscheck=False, wraparound=False
"""DPS: the quantitative bilateral symmetry image (spec section 1)."""

from libcpp.string cimport string
from libcpp.vector cimport vector
cimport numpy as cnp

from typing import NamedTuple

import numpy as np

from ._cv cimport View, image_arg, new_array, raise_py_error
from ._params cimport params_struct
from ._params import Params
from ._convert import as_float

cnp.import_array()

__all__ = ["SymmetryParams", "SymmetryResult", "symmetry", "cost_image", "available_kernels"]

cdef extern from "dpsym/symmetry.hpp" namespace "dpsym" nogil:
    vector[string] cppAvailableKernels "dpsym::availableKernels"() except +raise_py_error

cdef extern from "glue/py_symmetry.hpp" namespace "dpsym_py" nogil:
    void cppComputeSymmetry "dpsym_py::computeSymmetry"(
        const View& src, const CSymmetryParams& p, View& S, View& PL, View& PR,
        View& cost) except +raise_py_error
    int cppCostChannels "dpsym_py::costChannels"(const View& src, const CSymmetryParams& p) except +raise_py_error
    void cppCostImage "dpsym_py::costImage"(const View& src, const CSymmetryParams& p, View& dst) \
        except +raise_py_error


class SymmetryResult(NamedTuple):
    """Per-pixel DPS result; every array has the input's (H, W)."""
    S: np.ndarray      #: uint16, symmetry value PL + PR
    PL: np.ndarray     #: uint16, path end on the left pattern
    PR: np.ndarray     #: uint16, path end on the right pattern
    cost: np.ndarray   #: float32, accumulated cost of the returned cell

    def __repr__(self):
        h, w = self.S.shape
        return f"SymmetryResult({h}x{w}, S max {int(self.S.max()) if self.S.size else 0})"


class SymmetryParams(Params):
    """Parameters of DPS, the fields of the C++ ``dpsym::SymmetryParams``.

    ``threshold``: T >= 0, a pixel stops growing when the best border cost exceeds it.
    ``weights``: (w1, w2, w3) >= 0: a step in l only, in r only, diagonal (also
    the fields ``w1``, ``w2``, ``w3``). ``mask``: ``"none"``, ``"band"``
    (|l-r| <= band), ``"sector"`` (|l-r| <= sector*max(l,r)) or ``"custom"``
    (``custom_mask[l, r] != 0``, shape (max_radius+1, max_radius+1), uint8 or
    bool). ``max_radius``: R, the largest pattern index. ``border``:
    ``"clip"`` or ``"wrap"`` (360-degree panorama). ``orientation``:
    ``"vertical"`` (vertical axes, patterns along rows) or ``"horizontal"``.

    ``save(path)`` / ``SymmetryParams.load(path)`` use OpenCV's FileStorage
    (YAML, XML or JSON by extension), the format ``SymmetryParams::read`` and
    ``write`` use in C++; the fields live under a ``symmetry`` node.
    """
    _type = "SymmetryParams"

    def __init__(self, *, weights=None, **fields):
        if weights is not None:
            fields.update(zip(("w1", "w2", "w3"), _weights(weights)))
        Params.__init__(self, **fields)

    @property
    def weights(self):
        """(w1, w2, w3)."""
        return (self.w1, self.w2, self.w3)

    @weights.setter
    def weights(self, value):
        self.w1, self.w2, self.w3 = _weights(value)


def available_kernels():
    """The DPS kernels this machine can run, narrowest first: ``"scalar"`` (the
    reference), ``"simd128"`` (SSE2 / NEON) and, on x86_64 CPUs that have them,
    ``"avx2"`` and ``"avx512"``. The widest runs by default (AVX-512 only when
    asked for by name, until it has run on such a CPU); the environment
    variable ``DPSYM_KERNEL`` picks one. All give the same result, bit for bit."""
    return [k.decode() for k in cppAvailableKernels()]


def _weights(value):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise TypeError(f"weights must be three numbers (w1, w2, w3), got {value!r}")
    w = tuple(as_float(v, "weights") for v in value)
    if len(w) != 3:
        raise TypeError(f"weights must be three numbers (w1, w2, w3), got {len(w)}")
    return w


_UNSET = object()


def symmetry(image, params=None, *, threshold=_UNSET, weights=_UNSET, mask=_UNSET, band=_UNSET,
             sector=_UNSET, custom_mask=_UNSET, max_radius=_UNSET, border=_UNSET,
             orientation=_UNSET, cost=_UNSET, log_epsilon=_UNSET, log_scale=_UNSET,
             normalize_sigma=_UNSET, census_radius=_UNSET, end_at_saturation=_UNSET,
             saturation_level=_UNSET):
    """DPS symmetry image of ``image`` (uint8, uint16 or float32; (H, W) or (H, W, 3)).

    Parameters are a :class:`SymmetryParams` or keywords of the same names
    (not both); keywords left out take the ``SymmetryParams`` defaults:
    ``threshold=100.0, weights=(1.0, 1.0, 1.0), mask="band", band=2,
    sector=0.5, custom_mask=None, max_radius=64, border="clip",
    orientation="vertical", cost="absolute", log_epsilon=4.0, log_scale=32.0,
    normalize_sigma=6.0, census_radius=1, end_at_saturation=False,
    saturation_level=255.0``. Colour pixels are compared with the L1 distance
    over channels; ``cost`` picks what is compared (``"absolute"``, ``"log"``,
    ``"normalized"``, ``"census"``: docs/costs.md, and :func:`cost_image`).
    Returns a :class:`SymmetryResult` (``S``, ``PL``, ``PR`` uint16; ``cost``
    float32). The GIL is released while C++ runs, so threads
    may call it concurrently.
    """
    kwargs = {k: v for k, v in dict(threshold=threshold, weights=weights, mask=mask, band=band,
                                    sector=sector, custom_mask=custom_mask, max_radius=max_radius,
                                    border=border, orientation=orientation, cost=cost,
                                    log_epsilon=log_epsilon, log_scale=log_scale,
                                    normalize_sigma=normalize_sigma, census_radius=census_radius,
                                    end_at_saturation=end_at_saturation,
                                    saturation_level=saturation_level).items()
              if v is not _UNSET}
    return _compute(image, _params_of(params, kwargs))


def cost_image(image, params=None, **fields):
    """The image the DPS kernel compares for ``params.cost`` (docs/costs.md), the
    size of ``image``: ``"absolute"``: a copy of the image; ``"log"`` and
    ``"normalized"``: uint8 with the image's channels; ``"census"``: uint8,
    ``(2h+1)**2 - 1`` channels of 0/1 bits per image channel (channel
    ``c*K + k`` for bit k of image channel c), so (H, W, C). Parameters as for
    :func:`symmetry` (a :class:`SymmetryParams` or its field names as keywords).
    """
    cdef View src, dst
    cdef CSymmetryParams p
    cdef int channels
    params = _params_of(params, fields)
    p = (<CSymmetryParams*>params_struct(params, "SymmetryParams", "params"))[0]
    arr = image_arg(image, "image", &src)
    with nogil:
        channels = cppCostChannels(src, p)
    shape = (src.rows, src.cols)
    if channels > 1:
        shape += (channels,)
    dtype = arr.dtype if params.cost == "absolute" else np.uint8
    out = new_array(shape, dtype, &dst)
    with nogil:
        cppCostImage(src, p, dst)
    return out


def _params_of(params, kwargs):
    if params is None:
        params = SymmetryParams(**kwargs)
    elif not isinstance(params, SymmetryParams):
        raise TypeError(f"params must be a dpsym.SymmetryParams, got {type(params).__name__}")
    elif kwargs:
        raise TypeError("pass either params or keyword parameters, not both "
                        f"(got params and {', '.join(kwargs)})")
    return params


cdef object _compute(image, params):
    cdef View src, s, pl, pr, c
    arr = image_arg(image, "image", &src)
    hw = (src.rows, src.cols)
    S, PL = new_array(hw, np.uint16, &s), new_array(hw, np.uint16, &pl)
    PR, cost = new_array(hw, np.uint16, &pr), new_array(hw, np.float32, &c)
    # a private copy: other threads may change params meanwhile
    cdef CSymmetryParams p = (<CSymmetryParams*>params_struct(params, "SymmetryParams", "params"))[0]
    with nogil:
        cppComputeSymmetry(src, p, s, pl, pr, c)
    return SymmetryResult(S, PL, PR, cost)
