"""atheris: the command line's argument and file handling. `dpsym.cli.main`
on fuzzed arguments (subcommands, flags, numbers, paths) and fuzzed parameter,
front-end, map and CSV files (poses, labels, truth) must return 0, 1 or 2 (or
exit 2 through argparse), never raise, never print a traceback, and a failed
`map build` must leave no file behind. Covers `symmetry`, `signature`,
`panorama`, `track` and `map build` / `map locate` / `map evaluate --map`
(on a folder of small panoramas and a map built from it at start-up). Run by
`make fuzz`."""

import contextlib
import io
import os
import sys
import tempfile

import atheris
import cv2
import numpy as np

with atheris.instrument_imports():
    import dpsym.cli

TMP = tempfile.mkdtemp(prefix="dpsym_fuzz_cli_")
IMAGE = os.path.join(TMP, "in.png")
cv2.imwrite(IMAGE, (np.arange(48 * 96) % 251).astype(np.uint8).reshape(48, 96))
# a recording of four 24x96 panoramas (an image folder) and its poses
FRAMES = os.path.join(TMP, "frames")
os.mkdir(FRAMES)
_rng = np.random.default_rng(0)
for _i in range(4):
    cv2.imwrite(os.path.join(FRAMES, f"f{_i}.png"), _rng.integers(0, 256, (24, 96), dtype=np.uint8))
POSES_TEXT = b"frame,x,y,heading,label\n0,0,0,0,a\n1,1,0,90,b\n2,2,0,180,c\n3,3,0,-90,d\n"
MAP = os.path.join(TMP, "map.yml")
with open(os.path.join(TMP, "poses.csv"), "wb") as _f:
    _f.write(POSES_TEXT)
with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
    _rc = dpsym.cli.main(["map", "build", FRAMES, "-o", MAP, "--panorama", "--poses",
                          os.path.join(TMP, "poses.csv"), "-q", "--max-radius", "8"])
assert _rc == 0 and os.path.exists(MAP), "the harness's map did not build"

FILE = os.path.join(TMP, "file")   # fuzzed contents in .yml, .json, .xml
CSV = os.path.join(TMP, "fuzz.csv")  # fuzzed or mutated poses / labels / truth
OUT_DIR = os.path.join(TMP, "out")
os.mkdir(OUT_DIR)
BUILT = os.path.join(OUT_DIR, "built.yml")
COMMANDS = [["symmetry", IMAGE, "-o", os.path.join(TMP, "S.png")],
            ["signature", IMAGE, "-o", os.path.join(TMP, "S.png")],
            ["panorama", IMAGE, "-o", os.path.join(TMP, "S.png")],
            ["track", IMAGE, "-o", os.path.join(TMP, "S.png")],
            ["map", "build", FRAMES, "-o", BUILT],
            ["map", "locate", FRAMES, "-o", os.path.join(TMP, "loc.csv")],
            ["map", "evaluate", "--queries", FRAMES, "-o", os.path.join(TMP, "eval.md")]]
FLAGS = ["--params", "--write-params", "--threshold", "--max-radius", "--band", "--border", "--mask", "--front-end",
         "--omnidir", "--polar", "--limit", "--axes", "--grey", "--reference", "--tracker", "--tracker-params",
         "--peaks", "--csv", "-o", "--width", "--height", "--error", "--method", "--smoothing", "--roi-width",
         # the map commands'
         "--map", "--poses", "--labels", "--truth", "--every", "--descriptor", "--bands", "--coefficients",
         "--candidates", "--sequence", "--sequence-method", "--override-map-settings", "--within", "--tolerance",
         "--plot", "--fps", "-k", "--panorama", "--start", "--end", "--queries", "-q"]
WORDS = ["seqslam", "viterbi", "axes", "symmetry", "column_means", "fourier", "wrap", "clip", "0.5,1", "nan",
         "-1", "1e400"]


def word(fdp):
    kind = fdp.ConsumeIntInRange(0, 10)
    if kind == 0:
        return FLAGS[fdp.ConsumeIntInRange(0, len(FLAGS) - 1)]
    if kind == 1:
        return str(fdp.ConsumeIntInRange(-3, 400))
    if kind == 2:
        return str(fdp.ConsumeFloat())
    if kind == 3:
        return FILE + [".yml", ".json", ".xml", ".png", ".csv"][fdp.ConsumeIntInRange(0, 4)]
    if kind == 4:
        return IMAGE
    if kind == 5:
        return os.path.join(TMP, "out" + [".png", ".csv", ".yml", ".tif", ".md", ".pdf"][fdp.ConsumeIntInRange(0, 5)])
    if kind == 6:
        return fdp.ConsumeUnicodeNoSurrogates(6)
    if kind == 7:
        return [CSV, MAP, FRAMES][fdp.ConsumeIntInRange(0, 2)]
    if kind == 8:
        return WORDS[fdp.ConsumeIntInRange(0, len(WORDS) - 1)]
    if kind == 9:
        return os.path.join(TMP, "missing", "x.yml")
    return "/dev/full"


def csv_text(fdp):
    """Valid poses, the poses with one field replaced, or fuzzed bytes."""
    kind = fdp.ConsumeIntInRange(0, 2)
    if kind == 0:
        return POSES_TEXT
    if kind == 1:
        fields = POSES_TEXT.split(b",")
        i = fdp.ConsumeIntInRange(0, len(fields) - 1)
        fields[i] = fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 12))
        return b",".join(fields)
    return fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 200))


def test_one_input(data):
    fdp = atheris.FuzzedDataProvider(data)
    text = fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 300))
    for ext in (".yml", ".json", ".xml"):
        with open(FILE + ext, "wb") as f:
            f.write(text)
    with open(CSV, "wb") as f:
        f.write(csv_text(fdp))
    command = COMMANDS[fdp.ConsumeIntInRange(0, len(COMMANDS) - 1)]
    argv = list(command)
    if command[0] == "map":
        if command[1] != "build":  # the good map or the fuzzed file
            argv += ["--map", [MAP, FILE + ".yml", FILE + ".json"][fdp.ConsumeIntInRange(0, 2)]]
        if fdp.ConsumeBool():
            argv += ["--panorama"]
        if command[1] == "build" and fdp.ConsumeBool():
            argv += ["--poses", CSV]
        if command[1] != "build" and fdp.ConsumeBool():
            argv += ["--truth", CSV]
    argv += [word(fdp) for _ in range(fdp.ConsumeIntInRange(0, 8))]
    if any("\0" in a for a in argv):
        return  # the operating system cannot pass a NUL in an argument
    for name in os.listdir(OUT_DIR):
        os.remove(os.path.join(OUT_DIR, name))
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = dpsym.cli.main(argv)
        except SystemExit as e:  # argparse's usage errors
            rc = e.code
    if rc not in (0, 1, 2):
        raise AssertionError(f"exit {rc!r} for {argv}: {err.getvalue()}")
    if "Traceback" in err.getvalue():
        raise AssertionError(f"a traceback for {argv}: {err.getvalue()}")
    left = os.listdir(OUT_DIR)
    if rc != 0 and left and argv[:2] == ["map", "build"] and "-o" not in argv[5:] and "--output" not in argv[5:]:
        raise AssertionError(f"exit {rc} left {left} behind for {argv}: {err.getvalue()}")


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
