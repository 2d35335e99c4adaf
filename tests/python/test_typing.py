"""The typed Python API: mypy sees every signature through the shipped stub
(``__init__.pyi`` + ``py.typed``) and the inline hints of the pure-Python
modules. Under ``--strict``, a user's script and the README's examples
type-check, and the mistakes in a wrong script are found where they are (so
the check can fail)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent / "typing"
README = Path(__file__).parents[2] / "README.md"
pytest.importorskip("mypy")


def mypy(*args, cwd):
    # run outside the source tree so the installed package (with its stub) is what mypy sees
    env = dict(os.environ, MYPY_CACHE_DIR=os.devnull)
    return subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--hide-error-context",
                           "--no-error-summary", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=600)


def readme_examples():
    """The README's ```python blocks that use dpsym, in order."""
    blocks = re.findall(r"^```python\n(.*?)^```", README.read_text(), re.S | re.M)
    return [b for b in blocks if "dpsym" in b]


def test_a_users_script_type_checks(tmp_path):
    p = mypy("--strict", HERE / "example_ok.py", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr


def test_the_readme_examples_type_check(tmp_path):
    blocks = readme_examples()
    assert len(blocks) >= 3
    script = tmp_path / "readme_examples.py"
    script.write_text((HERE / "readme_prelude.py").read_text() + "\n" + "\n".join(blocks))
    p = mypy("--strict", script, cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr


def test_mistakes_are_found_where_they_are(tmp_path):
    bad = HERE / "example_bad.py"
    planted = [i for i, line in enumerate(bad.read_text().splitlines(), 1) if "# mistake" in line]
    assert len(planted) >= 10
    p = mypy("--strict", bad, cwd=tmp_path)
    assert p.returncode == 1, p.stdout + p.stderr
    found = sorted({int(m.group(1)) for m in re.finditer(r"example_bad\.py:(\d+): error", p.stdout)})
    assert found == planted, p.stdout


def test_the_package_type_checks_against_its_own_stub(tmp_path):
    # every pure-Python module of the installed package, checked against the stub of the compiled ones
    p = mypy("-p", "dpsym", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr


def test_the_stub_has_no_untyped_names():
    # the generator refuses a public name TYPES misses; what is left of Any is inside the stub's aliases
    import ast
    import dpsym
    stub = (Path(dpsym.__file__).parent / "__init__.pyi").read_text()
    assert not re.search(r"(->|:) Any\b", stub), "an Any result, property or field in the stub"
    untyped = []
    for node in ast.walk(ast.parse(stub)):
        if isinstance(node, ast.FunctionDef):
            args = node.args.posonlyargs + node.args.args + node.args.kwonlyargs
            if args and args[0].arg in ("self", "cls"):
                args = args[1:]
            args += [a for a in (node.args.vararg, node.args.kwarg) if a]
            untyped += [f"{node.name}({a.arg})" for a in args if a.annotation is None]
            if node.returns is None:
                untyped.append(f"{node.name} ->")
    assert not untyped, untyped


def _stub_fields():
    """{NamedTuple: {field: its type in the shipped stub}}."""
    import dpsym
    stub = (Path(dpsym.__file__).parent / "__init__.pyi").read_text()
    out = {}
    for name, body in re.findall(r"^class (\w+)\(NamedTuple\):\n((?:    .*\n)*)", stub, re.M):
        out[name] = {m.group(1): m.group(2).strip() for m in re.finditer(r"^    (\w+): ([^=#\n]+)", body, re.M)}
    return out


def _conforms(value, text):
    """Whether a run-time value has the stub's type `text` (the forms the stub uses for fields)."""
    import numpy as np
    alts = [t.strip() for t in re.split(r"\|(?![^\[]*\])", text)]
    for t in alts:
        t = {"_F64": "NDArray[np.float64]"}.get(t, t)
        if t == "None" and value is None:
            return True
        m = re.fullmatch(r"NDArray\[np\.(\w+)(?: \| np\.(\w+))*\]", t)
        if m and isinstance(value, np.ndarray):
            return value.dtype.name in re.findall(r"np\.(\w+)", t)
        m = re.fullmatch(r"list\[(\w+)\]", t)
        if m and isinstance(value, list):
            return all(type(v).__name__ == m.group(1) for v in value)
        if t in ("int", "float", "str") and type(value).__name__ == t:
            return True
        if t == "bool" and isinstance(value, bool):
            return True
        if type(value).__name__ == t:
            return True
    return False


def test_the_stubs_field_types_are_what_the_module_returns():
    # the dtypes and Optional-ness of the stub, checked on real results
    import numpy as np
    import dpsym
    rng = np.random.default_rng(0)
    pano = rng.integers(0, 255, (40, 360)).astype(np.uint8)
    results = [dpsym.symmetry(pano), dpsym.SignaturePipeline().compute(pano), dpsym.PlacePose(1.0, 2.0, 3.0)]
    det = dpsym.MotionDetector(motion=dpsym.MotionParams(reference_frames=3, tracker=True))
    results += [det.apply(rng.integers(0, 255, (40, 360)).astype(np.uint8)) for _ in range(5)]
    results += [dpsym.FusedMotionDetector().apply(pano) for _ in range(1)]
    fused = dpsym.FusedMotionDetector(fused=dpsym.FusedMotionParams(reference_frames=3))
    results += [fused.apply(rng.integers(0, 255, (40, 360)).astype(np.uint8)) for _ in range(5)]
    intensity = dpsym.IntensityMotionDetector(dpsym.IntensityMotionParams(reference_frames=3))
    results += [intensity.apply(rng.integers(0, 255, (40, 360)).astype(np.uint8)) for _ in range(5)]
    moving = [r for r in results if isinstance(r, dpsym.MotionResult) and not r.is_reference]
    results += [r.roi for r in moving] + [t for r in moving for t in r.tracks or []]
    places = dpsym.PlaceMap()
    places.add(dpsym.place_descriptor(results[1].axes), "a", (0.0, 0.0, 0.0))
    places.add(np.ones(360), "b")
    results += places.locate(np.ones(360), k=2)
    fields = _stub_fields()
    seen = set()
    for r in results:
        name = type(r).__name__
        for f, t in fields[name].items():
            assert _conforms(getattr(r, f), t), f"{name}.{f} is {getattr(r, f)!r}, the stub says {t}"
        seen.add(name)
    assert {"SymmetryResult", "PipelineResult", "MotionResult", "MotionROI", "BearingTrack", "PlaceMatch",
            "PlacePose"} <= seen
    assert len(moving) >= 6 and any(r.tracks for r in moving)
