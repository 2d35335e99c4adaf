"""Issue 25 ("Hardening II"), class 8: what the programs and the binding say
when something fails. A remapper too large for the memory names its width,
height and size (it named neither); `dpsym-track` prints dpsym's message
alone, as `dpsym track` does (it printed OpenCV's text with a header path,
line and error code). (The rule for errors raised inside OpenCV itself is
tested in C++: tests/cpp/test_hardening.cpp, MessageOf.)"""

import os
import subprocess
import sys

import cv2
import numpy as np
import pytest


TOOL = os.environ.get("DPSYM_TRACK_TOOL")

LIMITED = r"""
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # 3 GiB: the tables of 32766x32766 take 16 GB
import dpsym
unwrap = dpsym.PolarUnwrap((160, 120), 20, 110)
try:
    dpsym.PanoramaRemapper(unwrap, (320, 240), width=32766, height=32766)
except MemoryError as e:
    print("MemoryError:", e)
    sys.exit(0)
print("no error")
sys.exit(1)
"""


@pytest.mark.skipif(sys.platform != "linux", reason="an address-space limit (RLIMIT_AS) of Linux")
def test_a_remapper_too_large_for_the_memory_names_its_size():
    p = subprocess.run([sys.executable, "-c", LIMITED], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    msg = p.stdout.strip()
    assert "32766x32766 panorama (width x height)" in msg, msg
    assert "16.1 GB" in msg and "smaller width or height" in msg, msg  # 15 bytes a pixel, bilinear
    assert ".hpp" not in msg and "OpenCV(" not in msg, msg


def no_rim_folder(tmp_path):
    rng = np.random.default_rng(0)
    folder = tmp_path / "frames"
    folder.mkdir()
    for k in range(3):  # noise: no mirror rim for the default front end to find
        cv2.imwrite(str(folder / f"{k:04d}.png"), rng.integers(0, 256, (240, 320), dtype=np.uint8))
    return folder


@pytest.mark.skipif(not TOOL and not os.environ.get("CI"),
                    reason="set DPSYM_TRACK_TOOL to the built dpsym-track (make test does)")
def test_dpsym_track_says_what_dpsym_track_in_python_says(tmp_path):
    assert TOOL, "DPSYM_TRACK_TOOL must be set in CI"
    folder = no_rim_folder(tmp_path)
    cpp = subprocess.run([TOOL, str(folder), "--method", "symmetry", "-o", str(tmp_path / "o.csv"), "-q"],
                         capture_output=True, text=True, timeout=300)
    py = subprocess.run([sys.executable, "-m", "dpsym", "track", str(folder), "--method", "symmetry", "-o",
                         str(tmp_path / "py"), "-q"], capture_output=True, text=True, timeout=300)
    assert cpp.returncode == 1 and py.returncode == 1, (cpp.stderr, py.stderr)
    for text in (cpp.stderr, py.stderr):
        assert ".hpp" not in text and "error: (-" not in text and "OpenCV(" not in text, text
        assert "in function" not in text, text
    want = "no mirror rim found in the 320x240 image"
    assert want in cpp.stderr and want in py.stderr
    # the same sentence in both, up to the end of dpsym's message (each program then adds its own hint)
    cpp_msg = cpp.stderr[cpp.stderr.index(want):].split(" (the polar front end")[0]
    py_msg = py.stderr[py.stderr.index(want):].split("; give the ring")[0]
    assert cpp_msg == py_msg
