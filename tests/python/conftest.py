"""Shared paths and helpers for the FMU tests (run by tests/python/run.sh)."""

import csv
import io
import os
import shutil
import subprocess
import tempfile

import numpy as np
import pytest
from fmpy import extract, read_model_description

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU2 = os.path.join(ROOT, "target", "fmu", "accpot.fmu")
FMU3 = os.path.join(ROOT, "target", "fmu", "accpot_fmi3.fmu")
OSP_MD = os.path.join(ROOT, "target", "fmu", "accpot_OspModelDescription.xml")
BUILD = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
REFERENCE = os.path.join(BUILD, "release", "examples", "reference_csv")
LIBACCPOT = os.path.join(BUILD, "release", "libaccpot.so")
FMPY_HEADERS = os.path.join(os.path.dirname(__import__("fmpy").__file__), "c-code")

# Short runs: the solver's internal step costs milliseconds.
STOP = 0.5
STEP = 0.05


def reference(stop=STOP, step=STEP, params=None, input_csv=None):
    """The Rust library run of the same configuration, as {name: array}."""
    args = [REFERENCE, repr(stop), repr(step)]
    args += [f"{k}={v}" for k, v in (params or {}).items()]
    if input_csv:
        args += ["--input", input_csv]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = list(csv.reader(io.StringIO(out)))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(rows[0])}


def _units():
    md = read_model_description(FMU2)
    units = {v.name: v.unit or (v.declaredType.unit if v.declaredType else None) for v in md.modelVariables}
    units["time"] = "s"
    return units


def assert_close(actual, expected, names, rtol=1e-12, what=""):
    """Each column equal to rtol relative to the largest magnitude among the expected columns of
    the same unit (at least 1): a sway force that is round-off noise next to a heave force of
    1.6e6 N/m is compared at the force level, not at its own."""
    units = _units()
    scale_of = {}
    for n in expected:
        u = units.get(n)
        scale_of[u] = max(scale_of.get(u, 1.0), float(np.max(np.abs(expected[n]))))
    for n in names:
        a, e = np.asarray(actual[n], dtype=float), np.asarray(expected[n], dtype=float)
        assert a.shape == e.shape, f"{what}{n}: {a.shape} vs {e.shape}"
        scale = scale_of[units.get(n)]
        err = float(np.max(np.abs(a - e)))
        assert err <= rtol * scale, f"{what}{n}: max deviation {err:g} (scale {scale:g})"


def output_names(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


def vrs(md):
    return {v.name: v.valueReference for v in md.modelVariables}


@pytest.fixture(scope="session")
def md2():
    return read_model_description(FMU2)


@pytest.fixture(scope="session")
def md3():
    return read_model_description(FMU3)


@pytest.fixture(scope="session")
def unzipped():
    """Each FMU extracted once: {2: dir, 3: dir}."""
    dirs = {2: extract(FMU2), 3: extract(FMU3)}
    yield dirs
    for d in dirs.values():
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture()
def tmpdir_path():
    d = tempfile.mkdtemp(prefix="accpot_test_")
    yield d
    shutil.rmtree(d, ignore_errors=True)


def enum_value(md, type_name, item):
    t = next(t for t in md.typeDefinitions if t.name == type_name)
    return next(int(i.value) for i in t.items if i.name == item)
