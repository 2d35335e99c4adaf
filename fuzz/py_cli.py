"""atheris: the command line's argument and file handling. `dpsym.cli.main`
on fuzzed arguments (subcommands, flags, numbers, paths) and fuzzed parameter
and front-end files must return 0, 1 or 2 (or exit 2 through argparse),
never raise. Run by `make fuzz`."""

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
FILE = os.path.join(TMP, "file")
COMMANDS = ["symmetry", "signature", "panorama", "track"]
FLAGS = ["--params", "--write-params", "--threshold", "--max-radius", "--band", "--border", "--mask", "--front-end",
         "--omnidir", "--polar", "--limit", "--axes", "--grey", "--reference", "--tracker", "--tracker-params",
         "--peaks", "--csv", "-o", "--width", "--height", "--error", "--method", "--smoothing", "--roi-width"]


def word(fdp):
    kind = fdp.ConsumeIntInRange(0, 7)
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
        return os.path.join(TMP, "out" + [".png", ".csv", ".yml", ".tif"][fdp.ConsumeIntInRange(0, 3)])
    if kind == 6:
        return fdp.ConsumeUnicodeNoSurrogates(6)
    return "/dev/full"


def test_one_input(data):
    fdp = atheris.FuzzedDataProvider(data)
    text = fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 300))
    for ext in (".yml", ".json", ".xml"):
        with open(FILE + ext, "wb") as f:
            f.write(text)
    argv = [COMMANDS[fdp.ConsumeIntInRange(0, len(COMMANDS) - 1)], IMAGE, "-o", os.path.join(TMP, "S.png")]
    argv += [word(fdp) for _ in range(fdp.ConsumeIntInRange(0, 8))]
    if any("\0" in a for a in argv):
        return  # the operating system cannot pass a NUL in an argument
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


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()
