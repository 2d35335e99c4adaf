"""What the command-line tests assert of a command that fails: its exit
code, one line on stderr (no traceback), and the words that line names;
and `run` / `ok`, the command run as a user runs it and its success.

    p = subprocess.run([sys.executable, "-m", "dpsym", "map", "locate"], capture_output=True, text=True)
    assert_usage(p, "--map")
"""

import subprocess
import sys


def run(*args):
    """`python -m dpsym ARGS` (each argument str()-ed), its output captured."""
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=600)


def ok(p):
    """``p`` exited 0 (its stderr otherwise); returns it."""
    assert p.returncode == 0, p.stderr
    return p


def assert_one_line(p, code, *words):
    """Exit ``code``, one line on stderr, no traceback, every word in that line."""
    assert p.returncode == code, f"exit {p.returncode}\n{p.stderr}"
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    for w in words:
        assert w in lines[0], lines[0]


def assert_usage(p, *words):
    """Bad usage: exit 2, one line, no traceback, every word in it."""
    assert_one_line(p, 2, *words)
