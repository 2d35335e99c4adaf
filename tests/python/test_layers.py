"""The package's layers (docs/architecture.md) on the installed package: the
import-linter contracts of pyproject.toml hold, they break when a library
module imports the command line (so the check can fail), and nothing below
the command line prints, exits or reads the terminal."""

import ast
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

import dpsym

pytest.importorskip("importlinter")

ROOT = pathlib.Path(__file__).resolve().parents[2]
PACKAGE = pathlib.Path(dpsym.__file__).parent


def lint(cwd, pythonpath=None):
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    tool = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    return subprocess.run([tool, str(ROOT / "pyproject.toml"), "--no-cache", "--no-logo"], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=300)


def test_the_layer_contracts_hold_on_the_installed_package(tmp_path):
    p = lint(tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "Contracts: 3 kept, 0 broken." in p.stdout, p.stdout


@pytest.mark.parametrize("module, line, broken", [
    ("track.py", "from . import cli  # an upward import", "dpsym layers"),
    ("frames.py", "import argparse", "no argparse"),
    ("evaluate/demo.py", "from . import motion", "no import cycle"),
])
def test_the_contracts_break_on_an_upward_import_argparse_or_a_cycle(tmp_path, module, line, broken):
    copy = tmp_path / "site" / "dpsym"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / module
    target.write_text(target.read_text() + f"\n{line}\n")
    if module == "evaluate/demo.py":  # and motion imports demo back: a cycle inside dpsym.evaluate
        motion = copy / "evaluate" / "motion.py"
        motion.write_text(motion.read_text() + "\nfrom . import demo\n")
    p = lint(tmp_path, pythonpath=tmp_path / "site")
    assert p.returncode != 0, p.stdout
    assert str(copy) in subprocess.run([sys.executable, "-c", "import dpsym; print(dpsym.__file__)"],
                                       env={**os.environ, "PYTHONPATH": str(tmp_path / "site")},
                                       capture_output=True, text=True, cwd=tmp_path).stdout
    broken_lines = [ln for ln in p.stdout.splitlines() if ln.endswith("BROKEN")]
    assert any(broken in ln for ln in broken_lines) or broken in p.stdout.split("Broken contracts")[-1], p.stdout


def _calls_below_the_cli(path: pathlib.Path, root: pathlib.Path = PACKAGE) -> list:
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    found = []

    def visit(node):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Compare) and \
                isinstance(node.test.left, ast.Name) and node.test.left.id == "__name__":
            return  # a module run as a script (python -m dpsym._stub) may write its output
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else None
            dotted = ast.unparse(f) if isinstance(f, ast.Attribute) else ""
            if name in ("print", "exit", "quit", "input", "breakpoint") or \
                    dotted in ("sys.exit", "sys.stdout.write", "sys.stderr.write", "os._exit"):
                found.append(f"{path.relative_to(root)}:{node.lineno}: {ast.unparse(node)[:60]}")
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def test_nothing_below_the_command_line_prints_exits_or_reads_the_terminal():
    modules = [p for p in PACKAGE.rglob("*.py")
               if "cli" not in p.relative_to(PACKAGE).parts and p.name != "__main__.py"]
    assert len(modules) >= 15, modules  # the library, the simulator and the evaluations are there
    found = [c for p in modules for c in _calls_below_the_cli(p)]
    assert found == []


def test_the_check_finds_a_print(tmp_path):
    p = tmp_path / "x.py"
    p.write_text("import sys\ndef f():\n    print('x')\n    sys.exit(1)\nif __name__ == '__main__':\n    print(2)\n")
    assert [c.split(":")[1] for c in _calls_below_the_cli(p, tmp_path)] == ["3", "4"]
