"""Writes the package's type stub (``__init__.pyi``) from the running module:
the parameter classes' fields come from their C++ field tables, the names and
defaults of every parameter from its signature, and the types of the rest
from one table, ``TYPES`` below. ``python -m dpsym._stub > pyx/dpsym/__init__.pyi``;
a test checks that the shipped stub is current.

Every public function, method, property, attribute and NamedTuple field must
be typed: a name the table misses (or an entry naming nothing) stops the
generator, so a new binding cannot reach the stub untyped."""

import inspect
import sys
import typing

import dpsym
from dpsym._params import Params, field_table  # type: ignore[import-not-found]  # compiled, described by this stub

_KIND = {"float": "float", "int": "int", "bool": "bool", "point": "tuple[float, float]",
         "size": "tuple[int, int]", "matrix": "NDArray[np.float64]", "vector": "NDArray[np.float64]",
         "mask": "NDArray[np.uint8] | None"}
# what a field accepts when set (an array-like becomes the array the field holds)
_ACCEPTS = {"matrix": "ArrayLike", "vector": "ArrayLike", "mask": "ArrayLike | None"}

# The stub's own names: the base of the parameter classes (compiled in
# dpsym._params) and the aliases the table below uses.
_PRELUDE = """_D = TypeVar("_D", bound=np.generic)
# an image: an array of integers or floats ((H, W) or (H, W, 3)); which
# dtypes a function takes is in its docstring
_Image: TypeAlias = NDArray[np.integer[Any] | np.floating[Any]]
# a 1-D real vector (a signature, an error)
_Vector: TypeAlias = NDArray[np.integer[Any] | np.floating[Any]] | Sequence[float]
_Path: TypeAlias = str | os.PathLike[str]
_Model: TypeAlias = HyperbolicMirror | UnifiedModel | PolarUnwrap
# a front end: the library's, or any callable from a frame to a panorama
_FrontEnd: TypeAlias = OmniFrontEnd | Callable[[NDArray[Any]], NDArray[Any]]
_F64: TypeAlias = NDArray[np.float64]

class Params:
    def __init__(self, **fields: object) -> None: ...
    def validate(self) -> None: ...
    def save(self, path: _Path) -> None: ...
    @classmethod
    def load(cls, path: _Path) -> Self: ...
    def copy(self) -> Self: ...
"""

_BORDER = "Literal['clip', 'wrap']"
_TRACK_IN = "Sequence[float] | Sequence[tuple[float, float]] | NDArray[np.floating[Any]]"

# The types: "name" a module function, "Class.member" a member. A function's
# entry maps each parameter to its type and "->" to the return type; "**" names
# the parameter class whose fields a **keywords (or keyword parameters named as
# the fields) take; a list of such entries is a set of overloads. A compiled
# class's __init__ and __call__ have no signature to read: the entry "sig" is
# the whole one (the keywords of a class named "**Class"), "->" the return.
# A property's or field's entry is its type; a compiled class's property is
# read-only unless its entry is (type, "settable").
TYPES: dict[str, typing.Any] = {
    # ------------------------------------------------------------ symmetry
    "SymmetryParams.__init__": {"weights": "Sequence[float] | None", "**": "SymmetryParams"},
    "SymmetryParams.weights": "tuple[float, float, float]",
    "SymmetryResult.S": "NDArray[np.uint16]",
    "SymmetryResult.PL": "NDArray[np.uint16]",
    "SymmetryResult.PR": "NDArray[np.uint16]",
    "SymmetryResult.cost": "NDArray[np.float32]",
    "symmetry": {"image": "_Image", "params": "SymmetryParams | None", "weights": "Sequence[float]",
                 "**": "SymmetryParams", "->": "SymmetryResult"},
    "cost_image": {"image": "_Image", "params": "SymmetryParams | None", "**": "SymmetryParams",
                   "->": "NDArray[np.uint8 | np.uint16 | np.float32]"},
    "available_kernels": {"->": "list[str]"},
    # ------------------------------------------------------------ omni
    "HyperbolicMirror.c": "float",
    "HyperbolicMirror.gamma": "float",
    "HyperbolicMirror.xi": "float",
    "HyperbolicMirror.project": {"world_points": "ArrayLike", "->": "_F64"},
    "HyperbolicMirror.to_unified": {"->": "UnifiedModel"},
    "UnifiedModel.centre": "tuple[float, float]",
    "UnifiedModel.max_elevation": "float",
    "UnifiedModel.project": {"directions": "ArrayLike", "->": "_F64"},
    "UnifiedModel.unproject": {"points": "ArrayLike", "->": "_F64"},
    "PolarUnwrap.from_region": {"region": "MirrorRegion", "->": "Self"},
    "MirrorRegion.__contains__": {"point": "tuple[float, float]", "->": "bool"},
    "MirrorRegion.mask": {"shape": "Sequence[int]", "->": "NDArray[np.uint8]"},
    "PanoramaParams.bearings": {"->": "_F64"},
    "PanoramaParams.elevations": {"->": "_F64"},
    "PanoramaRemapper.__init__": {"sig": "(self, model: _Model, image_size: tuple[int, int], "
                                         "params: PanoramaParams | None = ..., *, region: MirrorRegion | None = ..., "
                                         "**PanoramaParams)"},
    "PanoramaRemapper.__call__": {"sig": "(self, frame: NDArray[_D])", "->": "NDArray[_D]"},
    "PanoramaRemapper.remap": {"frame": "NDArray[_D]", "->": "NDArray[_D]"},
    "PanoramaRemapper.fixed_maps": {"->": "tuple[NDArray[np.int16], NDArray[np.uint16] | None]"},
    "PanoramaRemapper.maps": {"->": "tuple[NDArray[np.float32], NDArray[np.float32]]"},
    "PanoramaRemapper.valid_mask": {"->": "NDArray[np.uint8]"},
    "PanoramaRemapper.to_image": {"points": "ArrayLike", "->": "_F64"},
    "PanoramaRemapper.to_panorama": {"points": "ArrayLike", "->": "_F64"},
    "PanoramaRemapper.footprint": "MirrorRegion",
    "PanoramaRemapper.image_size": "tuple[int, int]",
    "PanoramaRemapper.model": "_Model",
    "PanoramaRemapper.params": "PanoramaParams",
    "PanoramaRemapper.region": "MirrorRegion | None",
    "PanoramaRemapper.shape": "tuple[int, int]",
    "OmniFrontEnd.__init__": {"sig": "(self, model: _Model, image_size: tuple[int, int], *, "
                                     "panorama: PanoramaParams | None = ..., preprocess: PreprocessParams | None = ..., "
                                     "region: MirrorRegion | None = ...)"},
    "OmniFrontEnd.__call__": {"sig": "(self, frame: NDArray[_D])", "->": "NDArray[_D]"},
    "OmniFrontEnd.apply": {"frame": "NDArray[_D]", "->": "NDArray[_D]"},
    "OmniFrontEnd.apply_with_plain": {"frame": "NDArray[_D]", "->": "tuple[NDArray[_D], NDArray[_D]]"},
    "OmniFrontEnd.preprocess": {"frame": "NDArray[_D]", "->": "NDArray[_D]"},
    "OmniFrontEnd.load": {"path": "_Path", "->": "OmniFrontEnd"},
    "OmniFrontEnd.save": {"path": "_Path", "->": "None"},
    "OmniFrontEnd.image_size": "tuple[int, int]",
    "OmniFrontEnd.model": "_Model",
    "OmniFrontEnd.panorama": "PanoramaParams",
    "OmniFrontEnd.preprocess_params": "PreprocessParams",
    "OmniFrontEnd.region": "MirrorRegion",
    "OmniFrontEnd.remapper": "PanoramaRemapper",
    "preprocess": {"frame": "NDArray[np.uint8]", "region": "MirrorRegion", "params": "PreprocessParams | None",
                   "**": "PreprocessParams", "->": "NDArray[np.uint8]"},
    "extract_mirror_region": {"image": "NDArray[_D]", "region": "MirrorRegion", "fill": "float",
                              "->": "NDArray[_D]"},
    "equalize_hist_masked": {"image": "NDArray[np.uint8]", "mask": "NDArray[np.uint8] | NDArray[np.bool_] | None",
                             "->": "NDArray[np.uint8]"},
    "estimate_mirror_region": {"image": "NDArray[np.uint8]", "min_radius": "float", "max_radius": "float",
                               "->": "MirrorRegion"},
    # ------------------------------------------------------------ signatures
    "row_maxima": {"S": "_Image", "radius": "int", "border": _BORDER, "->": "NDArray[np.uint16]"},
    "hysteresis": {"N": "_Image", "low": "float", "high": "float", "border": _BORDER, "binary": "bool",
                   "->": "NDArray[np.uint16 | np.uint8]"},
    "signature": {"H": "_Image", "->": "_F64"},
    "symmetry_signature": {"S": "_Image", "level": "float", "->": "_F64"},
    "estimate_noise": {"image": "_Image", "->": "float"},
    "signature_error": {"reference": "_Vector", "signature": "_Vector", "->": "_F64"},
    "smooth_error": {"error": "_Vector", "radius": "int", "->": "_F64"},
    "motion_roi": {"error": "_Vector", "width": "int", "smoothing": "int", "->": "MotionROI"},
    "motion_rois": {"score": "_Vector", "width": "int", "k": "int", "separation": "int", "->": "list[MotionROI]"},
    "column_bearing": [{"column": "float", "width": "int", "->": "float"},
                       {"column": "_Vector", "width": "int", "->": "_F64"}],
    "ReferenceSignature.__init__": {"sig": "(self)"},
    "ReferenceSignature.__len__": {"sig": "(self)", "->": "int"},
    "ReferenceSignature.add": {"signature": "_Vector", "->": "None"},
    "ReferenceSignature.blend": {"signature": "_Vector", "rate": "float", "->": "None"},
    "ReferenceSignature.reset": {"->": "None"},
    "ReferenceSignature.count": "int",
    "ReferenceSignature.width": "int",
    "ReferenceSignature.mean": "_F64 | None",
    "ReferenceSignature.variance": "_F64 | None",
    "MotionROI.columns": {"W": "int", "->": "NDArray[np.int64]"},
    "MotionROI.extent_columns": {"W": "int", "->": "NDArray[np.int64]"},
    "PipelineParams.__init__": {"symmetry": "SymmetryParams | None", "axes": "AxesParams | None",
                                "hysteresis": "HysteresisParams | None", "signature": "SignatureParams | None",
                                "noise_threshold": "NoiseThresholdParams | None"},
    "PipelineParams.save": {"path": "_Path", "motion": "MotionParams | None", "tracker": "TrackerParams | None",
                            "->": "None"},
    "PipelineResult.panorama": "NDArray[np.uint8 | np.uint16 | np.float32]",
    "PipelineResult.symmetry": "NDArray[np.uint16]",
    "PipelineResult.axes": "NDArray[np.uint16]",
    "PipelineResult.hysteresis": "NDArray[np.uint16 | np.uint8]",
    "PipelineResult.signature": "_F64",
    "SignaturePipeline.__init__": {"sig": "(self, params: PipelineParams | None = ..., *, "
                                          "front_end: _FrontEnd | None = ...)"},
    "SignaturePipeline.__call__": {"sig": "(self, frame: _Image)", "->": "_F64"},
    "SignaturePipeline.signature": {"frame": "_Image", "->": "_F64"},
    "SignaturePipeline.compute": {"frame": "_Image", "->": "PipelineResult"},
    "SignaturePipeline.front_end": "_FrontEnd | None",
    "SignaturePipeline.params": "PipelineParams",
    # signature is None from IntensityMotionDetector; the arrays and lists are None for a reference frame
    "MotionResult.signature": "_F64 | None",
    "MotionResult.error": "_F64 | None",
    "MotionResult.score": "_F64 | None",
    "MotionResult.rois": "list[MotionROI] | None",
    "MotionResult.tracks": "list[BearingTrack] | None",
    "MotionDetector.__init__": {"sig": "(self, params: PipelineParams | None = ..., motion: MotionParams | None = ..., "
                                       "tracker: TrackerParams | None = ..., *, front_end: _FrontEnd | None = ...)"},
    "MotionDetector.apply": {"frame": "_Image", "->": "MotionResult"},
    "MotionDetector.add_reference": {"frame": "_Image", "->": "None"},
    "MotionDetector.add_reference_signature": {"signature": "_Vector", "->": "None"},
    "MotionDetector.reset_reference": {"->": "None"},
    "MotionDetector.load": {"path": "_Path", "front_end": "_FrontEnd | None", "->": "MotionDetector"},
    "MotionDetector.front_end": "_FrontEnd | None",
    "MotionDetector.motion": "MotionParams",
    "MotionDetector.params": "PipelineParams",
    "MotionDetector.tracker": "TrackerParams",
    "MotionDetector.reference": "_F64 | None",
    "MotionDetector.reference_count": "int",
    "FusedMotionDetector.__init__": {"sig": "(self, params: PipelineParams | None = ..., "
                                            "fused: FusedMotionParams | None = ...)"},
    "FusedMotionDetector.apply": {"pano": "_Image", "plain": "_Image | None", "->": "MotionResult"},
    "FusedMotionDetector.reset": {"->": "None"},
    "FusedMotionDetector.fused": "FusedMotionParams",
    "FusedMotionDetector.params": "PipelineParams",
    "FusedMotionDetector.reference_count": "int",
    "prediction_bound": {"n": "int", "false_alarm_rate": "float", "->": "float"},
    "IntensityMotionDetector.__init__": {"sig": "(self, params: IntensityMotionParams | None = ...)"},
    "IntensityMotionDetector.apply": {"pano": "_Image", "->": "MotionResult"},
    "IntensityMotionDetector.reset": {"->": "None"},
    "IntensityMotionDetector.params": "IntensityMotionParams",
    "IntensityMotionDetector.reference_count": "int",
    # ------------------------------------------------------------ tracking
    "BearingTracker.__init__": {"sig": "(self, params: TrackerParams | None = ..., **TrackerParams)"},
    "BearingTracker.update": {"measurements": _TRACK_IN, "dt": "float", "->": "list[BearingTrack]"},
    "BearingTracker.reset": {"->": "None"},
    "BearingTracker.params": ("TrackerParams", "settable"),
    "BearingTracker.tracks": "list[BearingTrack]",
    "wrap_bearing": {"degrees": "float", "->": "float"},
    # ------------------------------------------------------------ localisation
    "PlaceMap.__init__": {"sig": "(self, params: LocalisationParams | None = ..., settings: MapSettings | None = ..., "
                                 "**LocalisationParams)"},
    "PlaceMap.__len__": {"sig": "(self)", "->": "int"},
    "PlaceMap.add": {"descriptor": "_Image | Sequence[float]", "label": "str",
                     "pose": "PlacePose | tuple[float, float, float] | None", "->": "int"},
    "PlaceMap.descriptor": {"index": "int", "->": "_F64"},
    "PlaceMap.label": {"index": "int", "->": "str"},
    "PlaceMap.pose": {"index": "int", "->": "PlacePose | None"},
    "PlaceMap.load": {"path": "_Path", "->": "PlaceMap"},
    "PlaceMap.save": {"path": "_Path", "->": "None"},
    "PlaceMap.locate": {"descriptor": "_Image | Sequence[float]", "k": "int", "->": "list[PlaceMatch]"},
    "PlaceMap.scores": {"descriptor": "_Image | Sequence[float]", "->": "tuple[_F64, _F64]"},
    "PlaceMap.labels": "list[str]",
    "PlaceMap.params": "LocalisationParams",
    "PlaceMap.settings": ("MapSettings | None", "settable"),
    "PlaceMap.width": "int",
    "shift_heading": [{"shift": "float", "width": "int", "->": "float"},
                      {"shift": "_Vector", "width": "int", "->": "_F64"}],
    "place_descriptor": {"image": "_Image", "params": "LocalisationParams | None", "grey": "_Image | None",
                         "axes": "_Image | None", "**": "LocalisationParams", "->": "_F64"},
    "descriptor_rows": {"params": "LocalisationParams | None", "**": "LocalisationParams", "->": "int"},
    "SequenceMatcher.__init__": {"sig": "(self, places: int, params: SequenceParams | None = ..., "
                                        "**SequenceParams)"},
    "SequenceMatcher.push": {"scores": "_Vector", "->": "_F64"},
    "SequenceMatcher.reset": {"->": "None"},
    "SequenceMatcher.params": "SequenceParams",
    "SequenceMatcher.places": "int",
    "SequenceMatcher.frames": "int",
}

# the special methods the stub declares (the others are object's or tuple's)
_DUNDERS = ("__call__", "__init__", "__len__", "__contains__")
_used: set[str] = set()


def _type(key):
    if key not in TYPES:
        raise KeyError(f"dpsym._stub.TYPES has no type for {key}")
    _used.add(key)
    return TYPES[key]


def _field_type(f):
    if f["kind"] == "enum":
        return "Literal[" + ", ".join(repr(c) for c in f["choices"]) + "]"
    if f["kind"] == "params":
        return next(c.__name__ for c in _params_classes() if c._type == f["type"])
    return _KIND[f["kind"]]


def _params_classes():
    return [getattr(dpsym, n) for n in dpsym.__all__
            if isinstance(getattr(dpsym, n), type) and issubclass(getattr(dpsym, n), Params)
            and getattr(dpsym, n)._type]


def _accepts(class_name):
    """What each field of a parameter class accepts when set, by name."""
    fields = field_table(getattr(dpsym, class_name)._type)
    return {f["name"]: _ACCEPTS.get(f["kind"], _field_type(f)) for f in fields}


def _keywords(class_name, named=()):
    return [f"{n}: {t} = ..." for n, t in _accepts(class_name).items() if n not in named]


def _parts(key, fn, entry):
    """The typed parameters of a callable as stub text, from its signature
    (names, kinds, defaults) and its table entry (types)."""
    sig = inspect.signature(fn)
    fields = _accepts(entry["**"]) if "**" in entry else {}
    parts, star, first = [], False, True
    for p in sig.parameters.values():
        if first and p.name in ("self", "cls"):
            parts.append(p.name)
            first = False
            continue
        first = False
        if p.kind == p.VAR_KEYWORD:
            if "**" not in entry:
                raise KeyError(f"dpsym._stub.TYPES: {key} needs '**' (the fields **{p.name} takes)")
            named = set(sig.parameters)
            parts += ([] if star else ["*"]) + _keywords(entry["**"], named)
            continue
        if p.kind == p.VAR_POSITIONAL:
            raise KeyError(f"dpsym._stub.TYPES: {key} takes *{p.name}: type it by hand")
        if p.kind == p.KEYWORD_ONLY and not star:
            parts.append("*")
            star = True
        if p.name in entry:
            t = entry[p.name]
        elif p.name in fields:
            t = fields[p.name]
        else:
            raise KeyError(f"dpsym._stub.TYPES: {key} has no type for parameter {p.name}")
        text = f"{p.name}: {t}"
        if p.default is not p.empty:
            simple = isinstance(p.default, (int, float, str, bool, tuple)) and not isinstance(p.default, type)
            text += " = " + (repr(p.default) if simple else "...")
        parts.append(text)
    unknown = set(entry) - set(sig.parameters) - {"->", "**"}
    if unknown:
        raise KeyError(f"dpsym._stub.TYPES: {key} has no parameter {', '.join(sorted(unknown))}")
    return parts


def _def(key, name, fn, indent="", decorator=None):
    """The stub lines of a function or method (its overloads when the entry is a list)."""
    entry = _type(key)
    if isinstance(entry, dict) and "sig" in entry:
        sig = entry["sig"]
        for cls in [n for n in dpsym.__all__ if f"**{n})" in sig]:
            star = [] if "*" in sig.replace(f"**{cls})", "") else ["*"]
            sig = sig.replace(f"**{cls})", ", ".join([*star, *_keywords(cls)]) + ")")
        return [f"{indent}def {name}{sig} -> {entry.get('->', 'None')}: ..."]
    entries = entry if isinstance(entry, list) else [entry]
    lines = []
    for e in entries:
        if len(entries) > 1:
            lines.append(f"{indent}@overload")
        if decorator:
            lines.append(f"{indent}@{decorator}")
        ret = e.get("->", "None") if name == "__init__" else e["->"]
        lines.append(f"{indent}def {name}({', '.join(_parts(key, fn, e))}) -> {ret}: ...")
    return lines


def _params_class(cls):
    fields = field_table(cls._type)
    types = {f["name"]: _field_type(f) for f in fields}
    lines = [f"class {cls.__name__}(Params):"]
    for f in fields:
        lines.append(f"    {f['name']}: {types[f['name']]}")
    init = cls.__dict__.get("__init__")
    if init is None:  # the base's **fields: every field, by keyword
        lines.append(f"    def __init__(self, {', '.join(['*', *_keywords(cls.__name__)])}) -> None: ...")
    else:
        key = f"{cls.__name__}.__init__"
        if key not in TYPES:  # parameters named as the fields, typed by the field table
            TYPES[key] = {"**": cls.__name__}
        lines += _def(key, "__init__", init, "    ")
    lines += _members(cls, skip=set(types) | {"__init__"})
    return lines


def _members(cls, skip=()):
    lines = []
    for name, value in sorted(vars(cls).items()):
        if (name.startswith("_") and name not in _DUNDERS) or name in skip:
            continue
        key = f"{cls.__name__}.{name}"
        if isinstance(value, property):
            lines.append(f"    @property\n    def {name}(self) -> {_type(key)}: ...")
            if value.fset is not None:
                lines.append(f"    @{name}.setter\n    def {name}(self, value: {_type(key)}) -> None: ...")
        elif isinstance(value, (classmethod, staticmethod)):
            lines += _def(key, name, value.__func__, "    ", type(value).__name__)
        elif callable(value) or name == "__init__":
            lines += _def(key, name, value, "    ")
        else:  # a compiled class's property: read-only unless its entry says settable
            t = _type(key)
            if isinstance(t, tuple) and t[1] == "settable":
                lines.append(f"    {name}: {t[0]}")
            else:
                lines.append(f"    @property\n    def {name}(self) -> {t}: ...")
    return lines


def _annotation(key, t):
    """The runtime annotation of a NamedTuple field as stub text, for the
    plain ones (the arrays and lists need their element type in TYPES)."""
    args = typing.get_args(t)
    if typing.get_origin(t) is typing.Union and len(args) == 2 and type(None) in args:
        return _annotation(key, next(a for a in args if a is not type(None))) + " | None"
    if t in (int, float, bool, str) or (isinstance(t, type) and t.__name__ in dpsym.__all__):
        return t.__name__
    raise KeyError(f"dpsym._stub.TYPES has no type for {key} (annotated {t!r}: give its element type)")


def _named_tuple(name, obj):
    lines = [f"class {name}(NamedTuple):"]
    hints = typing.get_type_hints(obj)
    for f in obj._fields:
        key = f"{name}.{f}"
        t = _type(key) if key in TYPES else _annotation(key, hints[f])
        lines.append(f"    {f}: {t}" + (" = ..." if f in obj._field_defaults else "")
                     # a field named as a tuple method (PlaceMatch.index) hides it, as at run time
                     + ("  # type: ignore[assignment]" if hasattr(tuple, f) else ""))
    return lines + _members(obj, skip=set(obj._fields) | {"count", "index"})


def stub():
    _used.clear()
    out = ["# The type stub of dpsym, generated by `python -m dpsym._stub`: do not edit.",
           "import os", "from collections.abc import Callable, Sequence",
           "from typing import Any, Literal, NamedTuple, TypeAlias, TypeVar, overload", "",
           "import numpy as np", "from numpy.typing import ArrayLike, NDArray", "from typing_extensions import Self", "",
           "__version__: str", "__all__: list[str]", "", _PRELUDE]
    for name in dpsym.__all__:
        obj = getattr(dpsym, name)
        if name in ("__version__", "Params"):  # declared above
            continue
        if isinstance(obj, type) and issubclass(obj, Params):
            out += _params_class(obj)
        elif isinstance(obj, type) and issubclass(obj, tuple) and hasattr(obj, "_fields"):
            out += _named_tuple(name, obj)
        elif isinstance(obj, type):
            out.append(f"class {name}:")
            out += _members(obj)
            if "__init__" not in vars(obj):
                out += _def(f"{name}.__init__", "__init__", None, "    ")
        else:
            out += _def(name, name, obj)
        out.append("")
    stale = set(TYPES) - _used - {k for k in TYPES if k.endswith(".__init__") and TYPES[k] == {"**": k[:-9]}}
    if stale:
        raise KeyError(f"dpsym._stub.TYPES names nothing public: {', '.join(sorted(stale))}")
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    sys.stdout.write(stub())
