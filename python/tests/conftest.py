"""Shared pieces of the Python module's tests: the repository, the command-line tool, running it."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs the radmatch tool (RADMATCH_BINARY, default build/radmatch) and returns the CompletedProcess."""
    binary = pathlib.Path(os.environ.get("RADMATCH_BINARY", ROOT / "build" / "radmatch"))
    if not binary.exists():
        pytest.fail(f"{binary}: no radmatch tool to compare with (build it, or set RADMATCH_BINARY)")

    def run(*args, check=True):
        result = subprocess.run([str(binary), *map(str, args)], capture_output=True, text=True)
        if check and result.returncode not in (0, 1):
            raise AssertionError(f"radmatch {' '.join(map(str, args))}: exit {result.returncode}: {result.stderr}")
        return result

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """The report of a radmatch command run with --json -."""

    def run(*args):
        return json.loads(cli(*args, "--json", "-").stdout)

    return run


@pytest.fixture(scope="session")
def synthetic_general():
    """examples/synthetic-general/: the correspondences (x1, x2), the sizes and the truth."""
    folder = ROOT / "examples" / "synthetic-general"
    rows = np.loadtxt(folder / "matches.txt", usecols=(0, 1, 2, 3))
    truth = json.loads((folder / "truth.json").read_text())
    sizes = [(im["width"], im["height"]) for im in truth["images"]]
    return {"file": folder / "matches.txt", "x1": rows[:, :2], "x2": rows[:, 2:], "sizes": sizes, "truth": truth}


def size_arg(size):
    return f"{size[0]}x{size[1]}"
