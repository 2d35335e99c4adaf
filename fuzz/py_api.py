"""atheris: the Python API on arbitrary arguments. A ValueError, TypeError,
RuntimeError (dpsym's refusals) or KeyboardInterrupt is fine; any other
exception (UnicodeDecodeError, SystemError, AttributeError, ...) or a crash is
a finding. Run by `make fuzz` (libFuzzer flags: -max_total_time=N CORPUS...)."""

import os
import sys
import tempfile

import warnings

import atheris
import numpy as np

with atheris.instrument_imports():
    import dpsym

OK = (ValueError, TypeError, RuntimeError)
warnings.simplefilter("ignore", RuntimeWarning)  # numpy casts of NaN and overflowing floats
DTYPES = [np.uint8, np.uint16, np.float32, np.float64, np.int32, np.int8, np.bool_]
TMP = tempfile.mkdtemp(prefix="dpsym_fuzz_api_")
PARAMS = [dpsym.SymmetryParams, dpsym.AxesParams, dpsym.HysteresisParams, dpsym.PipelineParams,
          dpsym.MotionParams, dpsym.TrackerParams, dpsym.HyperbolicMirror, dpsym.UnifiedModel,
          dpsym.PolarUnwrap, dpsym.MirrorRegion, dpsym.PanoramaParams, dpsym.LocalisationParams,
          dpsym.SequenceParams, dpsym.FusedMotionParams, dpsym.IntensityMotionParams, dpsym.MapSettings]


def value(fdp):
    """Any of the values a caller might pass."""
    kind = fdp.ConsumeIntInRange(0, 11)
    if kind == 0:
        return fdp.ConsumeInt(8)
    if kind == 1:
        return fdp.ConsumeFloat()
    if kind == 2:
        return fdp.ConsumeUnicode(8)
    if kind == 3:
        return fdp.ConsumeBool()
    if kind == 4:
        return None
    if kind == 5:
        return [fdp.ConsumeFloat() for _ in range(fdp.ConsumeIntInRange(0, 4))]
    if kind == 6:
        return fdp.ConsumeBytes(4)
    if kind == 7:
        return np.float32(fdp.ConsumeFloat())
    if kind == 8:
        return array(fdp, 2)
    if kind == 9:
        return fdp.ConsumeIntInRange(0, 100)
    if kind == 10:
        return float(fdp.ConsumeIntInRange(-5, 300))
    return (fdp.ConsumeIntInRange(0, 700), fdp.ConsumeIntInRange(0, 500))


def array(fdp, max_dims=3):
    shape = tuple(fdp.ConsumeIntInRange(0, 12 if i < 2 else 4) for i in range(fdp.ConsumeIntInRange(0, max_dims)))
    dtype = DTYPES[fdp.ConsumeIntInRange(0, len(DTYPES) - 1)]
    raw = fdp.ConsumeBytes(int(np.prod(shape, dtype=np.int64)) * np.dtype(dtype).itemsize)
    a = np.zeros(shape, dtype)
    flat = np.frombuffer(raw + bytes(a.nbytes - len(raw)), dtype=dtype) if a.nbytes else a.reshape(-1)
    return flat.reshape(shape).copy()


def kwargs(fdp, cls):
    names = list(cls._names)
    return {names[fdp.ConsumeIntInRange(0, len(names) - 1)]: value(fdp) for _ in range(fdp.ConsumeIntInRange(0, 3))}


def one(data):
    fdp = atheris.FuzzedDataProvider(data)
    op = fdp.ConsumeIntInRange(0, 10)
    if op == 0:
        dpsym.symmetry(array(fdp), **kwargs(fdp, dpsym.SymmetryParams))
    elif op == 1:
        dpsym.row_maxima(array(fdp), value(fdp), value(fdp))
    elif op == 2:
        dpsym.hysteresis(array(fdp), value(fdp), value(fdp), value(fdp), value(fdp))
    elif op == 3:
        dpsym.signature(array(fdp))
    elif op == 4:
        dpsym.signature_error(array(fdp, 1), array(fdp, 1))
    elif op == 5:
        dpsym.smooth_error(array(fdp, 1), value(fdp))
    elif op == 6:
        dpsym.motion_roi(array(fdp, 1), value(fdp))
    elif op == 7:
        dpsym.column_bearing(value(fdp), value(fdp))
    elif op == 8:  # a parameter class from keywords, its setters, save and load
        cls = PARAMS[fdp.ConsumeIntInRange(0, len(PARAMS) - 1)]
        p = cls(**kwargs(fdp, cls)) if cls is not dpsym.UnifiedModel else cls(value(fdp), value(fdp), value(fdp))
        for _ in range(fdp.ConsumeIntInRange(0, 3)):
            name = cls._names[fdp.ConsumeIntInRange(0, len(cls._names) - 1)]
            try:
                setattr(p, name, value(fdp))
            except OK:
                pass
        path = os.path.join(TMP, "p" + [".yml", ".json", ".xml"][fdp.ConsumeIntInRange(0, 2)])
        try:
            p.save(path)
        except OK:
            return
        back = cls.load(path)
        if back != p:  # what saves (validated) loads back as it was
            raise AssertionError(f"{p!r} saved to {path} loads as {back!r}")
    elif op == 9:  # a sequence matcher from keywords, fed arbitrary scores
        m = dpsym.SequenceMatcher(value(fdp), **kwargs(fdp, dpsym.SequenceParams))
        for _ in range(fdp.ConsumeIntInRange(0, 6)):
            scores = array(fdp, 1) if fdp.ConsumeBool() else fdp.ConsumeIntInRange(0, 3) * [fdp.ConsumeFloat()]
            try:
                v = m.push(scores)
            except OK:
                continue
            s = np.asarray(scores, dtype=np.float64)
            if np.isfinite(s).all() and not (v.shape == (m.places,) and np.isfinite(v).all()):
                raise AssertionError(f"finite scores {s!r} gave {v!r} ({m!r})")
    else:  # a file of arbitrary bytes for every loader
        path = os.path.join(TMP, "f" + [".yml", ".json", ".xml"][fdp.ConsumeIntInRange(0, 2)])
        loader = [dpsym.SymmetryParams.load, dpsym.PipelineParams.load, dpsym.MotionDetector.load,
                  dpsym.OmniFrontEnd.load, dpsym.UnifiedModel.load][fdp.ConsumeIntInRange(0, 4)]
        with open(path, "wb") as f:
            f.write(fdp.ConsumeBytes(fdp.remaining_bytes()))
        loader(path)


def test_one_input(data):
    try:
        one(data)
    except OK:
        pass


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
