"""The typed Python API: mypy sees every signature through the shipped stub
(``__init__.pyi`` + ``py.typed``) and the inline hints of the pure-Python
modules. A user's script type-checks, and the mistakes in a wrong one are
found (so the check can fail)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent / "typing"
pytest.importorskip("mypy")


def mypy(*args, cwd):
    # run outside the source tree so the installed package (with its stub) is what mypy sees
    env = dict(os.environ, MYPY_CACHE_DIR=os.devnull)
    return subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--hide-error-context",
                           "--no-error-summary", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, env=env, timeout=600)


def test_a_users_script_type_checks(tmp_path):
    p = mypy(HERE / "example_ok.py", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr


def test_mistakes_are_found_where_they_are(tmp_path):
    p = mypy(HERE / "example_bad.py", cwd=tmp_path)
    assert p.returncode == 1, p.stdout + p.stderr
    lines = sorted(int(m.group(1)) for m in re.finditer(r"example_bad\.py:(\d+): error", p.stdout))
    assert lines == [6, 7, 8], p.stdout


def test_the_package_type_checks_against_its_own_stub(tmp_path):
    # every pure-Python module of the installed package, checked against the stub of the compiled ones
    p = mypy("-p", "dpsym", cwd=tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
