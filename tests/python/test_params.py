"""The parameter and model classes come from the C++ field tables: one
declaration per field gives the keyword, the property (with its doc), repr,
equality, pickling, the file format and the stub entry."""

import gc
import os
import pickle

import numpy as np
import pytest

import dpsym
from dpsym._params import field_table

PARAMS_CLASSES = [getattr(dpsym, n) for n in dpsym.__all__
                  if isinstance(getattr(dpsym, n), type) and issubclass(getattr(dpsym, n), dpsym.Params)
                  and getattr(dpsym, n)._type]
MODELS = {dpsym.HyperbolicMirror: dict(), dpsym.UnifiedModel: dict(K=np.diag([200.0, 200.0, 1.0])),
          dpsym.PolarUnwrap: dict(centre=(320, 240), inner_radius=20, outer_radius=200),
          dpsym.MirrorRegion: dict(centre=(320, 240), outer_radius=200)}


def make(cls):
    return cls(**MODELS.get(cls, {}))


def test_every_parameter_class_is_registered():
    names = {c.__name__ for c in PARAMS_CLASSES}
    assert names == {"SymmetryParams", "AxesParams", "HysteresisParams", "MotionParams", "PipelineParams",
                     "MirrorRegion", "HyperbolicMirror", "UnifiedModel", "PolarUnwrap", "PanoramaParams",
                     "PreprocessParams", "TrackerParams", "LocalisationParams", "SignatureParams",
                     "NoiseThresholdParams", "FusedMotionParams", "IntensityMotionParams", "MapFrontEndParams",
                     "MapSettings", "SequenceParams"}


@pytest.mark.parametrize("cls", PARAMS_CLASSES, ids=lambda c: c.__name__)
def test_properties_are_the_cpp_fields_with_docs(cls):
    table = field_table(cls._type)
    assert cls._names == tuple(f["name"] for f in table)
    for f in table:
        prop = getattr(cls, f["name"])
        assert isinstance(prop, property) and prop.fset is not None, f["name"]
        assert prop.__doc__ and f["doc"] in prop.__doc__, f["name"]
        for choice in f["choices"]:
            assert repr(choice) in prop.__doc__
    obj = make(cls)
    assert set(obj._fields()) == set(cls._names)
    assert repr(obj).startswith(cls.__name__ + "(")


@pytest.mark.parametrize("cls", PARAMS_CLASSES, ids=lambda c: c.__name__)
def test_value_semantics(cls, tmp_path):
    a = make(cls)
    assert a == make(cls) and a == a.copy()
    assert pickle.loads(pickle.dumps(a)) == a
    a.save(tmp_path / "p.yml")
    assert cls.load(tmp_path / "p.yml") == a
    with pytest.raises(TypeError, match="unexpected keyword argument 'no_such_field'"):
        dpsym.Params.__init__(make(cls), no_such_field=1)


def test_every_class_is_mutable_and_validate_checks_the_new_value():
    h = dpsym.HyperbolicMirror()
    h.a = 20
    assert h.a == 20.0 and h.xi == dpsym.HyperbolicMirror(a=20).xi
    h.a = -1  # setters convert and type-check; validate() checks values
    with pytest.raises(ValueError, match="a must be a finite number > 0"):
        h.validate()
    with pytest.raises(ValueError, match="a must be a finite number > 0"):
        dpsym.PanoramaRemapper(h, (640, 480))
    with pytest.raises(TypeError, match="a must be a number"):
        h.a = "big"
    p = dpsym.PanoramaParams()
    p.width = 360
    assert p.width == 360
    with pytest.raises(TypeError, match="flip must be a bool"):
        p.flip = 1
    with pytest.raises(ValueError, match="rows must be one of 'equiangular', 'cylindrical'"):
        p.rows = "spherical"


def test_nested_parameters_are_views_and_setting_copies():
    p = dpsym.PipelineParams()
    p.symmetry.threshold = 40           # a view into p
    p.hysteresis.binary = True
    assert p.symmetry.threshold == 40.0 and p.hysteresis.binary
    s = dpsym.SymmetryParams(threshold=3, border="wrap")
    p.symmetry = s                      # copied in
    s.threshold = 99
    assert p.symmetry.threshold == 3.0
    view = dpsym.PipelineParams().symmetry  # keeps its parent alive
    gc.collect()
    view.max_radius = 7
    assert view.max_radius == 7
    detached = p.symmetry.copy()
    detached.threshold = 1
    assert p.symmetry.threshold == 3.0
    with pytest.raises(TypeError, match="axes must be a dpsym.AxesParams, got HysteresisParams"):
        p.axes = dpsym.HysteresisParams()


def test_an_algorithm_keeps_its_own_copy():
    params = dpsym.PipelineParams()
    pipe = dpsym.SignaturePipeline(params)
    params.symmetry.threshold = 1
    assert pipe.params.symmetry.threshold == 100.0
    pipe.params.symmetry.threshold = 2   # a copy: the pipeline is unchanged
    assert pipe.params.symmetry.threshold == 100.0


def test_files_say_what_they_hold(tmp_path):
    path = tmp_path / "m.yml"
    dpsym.MotionParams(roi_width=5).save(path)
    text = path.read_text()
    assert "dpsym_format: 1" in text and "dpsym_params: MotionParams" in text
    with pytest.raises(ValueError, match="holds dpsym MotionParams parameters, not SymmetryParams"):
        dpsym.SymmetryParams.load(path)
    with pytest.raises(ValueError, match="holds dpsym MotionParams parameters, not PipelineParams"):
        dpsym.PipelineParams.load(path)
    path.write_text("%YAML:1.0\n---\ndpsym_format: 3\nmotion:\n   roi_width: 5\n")
    with pytest.raises(ValueError, match="format 1 to 1"):
        dpsym.MotionParams.load(path)


def test_files_written_before_the_tags_still_load(tmp_path):
    path = tmp_path / "old.yml"
    path.write_text("%YAML:1.0\n---\nsymmetry:\n   threshold: 12.5\n   w1: 0.5\n"
                    "axes:\n   radius: 3\nmotion:\n   update: running\n")
    assert dpsym.SymmetryParams.load(path) == dpsym.SymmetryParams(threshold=12.5, w1=0.5)
    assert dpsym.PipelineParams.load(path).axes.radius == 3
    assert dpsym.MotionParams.load(path).update == "running"
    path.write_text("%YAML:1.0\n---\na: 25.\nf: 500.\n")  # a model's fields at the root
    assert dpsym.HyperbolicMirror.load(path) == dpsym.HyperbolicMirror(a=25, f=500)


def test_a_path_with_a_nul_byte_is_refused(tmp_path):
    with pytest.raises(ValueError, match="NUL"):
        dpsym.SymmetryParams().save(str(tmp_path / "a\0b.yml"))


def test_the_shipped_stub_is_current():
    from dpsym import _stub
    shipped = os.path.join(os.path.dirname(dpsym.__file__), "__init__.pyi")
    with open(shipped) as f:
        assert f.read() == _stub.stub(), "regenerate: python -m dpsym._stub > pyx/dpsym/__init__.pyi"


def test_every_exported_name_exists_once():
    assert len(dpsym.__all__) == len(set(dpsym.__all__))
    for name in dpsym.__all__:
        assert hasattr(dpsym, name), name


@pytest.mark.parametrize("cls,body,words", [
    ("SymmetryParams", "symmetry:\n   threshold: abc\n", ["threshold must be a number", "'abc'"]),
    ("SymmetryParams", "symmetry:\n   threshold: [1, 2]\n", ["threshold must be a number", "sequence"]),
    ("SymmetryParams", "symmetry:\n   max_radius: 40.6\n", ["max_radius must be an integer"]),
    ("MotionParams", "motion:\n   reference_frames: abc\n", ["reference_frames must be an integer"]),
    ("PanoramaParams", "panorama:\n   flip: abc\n", ["flip must be 0, 1, true or false"]),
])
def test_a_file_value_of_the_wrong_type_is_refused_naming_the_field(tmp_path, cls, body, words):
    # found by fuzzing (the hardening issue): these loaded as 1.8e308, 41, INT_MAX or true
    import dpsym
    path = tmp_path / "p.yml"
    path.write_text("%YAML:1.0\n---\n" + body)
    with pytest.raises(ValueError) as e:
        getattr(dpsym, cls).load(str(path))
    for w in words:
        assert w in str(e.value)
