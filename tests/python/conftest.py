# Shared fixtures of the Python module's tests: the qsphere executable and data folder ctest
# passes (QSPHERE_EXE, QSPHERE_DATA), a runner for the CLI, and the reference particle.
import json
import os
import subprocess

import pytest

import qsphere

EXE = os.environ.get("QSPHERE_EXE", "qsphere")
DATA = os.environ.get("QSPHERE_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "data"))


def cli(*args, stdin=None, check=True):
    """Runs `qsphere args` and returns its stdout (text)."""
    r = subprocess.run([EXE, "--quiet", *map(str, args)], input=stdin, capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"qsphere {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}")
    return r


def cli_json(*args):
    return json.loads(cli(*args).stdout)


@pytest.fixture(scope="session")
def data():
    return DATA


@pytest.fixture(scope="session")
def reference_path():
    return os.path.join(DATA, "particles", "reference.json")


@pytest.fixture(scope="session")
def reference(reference_path):
    return qsphere.Particle(reference_path)


def same(ours, cli_value, ignore=("wall_time_s",), path="$"):
    """Asserts that a dict from the module equals the CLI's JSON: the same keys, the same numbers
    bit for bit (JSON holds 17 significant digits), numpy arrays against lists. Keys in `ignore`
    are skipped at any depth (machine-dependent values)."""
    import numpy as np

    if isinstance(ours, dict):
        assert isinstance(cli_value, dict), path
        a = {k for k in ours if k not in ignore}
        b = {k for k in cli_value if k not in ignore}
        assert a == b, (path, a ^ b)
        for k in a:
            same(ours[k], cli_value[k], ignore, f"{path}.{k}")
    elif isinstance(ours, np.ndarray):
        theirs = np.array(cli_value)
        assert ours.shape == theirs.shape, path
        assert np.array_equal(ours, theirs.astype(ours.dtype)), path
    elif isinstance(ours, list):
        assert isinstance(cli_value, list) and len(ours) == len(cli_value), path
        for i, (x, y) in enumerate(zip(ours, cli_value)):
            same(x, y, ignore, f"{path}[{i}]")
    else:
        assert ours == cli_value, (path, ours, cli_value)
