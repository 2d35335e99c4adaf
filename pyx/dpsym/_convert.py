"""Argument conversions shared by the extension modules: numpy arrays to
cv::Mat conventions, Python numbers to C fields."""

import sys

import numpy as np

# OpenCV depth codes (CV_8U ... CV_64F) of the numpy dtypes that have one.
_CV_DEPTH = {
    np.dtype(np.uint8): 0,
    np.dtype(np.int8): 1,
    np.dtype(np.uint16): 2,
    np.dtype(np.int16): 3,
    np.dtype(np.int32): 4,
    np.dtype(np.float32): 5,
    np.dtype(np.float64): 6,
}
_CV_CN_MAX = 512


def as_cv_image(image, name="image"):
    """Return (C-contiguous array, OpenCV depth code) for an (H, W) or (H, W, C) array.

    The array is copied only when it is not C-contiguous or not in native byte
    order. Depth and channel count are checked by the C++ side, which names the
    allowed values; only what has no OpenCV equivalent is rejected here.
    """
    arr = np.asarray(image)
    if arr.dtype.byteorder not in ("=", "|") and arr.dtype.newbyteorder("=") in _CV_DEPTH:
        arr = arr.astype(arr.dtype.newbyteorder("="))
    depth = _CV_DEPTH.get(arr.dtype)
    if depth is None:
        raise TypeError(f"{name} has dtype {arr.dtype}: expected uint8, uint16 or float32")
    if arr.ndim == 2:
        channels = 1
    elif arr.ndim == 3:
        channels = arr.shape[2]
    else:
        raise TypeError(f"{name} must have shape (H, W) or (H, W, C), got shape {arr.shape}")
    if not 1 <= channels <= _CV_CN_MAX:
        raise TypeError(f"{name} has {channels} channels: expected 1 or 3")
    if arr.shape[0] > np.iinfo(np.int32).max or arr.shape[1] > np.iinfo(np.int32).max:
        raise ValueError(f"{name} is too large: {arr.shape}")
    return np.ascontiguousarray(arr), depth


def new_cv_array(shape, dtype):
    """Return (numpy.empty(shape, dtype), its OpenCV depth code) for an output
    array of a dtype that has one."""
    arr = np.empty(shape, dtype)
    return arr, _CV_DEPTH[arr.dtype]


def as_int(value, name, accepts=""):
    """A 32-bit int field: ints, numpy integers and integral floats; bools are
    refused. One outside 32 bits is a ValueError naming the field and
    ``accepts`` (what it takes)."""
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if not -2**31 <= value < 2**31:
        shown = str(value) if abs(value) < 10**20 else \
            f"{'a negative' if value < 0 else 'an'} integer of {value.bit_length()} bits"
        raise ValueError(f"{name} must {'be ' + accepts + ' and ' if accepts else ''}fit in 32 bits "
                         f"([-2147483648, 2147483647]), got {shown}")
    return value


def too_large(value, name, accepts=""):
    """The ValueError for an integer ``value`` too large for a double: it names
    the field, what it accepts and the range of a double."""
    bits = int(value).bit_length()
    return ValueError(f"{name} must be {accepts or 'a number'}, within the range of a double (magnitude at most "
                      f"{sys.float_info.max:.4g}), got {'a negative' if value < 0 else 'an'} integer of {bits} "
                      f"bits")


def as_float(value, name, accepts=""):
    """A double field: any real number; bools are refused. An integer too
    large for a double is a ValueError naming the field and ``accepts``
    (what the field takes, e.g. "a number >= 0")."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer,
                                                                     np.floating)):
        raise TypeError(f"{name} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:
        raise too_large(value, name, accepts) from None


def as_bool(value, name):
    """A bool field: bool and numpy.bool_ only (``bool("False")`` would be True)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a bool, got {value!r}")
    return bool(value)
