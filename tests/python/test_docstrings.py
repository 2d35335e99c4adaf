"""The examples that open the modules' docstrings (``>>>``) run as written:
every installed dpsym module that has one, in a scratch folder (some write
files), so a docstring cannot drift from the code it documents."""

import doctest
import importlib
import pkgutil

import pytest

import dpsym


def modules_with_examples():
    names = []
    for info in pkgutil.walk_packages(dpsym.__path__, "dpsym."):
        if info.name.startswith("dpsym._"):
            continue  # the compiled bindings and private glue: their examples live in the stub's docs
        try:
            m = importlib.import_module(info.name)
        except ImportError:  # an optional extra (dask, rosbags) missing: its module is tested where it is used
            continue
        if ">>>" in (m.__doc__ or "") or any(">>>" in (getattr(v, "__doc__", None) or "")
                                              for v in vars(m).values() if getattr(v, "__module__", None) == m.__name__):
            names.append(info.name)
    return names


NAMES = modules_with_examples()


def test_the_modules_with_examples_are_found():
    # the finder itself: these have examples today; a finder that finds none would make the test below vacuous
    assert {"dpsym.angles", "dpsym.intensity", "dpsym.truth", "dpsym.frontend"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_the_examples_run_as_written(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                          report=True)
    assert res.attempted > 0 and res.failed == 0, f"{name}: {res.failed} of {res.attempted} examples failed"
