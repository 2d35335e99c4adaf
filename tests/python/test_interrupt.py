"""Ctrl-C during a long C++ call (issue 14): ``symmetry``, the motion detector,
the ``dpsym symmetry`` command and the C++ programs stop within a fraction of a second of
SIGINT with the exception Python's handler raises, the module works after,
and a handler that does not raise leaves the result untouched. Each case
runs in a subprocess so that a late signal cannot reach pytest itself."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import dpsym

# A blank panorama row with mask none and the largest radius: every pixel
# grows to R = 32767, about 1e14 cells (hours); a stop can only come from SIGINT.
ENDLESS = "dict(mask='none', max_radius=32767, border='wrap')"


def python(code, timeout=120):
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


def test_ctrl_c_stops_symmetry_within_a_second_and_the_module_works_after():
    p = python(f"""
        import os, signal, threading, time
        import numpy as np
        import dpsym
        row = np.zeros((1, 65535), np.uint8)
        sent = []
        def ctrl_c():
            sent.append(time.perf_counter())
            os.kill(os.getpid(), signal.SIGINT)
        threading.Timer(0.3, ctrl_c).start()
        try:
            dpsym.symmetry(row, **{ENDLESS})
            print("finished")
        except KeyboardInterrupt:
            print("interrupted %.3f" % (time.perf_counter() - sent[0]))
        img = np.arange(7 * 40, dtype=np.uint8).reshape(7, 40) * 3
        print("after", int(dpsym.symmetry(img, threshold=90).S.sum()))
        """)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.split()
    assert lines[0] == "interrupted", p.stdout
    assert float(lines[1]) < 1.0, f"{lines[1]} s from SIGINT to KeyboardInterrupt"
    img = np.arange(7 * 40, dtype=np.uint8).reshape(7, 40) * 3
    assert lines[2:] == ["after", str(int(dpsym.symmetry(img, threshold=90).S.sum()))]


def test_ctrl_c_stops_the_motion_detector_and_the_refused_frame_changes_nothing():
    p = python(f"""
        import os, signal, threading
        import numpy as np
        import dpsym
        det = dpsym.MotionDetector(dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(**{ENDLESS})),
                                   motion=dpsym.MotionParams(reference_frames=1))
        threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            det.apply(np.zeros((1, 65535), np.uint8))  # the first frame: the reference
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", det.reference_count)
        """)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["interrupted", "0"], p.stdout + p.stderr


def test_a_handler_that_does_not_raise_leaves_the_call_running_to_the_same_result():
    p = python("""
        import os, signal, threading
        import numpy as np
        import dpsym
        hits = []
        signal.signal(signal.SIGINT, lambda *a: hits.append(1))
        rng = np.random.default_rng(9)
        img = np.repeat(rng.integers(0, 4, (1, 3001), dtype=np.uint8), 2, axis=0)
        args = dict(mask="none", max_radius=1500, border="wrap", threshold=400)
        threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        r = dpsym.symmetry(img, **args)
        threading.Event().wait(0.1)
        again = dpsym.symmetry(img, **args)
        print(len(hits), all(np.array_equal(a, b) for a, b in zip(r, again)), int(r.S.max()))
        """)
    assert p.returncode == 0, p.stderr
    hits, same, smax = p.stdout.split()
    assert hits == "1" and same == "True", p.stdout
    assert int(smax) > 128  # paths long enough to pass the kernels' polls


def _cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _interrupt(args, after):
    """Runs a program, sends SIGINT once it has used `after` s of CPU time;
    (returncode, stderr, seconds from SIGINT to its exit). Start-up (Python's
    imports) costs well under a second of CPU, so past 2 s a Python command
    is computing and SIGINT lands in DPS, not in an import."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(list(map(str, args)), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        while _cpu_seconds(proc.pid) < after:
            assert proc.poll() is None, proc.communicate()
            assert time.perf_counter() - t0 < 120
            time.sleep(0.02)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        err = proc.communicate(timeout=60)[1]
        return proc.returncode, err, time.perf_counter() - sent
    finally:
        proc.kill()


def endless_inputs(tmp_path, frames):
    """A folder of `frames` blank 1x65535 panoramas and a parameter file
    (mask none, the largest radius) on which DPS takes hours."""
    import cv2
    folder = tmp_path / "frames"
    folder.mkdir()
    for k in range(frames):
        assert cv2.imwrite(str(folder / f"{k}.png"), np.zeros((1, 65535), np.uint8))
    params = tmp_path / "endless.yml"
    dpsym.PipelineParams(symmetry=dpsym.SymmetryParams(mask="none", max_radius=32767, border="wrap")).save(params)
    return folder, params


def test_ctrl_c_stops_the_symmetry_command_with_exit_130_and_writes_nothing(tmp_path):
    folder, params = endless_inputs(tmp_path, 1)
    out = tmp_path / "S.png"
    code, err, late = _interrupt([sys.executable, "-m", "dpsym", "symmetry", folder / "0.png", "-o", out,
                                  "--params", params], after=2.0)
    assert code == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    assert late < 5.0, f"{late:.2f} s from SIGINT to the end of the command"
    assert not out.exists()


def test_ctrl_c_stops_the_track_command_mid_frame_keeping_its_outputs(tmp_path):
    folder, params = endless_inputs(tmp_path, 3)
    code, err, _ = _interrupt([sys.executable, "-m", "dpsym", "track", folder, "--panorama", "--params", params,
                               "-o", tmp_path / "out", "--no-video", "-q"], after=2.0)
    assert code == 130 and "interrupted" in err and "Traceback" not in err, err
    # the CSV was started and is kept: its header, no row for the interrupted frame 0
    lines = (tmp_path / "out" / "track.csv").read_text().splitlines()
    assert len(lines) == 1 and lines[0].startswith("frame,"), lines


CPP_TOOLS = [os.environ.get("DPSYM_SYMMETRY_TOOL"), os.environ.get("DPSYM_TRACK_TOOL")]


@pytest.mark.skipif(not all(CPP_TOOLS) and not os.environ.get("CI"),
                    reason="set DPSYM_SYMMETRY_TOOL and DPSYM_TRACK_TOOL (make test does)")
def test_ctrl_c_stops_the_cpp_programs_mid_frame_with_exit_130(tmp_path):
    assert all(CPP_TOOLS), "the C++ programs must be given in CI"
    folder, params = endless_inputs(tmp_path, 2)
    out = tmp_path / "S.png"
    code, err, late = _interrupt([CPP_TOOLS[0], "--params", params, folder / "0.png", out], after=0.5)
    assert code == 130 and "interrupted" in err, err
    assert late < 5.0 and not out.exists()
    csv_path = tmp_path / "t.csv"
    code, err, late = _interrupt([CPP_TOOLS[1], folder, "--panorama", "--params", params, "-o", csv_path,
                                  "--quiet"], after=0.5)
    assert code == 130, err
    assert late < 5.0, f"{late:.2f} s from SIGINT to the end"
    assert csv_path.read_text().splitlines()[1:] == []  # the interrupted frame 0 has no row


def test_the_helper_thread_is_kept_memory_stays_flat_and_a_forked_child_gets_its_own():
    # a new thread per call kept about 1 KB each in OpenCV (2.8 MB over 3000
    # calls); one helper per calling thread stays flat. After fork() the
    # helper's thread is gone: the child must make its own, not wait forever.
    p = python("""
        import os
        import numpy as np
        import dpsym
        def rss():
            with open("/proc/self/statm") as f:
                return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
        img = np.random.default_rng(1).integers(0, 256, (64, 1024), dtype=np.uint8)
        args = dict(threshold=60, border="wrap", max_radius=48)  # 1.6e7 cells: on the helper
        first = dpsym.symmetry(img, **args).S
        for i in range(3000):
            if i == 300:
                before = rss()
            dpsym.symmetry(img, **args)
        grown = rss() - before
        pid = os.fork()
        if pid == 0:
            os._exit(0 if np.array_equal(dpsym.symmetry(img, **args).S, first) else 3)
        _, status = os.waitpid(pid, 0)
        print(grown, os.waitstatus_to_exitcode(status))
        """, timeout=300)
    assert p.returncode == 0, p.stderr
    grown, child = map(int, p.stdout.split())
    assert grown < 1_000_000, f"resident memory grew by {grown} bytes over 2700 calls"
    assert child == 0
