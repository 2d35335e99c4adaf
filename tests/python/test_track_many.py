"""`dpsym track IN [IN ...]` on several inputs and the task runner it shares
with `map build` (dpsym.jobs): per-input folders whose files equal those of
one input at a time (-j 1, -j 2, a Dask LocalCluster), the usage errors of
several inputs (exit 2), one failing input (exit 1, one line naming it, the
others complete), and the worker processes ending with their parent on
SIGTERM (and by themselves when it is killed)."""

import os
import pickle
import signal
import subprocess
import sys
import time

import cv2
import numpy as np
import pytest

from dpsym import jobs
from dpsym.frames import StreamError

from synthetic_scene import panoramas
from cli_asserts import assert_usage


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


def write_folder(folder, frames):
    folder.mkdir(parents=True)
    for i, f in enumerate(frames):
        assert cv2.imwrite(str(folder / f"f{i:03d}.png"), f)
    return folder


def write_truth(path, n):
    """A truth in the simulator's format without people (n rows)."""
    with open(path, "w") as f:
        f.write("frame,time,people,gain,events\n")
        for i in range(n):
            f.write(f"{i},{i / 10},0,1.0,\n")
    return path


def failing_copy(folder, parent):
    """``folder``'s frames in ``parent/<its name>``, frame 5 of another size:
    the input fails at frame 5, once the work has started."""
    frames = [cv2.imread(str(p), cv2.IMREAD_UNCHANGED) for p in sorted(folder.iterdir())]
    frames[5] = frames[5][: frames[5].shape[0] // 2]
    return write_folder(parent / folder.name, frames)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("many")
    a = write_folder(d / "a", panoramas(12, start=40, step=23))
    b = write_folder(d / "b", panoramas(11, start=200, step=-17))
    return d, a, b


FLAGS = ["--panorama", "--fps", 10, "--tracker", "-q"]


def alone(d, x, tag):
    """`dpsym track x` on its own: its folder."""
    out = d / f"alone-{tag}" / f"{x.name}.track"
    p = run("track", x, *FLAGS, "-o", out)
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="module")
def one_at_a_time(inputs):
    d, a, b = inputs
    return {x.name: alone(d, x, "1") for x in (a, b)}


def assert_same_outputs(got, want, video=True):
    assert (got / "track.csv").read_bytes() == (want / "track.csv").read_bytes()
    assert (got / "track.csv").read_text().count("\n") > 10
    if video:
        def frames(p):
            cap, n = cv2.VideoCapture(str(p)), 0
            while cap.read()[0]:
                n += 1
            return n
        assert frames(got / "track.mp4") == frames(want / "track.mp4") > 10
    summary = (got / "summary.md").read_text()
    assert summary.startswith(f"# dpsym track {got.name[:-len('.track')]}")
    assert str(got.resolve() / "track.csv") in summary


@pytest.mark.parametrize("j", [1, 2])
def test_several_inputs_give_the_files_of_one_at_a_time(inputs, one_at_a_time, tmp_path, j):
    d, a, b = inputs
    p = run("track", a, b, *FLAGS[:-1], "-o", tmp_path / "many", "-j", j)
    assert p.returncode == 0, p.stderr
    for x in (a, b):
        assert_same_outputs(tmp_path / "many" / f"{x.name}.track", one_at_a_time[x.name])
    # one summary per input, in input order, and one line of the whole run
    assert p.stdout.index(f"# dpsym track {a.name}") < p.stdout.index(f"# dpsym track {b.name}")
    assert f"2 of 2 input(s) tracked ({j} process(es)" in p.stderr, p.stderr


def test_without_o_each_input_writes_its_own_folder_here(inputs, one_at_a_time, tmp_path):
    d, a, b = inputs
    p = run("track", a, b, *FLAGS, "--no-video", "-j", 2, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    for x in (a, b):
        got = tmp_path / f"{x.name}.track"
        assert (got / "track.csv").read_bytes() == (one_at_a_time[x.name] / "track.csv").read_bytes()
        assert not (got / "track.mp4").exists()


def test_a_dask_cluster_gives_the_files_of_one_at_a_time(inputs, one_at_a_time, tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="dask[distributed] is not installed")
    from dpsym.cli import main
    d, a, b = inputs
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        code = main(["track", str(a), str(b), *map(str, FLAGS), "-o", str(tmp_path / "dask"),
                     "--scheduler", cluster.scheduler_address])
        # a failing input on the cluster: the other complete, exit 1
        bad = failing_copy(b, tmp_path / "bad")
        failing = main(["track", str(a), str(bad), *map(str, FLAGS), "-o", str(tmp_path / "fail"),
                        "--scheduler", cluster.scheduler_address])
    assert code == 0
    for x in (a, b):
        assert_same_outputs(tmp_path / "dask" / f"{x.name}.track", one_at_a_time[x.name])
    assert failing == 1
    assert (tmp_path / "fail" / "a.track" / "summary.md").exists()
    assert len((tmp_path / "fail" / "b.track" / "track.csv").read_text().splitlines()) == 1 + 5


def test_one_failing_input_exits_1_naming_it_and_the_others_complete(inputs, one_at_a_time, tmp_path):
    d, a, b = inputs
    good = write_truth(tmp_path / "good.csv", 12)
    b_truth = write_truth(tmp_path / "b.csv", 11)
    bad = failing_copy(b, tmp_path / "bad")  # b's 11 frames, frame 5 of another size
    want = tmp_path / "alone" / "a.track"
    assert run("track", a, *FLAGS, "--truth", good, "-o", want).returncode == 0
    p = run("track", a, bad, *FLAGS[:-1], "--truth", good, "--truth", b_truth, "-o", tmp_path / "many", "-j", 2)
    assert p.returncode == 1, p.stderr
    failed = [ln for ln in p.stderr.splitlines() if ln.startswith("dpsym track: ") and " of 2 " not in ln]
    assert len(failed) == 1 and failed[0].startswith(f"dpsym track: {bad}: ") and "frame 5" in failed[0], p.stderr
    assert "its outputs keep the frames before it" in failed[0]  # a StreamError still, back from its worker
    assert "Traceback" not in p.stderr and "1 of 2 input(s) tracked" in p.stderr
    assert_same_outputs(tmp_path / "many" / "a.track", want)
    rows = (tmp_path / "many" / "b.track" / "track.csv").read_text().splitlines()
    assert len(rows) == 1 + 5  # the header and the frames before the failure
    assert not (tmp_path / "many" / "b.track" / "summary.md").exists()


def test_usage_errors_of_several_inputs(inputs, tmp_path):
    d, a, b = inputs
    other = write_folder(tmp_path / "other" / "a", panoramas(4))
    assert_usage(run("track", a, other, "--panorama", "-o", tmp_path / "o"), str(a), str(other), "a.track")
    assert_usage(run("track", a, b, "--panorama", "--csv", tmp_path / "t.csv"), "--csv", "one input")
    assert_usage(run("track", a, b, "--panorama", "--video", tmp_path / "t.mp4"), "--video")
    truth = write_truth(tmp_path / "t.csv", 12)
    assert_usage(run("track", a, b, "--panorama", "--truth", truth), "--truth is given 1 time(s) for 2 input(s)")
    assert_usage(run("track", a, "--panorama", "--truth", truth, "--truth", truth),
                 "--truth is given 2 time(s) for 1 input(s)")
    assert_usage(run("track", a, "0", "--panorama"), "camera 0")
    assert_usage(run("track", a, b, "--panorama", "-j", 0), "-j", ">= 1, got '0'")
    assert_usage(run("track", a, "--panorama", "-j", 0), "-j", ">= 1, got '0'")
    # every input is opened before any work: the missing one is named, nothing is written
    p = run("track", a, tmp_path / "missing", "--panorama", "-o", tmp_path / "none")
    assert_usage(p, "missing")
    assert not (tmp_path / "none").exists()


def test_no_dask_is_a_usage_error(inputs, tmp_path, monkeypatch):
    from dpsym.cli import main
    d, a, b = inputs
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails
    assert main(["track", str(a), str(b), "--panorama", "--scheduler", "tcp://127.0.0.1:1", "-o",
                 str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------ the task runner

def half(task, progress):
    if task == 0:
        raise ZeroDivisionError(f"task {task} fails")
    return 1 / task


@pytest.mark.parametrize("j", [1, 2])
def test_run_tasks_keeps_every_outcome_in_input_order(j):
    done = []
    out = jobs.run_tasks(half, [2, 0, 4, 5], jobs=j, name=lambda t: f"in{t}", keep_going=True,
                         progress=done.append, size=lambda r: 1)
    assert [o.name for o in out] == ["in2", "in0", "in4", "in5"]
    assert [o.result for o in out] == [0.5, None, 0.25, 0.2]
    assert [o.ok for o in out] == [True, False, True, True]
    assert isinstance(out[1].error, ZeroDivisionError)
    with pytest.raises(jobs.TaskError, match="^in0: task 0 fails$"):
        out[1].value()
    if j > 1:
        assert done == [1, 1, 1]  # one size per task that ended well


@pytest.mark.parametrize("j", [1, 2])
def test_run_tasks_without_keep_going_raises_the_first_failure_by_name(j):
    with pytest.raises(jobs.TaskError, match="^in0: task 0 fails$") as e:
        jobs.run_tasks(half, [2, 0, 4], jobs=j, name=lambda t: f"in{t}")
    assert e.value.index == 1 and isinstance(e.value.__cause__, ZeroDivisionError)


def test_an_error_that_does_not_pickle_comes_back_as_its_message():
    class Local(Exception):  # a class pickle cannot find by name
        pass
    assert isinstance(jobs._picklable(Local("lost class")), RuntimeError)
    assert str(jobs._picklable(Local("lost class"))) == "lost class"
    e = pickle.loads(pickle.dumps(StreamError("cut at frame 7", 7)))
    assert isinstance(e, StreamError) and e.frame == 7 and str(e) == "cut at frame 7"


def children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(x) for x in f.read().split()]
    except FileNotFoundError:
        return []


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not os.path.exists("/proc/self/task"), reason="reads /proc")
@pytest.mark.parametrize("command, sig, code", [
    ("track", signal.SIGTERM, 130), ("track", signal.SIGKILL, -signal.SIGKILL), ("map build", signal.SIGTERM, 130),
    ("map build", signal.SIGINT, 130), ("map build", signal.SIGKILL, -signal.SIGKILL)])
def test_workers_end_with_their_parent(tmp_path, command, sig, code):
    # blank rows of 65535 columns, no mask and the largest radius: about 1e14 cells a frame (hours, as
    # test_interrupt's), so only a signal ends the run
    blank = np.zeros((1, 65535), np.uint8)
    a = write_folder(tmp_path / "a", [blank] * 2)
    b = write_folder(tmp_path / "b", [blank] * 2)
    out = tmp_path / "out"
    out.mkdir()
    dps = ["--panorama", "--mask", "none", "--max-radius", "32767", "--border", "wrap", "-q", "-j", "2"]
    if command == "track":
        args = ["track", str(a), str(b), "--method", "symmetry", "--no-video", *dps, "-o", str(out / "o")]
    else:  # issue 25 class 7: Ctrl-C waited for the workers' recordings, SIGTERM left them running
        args = ["map", "build", str(a), str(b), *dps, "-o", str(out / "map.yml")]
    p = subprocess.Popen([sys.executable, "-m", "dpsym", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        deadline = time.monotonic() + 120
        while len(children(p.pid)) < 3 and time.monotonic() < deadline:  # 2 workers and the resource tracker
            time.sleep(0.2)
        workers = children(p.pid)
        assert len(workers) >= 3, workers
        time.sleep(2)  # the workers import dpsym and start their frames
        p.send_signal(sig)  # SIGTERM: the parent ends them; SIGKILL: they see it gone
        _, err = p.communicate(timeout=60)  # the workers hold its stderr open: they end first
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == code, err
    if sig != signal.SIGKILL:
        assert "interrupted" in err and "Traceback" not in err, err
    deadline = time.monotonic() + 10
    while any(alive(c) for c in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(alive(c) for c in workers), [c for c in workers if alive(c)]
    if command == "map build":  # no map, whole or half-written, and no temporary file left behind
        assert os.listdir(out) == []
