"""Files written whole or not at all, labels that round-trip, map files that
are checked before they are trusted (docs/hardening.md, "Files written";
docs/localisation.md, "Map files"; issue 25, classes 1-3).

A write is made to fail by the process's file size limit (RLIMIT_FSIZE, set
for the time of a test or in a child; Python ignores SIGXFSZ, so the write
fails with EFBIG instead of killing the process)."""

from __future__ import annotations

import contextlib
import os
import resource
import subprocess
import sys

import cv2
import numpy as np
import pytest

import dpsym
from dpsym.frames import CsvSink
from dpsym.truth import read_truth, write_truth


@contextlib.contextmanager
def file_size_limit(n):
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (n, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))


def leftovers(path):
    """The temporary files of writes of ``path`` (".<name>.*") still in its folder."""
    folder, name = os.path.split(os.fspath(path))
    return [f for f in os.listdir(folder) if f.startswith("." + name)]


def a_map(places, width=40):
    m = dpsym.PlaceMap()
    rng = np.random.default_rng(4)
    for i in range(places):
        m.add(rng.uniform(-1, 1, (1, width)), f"place {i}", (float(i), 2.0, 3.0))
    return m


# ---------------------------------------------------------------- 1. a failed write keeps the old file

@pytest.mark.parametrize("ext", [".yml", ".xml", ".json"])
def test_a_map_saved_over_another_under_a_file_size_limit_keeps_the_old_map(tmp_path, ext):
    path = tmp_path / ("map" + ext)
    a_map(3).save(path)
    before = path.read_bytes()
    bigger = a_map(300)
    with file_size_limit(len(before) + 4096):  # the old map fits, the new one does not
        with pytest.raises(RuntimeError, match=f"cannot write {path}: File too large"):
            bigger.save(path)
    assert path.read_bytes() == before
    assert len(dpsym.PlaceMap.load(path)) == 3
    assert leftovers(path) == []
    bigger.save(path)
    assert len(dpsym.PlaceMap.load(path)) == 300 and leftovers(path) == []


def test_a_parameter_file_saved_under_a_file_size_limit_keeps_the_old_one(tmp_path):
    path = tmp_path / "p.yml"
    dpsym.SymmetryParams(max_radius=9).save(path)
    before = path.read_bytes()
    with file_size_limit(32):
        with pytest.raises(RuntimeError, match="cannot write .*p.yml: File too large"):
            dpsym.PipelineParams().save(path)
    assert path.read_bytes() == before and leftovers(path) == []
    assert dpsym.SymmetryParams.load(path).max_radius == 9


def test_a_truth_file_written_under_a_file_size_limit_keeps_the_old_one(tmp_path):
    path = tmp_path / "truth.csv"
    write_truth(path, [{"frame": 0, "people": 0}])
    before = path.read_bytes()
    rows = [{"frame": i, "people": 1, "p0_bearing": 0.1 * i, "p0_width": 3.0} for i in range(2000)]
    with file_size_limit(len(before) + 1000):
        with pytest.raises(OSError, match="truth.csv: cannot write: File too large"):
            write_truth(path, rows)
    assert path.read_bytes() == before and leftovers(path) == []
    write_truth(path, rows)
    assert len(read_truth(path)) == 2000


def test_a_csv_sink_replaces_the_old_file_only_when_it_closes(tmp_path):
    path = tmp_path / "track.csv"
    path.write_text("frame,x\n0,old\n")
    with CsvSink(str(path), ["frame", "x"]) as sink:
        sink.write({"frame": 0, "x": 1})
        assert path.read_text() == "frame,x\n0,old\n"  # a kill now would keep the old file
    assert path.read_text() == "frame,x\n0,1\n" and leftovers(path) == []


def test_a_symbolic_link_is_followed_and_the_mode_kept(tmp_path):
    target, link = tmp_path / "real.csv", tmp_path / "link.csv"
    target.write_text("old\n")
    os.chmod(target, 0o640)
    link.symlink_to(target)
    with CsvSink(str(link), ["frame"]) as sink:
        sink.write({"frame": 5})
    assert link.is_symlink() and target.read_text() == "frame\n5\n"
    assert os.stat(target).st_mode & 0o777 == 0o640


def run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "dpsym", *map(str, args)], capture_output=True, text=True,
                          timeout=300, **kw)


def test_the_cli_writing_an_image_under_a_file_size_limit_keeps_the_old_one(tmp_path):
    rng = np.random.default_rng(1)
    img = tmp_path / "in.png"
    assert cv2.imwrite(str(img), rng.integers(0, 256, (64, 360), dtype=np.uint8))
    out = tmp_path / "S.png"
    out.write_bytes(b"the old image")
    # the symmetry image of noise compresses badly: well over 2000 bytes
    p = run("symmetry", img, "-o", out, "--max-radius", 8,
            preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (2000, resource.RLIM_INFINITY)))
    assert p.returncode == 1, p.stderr
    assert f"{out}: cannot write: File too large (any file there is left as it was)" in p.stderr, p.stderr
    assert out.read_bytes() == b"the old image" and leftovers(out) == []


# ---------------------------------------------------------------- 2. labels

LABELS = ['a"b', "[x", "{y", "a: b", "#c", "- x", "1", "true", "null", "", "\u00e9t\u00e9 \u2192 \U0001f3e0",
          '"opened', "'opened", "x'", "\\back", "<x>&amp;", "\u2192" * 341 + "x"]


@pytest.mark.parametrize("ext", [".yml", ".xml", ".json"])
def test_labels_round_trip_in_every_format(tmp_path, ext):
    m = dpsym.PlaceMap()
    for i, label in enumerate(LABELS):
        m.add(np.full((1, 8), float(i)), label)
    path = tmp_path / ("labels" + ext)
    m.save(path)
    assert dpsym.PlaceMap.load(path).labels == LABELS


@pytest.mark.parametrize("ext", [".yml", ".xml", ".json"])
def test_a_map_of_one_place_loads_in_every_format(tmp_path, ext):
    m = dpsym.PlaceMap()
    m.add(np.ones((1, 8)), "only", (1.0, 2.0, 3.0))
    m.save(tmp_path / ("one" + ext))
    back = dpsym.PlaceMap.load(tmp_path / ("one" + ext))
    assert back.labels == ["only"] and back.pose(0) == m.pose(0)


@pytest.mark.parametrize("label, why", [
    ("trailing ", "start or end with a space"),
    ("nul\0byte", "control character 0x00 at byte 3"),
    ("x" * 5000, "5000 bytes long: a label is at most 1024 bytes"),
    ("\u2192" * 342, "1026 bytes long"),
    ('"quoted"', "start and end with the same quote"),
    ("caf\udce9", "not valid UTF-8"),  # a byte that was not UTF-8, as os.fsdecode gives it
])
def test_labels_that_cannot_round_trip_are_refused_at_add(label, why):
    m = dpsym.PlaceMap()
    with pytest.raises(ValueError, match="label") as e:
        m.add(np.ones((1, 8)), label)
    assert why in str(e.value), e.value
    assert len(m) == 0


def test_labels_that_are_not_strings_name_the_file_and_the_place(tmp_path):
    path = tmp_path / "m.yml"
    a_map(2).save(path)
    text = path.read_text()
    assert "\n      - place 1\n" in text, text
    path.write_text(text.replace("- place 1\n", "- [x, y]\n"))
    with pytest.raises(RuntimeError, match=f"{path}, place 1: its label must be a string, got a sequence"):
        dpsym.PlaceMap.load(path)
    path.write_text(text.replace("- place 1\n", "- 12\n"))
    with pytest.raises(RuntimeError, match=f"{path}, place 1: its label must be a string"):
        dpsym.PlaceMap.load(path)


# ---------------------------------------------------------------- 3. map files trusted too far

def test_a_huge_declared_matrix_is_refused_before_it_is_allocated(tmp_path):
    path = tmp_path / "m.yml"
    a_map(1, width=8).save(path)
    text = path.read_text()
    huge = text.replace("width: 8", "width: 100000").replace("cols: 8", "cols: 100000")
    assert huge != text
    path.write_text(huge)
    with pytest.raises(TypeError, match=f"{path}: places.descriptors declares 1x100000 .* but its data holds 8 "
                                        "numbers"):
        dpsym.PlaceMap.load(path)


def test_a_map_cut_short_is_an_error_naming_the_file(tmp_path):
    path = tmp_path / "m.yml"
    a_map(4).save(path)
    text = path.read_text()
    path.write_text(text[: len(text) * 4 // 5])
    with pytest.raises((RuntimeError, TypeError, ValueError)) as e:
        dpsym.PlaceMap.load(path)
    assert str(path) in str(e.value) and "Assertion" not in str(e.value), e.value


def test_unknown_keys_and_a_wrong_width_are_errors(tmp_path):
    path = tmp_path / "m.yml"
    a_map(2, width=8).save(path)
    text = path.read_text()
    path.write_text(text.replace("   width: 8\n", "   width: 8\n   colour: red\n"))
    with pytest.raises(ValueError, match="colour is not a known key"):
        dpsym.PlaceMap.load(path)
    path.write_text(text.replace("   width: 8\n", "   width: 9\n"))
    with pytest.raises(TypeError, match="places.descriptors is 2x8: expected 2x9"):
        dpsym.PlaceMap.load(path)


def test_a_format_version_written_as_a_real_is_read(tmp_path):
    path = tmp_path / "m.yml"
    a_map(2).save(path)
    text = path.read_text()
    path.write_text(text.replace("dpsym_map_format: 2\n", "dpsym_map_format: 2.0\n")
                    .replace("dpsym_format: 1\n", "dpsym_format: 1.0\n"))
    assert dpsym.PlaceMap.load(path).labels == ["place 0", "place 1"]
    path.write_text(text.replace("dpsym_map_format: 2\n", "dpsym_map_format: 2.5\n"))
    with pytest.raises(ValueError, match="dpsym_map_format 2.5: this dpsym reads format 1 to 2"):
        dpsym.PlaceMap.load(path)


def test_writing_to_a_device_writes_it_and_never_replaces_it(tmp_path):
    """/dev/full is written directly (there is nothing to rename over), and a
    writer that fails on it leaves it a device: a VideoSink that could not
    open removed its 'temporary file', which for a device is the device."""
    import stat
    from dpsym.frames import StreamError, VideoSink
    from dpsym._files import write_text
    if not stat.S_ISCHR(os.stat("/dev/full").st_mode):
        pytest.skip("/dev/full is not a character device here")
    v = VideoSink("/dev/full")
    with pytest.raises(StreamError):
        v.write(np.zeros((8, 16), np.uint8))
    v.close()
    with pytest.raises(OSError, match="/dev/full: cannot write: No space left on device$"):
        write_text("/dev/full", "x" * 100000)
    with pytest.raises(RuntimeError, match="cannot write /dev/full: No space left on device$"):
        a_map(1).save("/dev/full")
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


@pytest.mark.skipif(not os.environ.get("DPSYM_SYMMETRY_TOOL"), reason="set DPSYM_SYMMETRY_TOOL (make test does)")
def test_the_cpp_symmetry_tool_under_a_file_size_limit_keeps_the_old_image(tmp_path):
    rng = np.random.default_rng(2)
    img = tmp_path / "in.png"
    assert cv2.imwrite(str(img), rng.integers(0, 256, (64, 200), dtype=np.uint8))
    out = tmp_path / "S.png"
    out.write_bytes(b"the old image")
    # restore_signals=False: SIGXFSZ stays ignored, so the write fails with EFBIG
    p = subprocess.run([os.environ["DPSYM_SYMMETRY_TOOL"], str(img), str(out)], capture_output=True, text=True,
                       timeout=300, restore_signals=False,
                       preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (2000, resource.RLIM_INFINITY)))
    assert p.returncode == 1, p.stderr
    assert f"cannot write {out}: File too large (any file there is left as it was)" in p.stderr, p.stderr
    assert out.read_bytes() == b"the old image" and leftovers(out) == []
    p = subprocess.run([os.environ["DPSYM_SYMMETRY_TOOL"], str(img), str(out)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert cv2.imread(str(out), cv2.IMREAD_UNCHANGED).shape == (64, 200)


@pytest.mark.skipif(os.geteuid() != 0, reason="needs root to write as another user")
def test_a_read_only_file_is_not_replaced():
    """A rename asks only the folder's permission: a file its owner made
    read-only would be replaced behind its back. As nobody (root writes
    anything), in a folder nobody may write."""
    import shutil
    import tempfile
    folder = tempfile.mkdtemp(prefix="dpsym_read_only_")
    try:
        os.chmod(folder, 0o777)
        paths = [os.path.join(folder, n) for n in ("summary.md", "track.csv")]
        for p in paths:
            with open(p, "w") as f:
                f.write("old\n")
            os.chown(p, 65534, 65534)
            os.chmod(p, 0o444)
        from dpsym.frames import InputError, write_text
        read, write = os.pipe()
        pid = os.fork()  # the child drops to nobody (the interpreter under /root is not nobody's to start)
        if pid == 0:
            out = []
            try:
                os.setgid(65534)
                os.setuid(65534)
                try:
                    write_text(paths[0], "new")
                    out.append("replaced")
                except PermissionError as e:
                    out.append(f"refused {e}")
                try:
                    CsvSink(paths[1], ["frame"]).close()
                    out.append("replaced")
                except InputError as e:
                    out.append(f"refused {e}")
            except BaseException as e:  # noqa: BLE001 - reported to the parent
                out.append(f"error {e!r}")
            os.write(write, "\n".join(out).encode())
            os._exit(0)
        os.close(write)
        with os.fdopen(read) as f:
            lines = f.read().splitlines()
        os.waitpid(pid, 0)
        assert len(lines) == 2 and all(line.startswith("refused") and "Permission denied" in line for line in lines), \
            lines
        for path in paths:
            assert open(path).read() == "old\n" and leftovers(path) == []
    finally:
        shutil.rmtree(folder)
