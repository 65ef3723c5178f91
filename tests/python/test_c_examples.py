"""The C examples: the native API program and the dlopen FMI 2.0 master, built with gcc and run
(also under valgrind); the master is compiled against the official headers plus the Rust
declarations of the exports, so a drifting signature fails to compile. The runs take the paper's
four-wavelength free surface (a parameter each program sets before initialisation) rather than
the default eight, which keeps the valgrind runs short."""

import os
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import FMPY_HEADERS, FMU2, LIBACCPOT, ROOT, vrs

STEPS, H = 4, 0.05
FS_WAVELENGTHS = 4.0
CFLAGS = ["-std=c11", "-Wall", "-Wextra", "-Werror", "-g"]
VALGRIND = shutil.which("valgrind")


def exports_header(out_dir):
    path = os.path.join(out_dir, "fmi2_exports.h")
    subprocess.run(
        ["cbindgen", "--quiet", "--config", "examples/c/fmi_exports.toml", "src/fmi/fmi2.rs", "--output", path],
        cwd=ROOT, check=True,
    )
    return path


def build_master(out_dir, include_dir):
    exe = os.path.join(out_dir, "fmi2_master")
    r = subprocess.run(
        ["gcc", *CFLAGS, "-I" + FMPY_HEADERS, "-I" + include_dir, "-DACCPOT_CHECK_EXPORTS",
         os.path.join(ROOT, "examples", "c", "fmi2_master.c"), "-ldl", "-o", exe],
        capture_output=True, text=True,
    )
    return exe, r


def parse(out):
    rows = [l.split(",") for l in out.strip().splitlines()]
    series = np.array([float(v) for t, v in rows if t not in ("restored", "version")])
    return series, dict((t, v) for t, v in rows if t in ("restored", "version"))


@pytest.fixture(scope="module")
def reference_force():
    return simulate_fmu(
        FMU2, stop_time=STEPS * H, output_interval=H, start_values={"mesh.fs_wavelengths": FS_WAVELENGTHS}
    )["force.heave.total"]


def run(cmd, valgrind=False):
    if valgrind:
        cmd = [VALGRIND, "-q", "--error-exitcode=99", "--leak-check=full", "--errors-for-leak-kinds=definite", *cmd]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{cmd}: {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r.stdout


@pytest.mark.parametrize("valgrind", [False, pytest.param(True, marks=pytest.mark.skipif(not VALGRIND, reason="no valgrind"))])
def test_native_api_program(tmpdir_path, reference_force, valgrind):
    exe = os.path.join(tmpdir_path, "accpot_demo")
    libdir = os.path.dirname(LIBACCPOT)
    subprocess.run(
        ["gcc", *CFLAGS, "-I" + os.path.join(ROOT, "include"), os.path.join(ROOT, "examples", "c", "accpot_demo.c"),
         "-L" + libdir, "-laccpot", "-Wl,-rpath," + libdir, "-o", exe],
        check=True,
    )
    series, extra = parse(run([exe, str(STEPS), str(H), f"mesh.fs_wavelengths={FS_WAVELENGTHS}"], valgrind))
    np.testing.assert_allclose(series, reference_force, rtol=1e-12)
    assert float(extra["restored"]) == series[-1]
    assert extra["version"]


@pytest.mark.parametrize("valgrind", [False, pytest.param(True, marks=pytest.mark.skipif(not VALGRIND, reason="no valgrind"))])
def test_fmi2_master_loads_the_fmu_binary(tmpdir_path, unzipped, md2, reference_force, valgrind):
    exe, r = build_master(tmpdir_path, os.path.dirname(exports_header(tmpdir_path)))
    assert r.returncode == 0, r.stderr
    binary = os.path.join(unzipped[2], "binaries", "linux64", "accpot.so")
    uri = "file://" + os.path.join(unzipped[2], "resources")
    v = vrs(md2)
    out = run(
        [exe, binary, md2.guid, uri, str(v["force.heave.total"]), str(STEPS), str(H), f"{v['mesh.fs_wavelengths']}={FS_WAVELENGTHS}"],
        valgrind,
    )
    series, extra = parse(out)
    np.testing.assert_allclose(series, reference_force, rtol=1e-12)
    assert float(extra["restored"]) == series[-1]


def test_a_drifting_signature_fails_to_compile(tmpdir_path):
    header = exports_header(tmpdir_path)
    text = open(header).read()
    assert "fmi2Real communicationStepSize" in text
    with open(header, "w") as f:
        f.write(text.replace("fmi2Real communicationStepSize", "float communicationStepSize"))
    _, r = build_master(tmpdir_path, tmpdir_path)
    assert r.returncode != 0 and "conflicting types for 'fmi2DoStep'" in r.stderr.replace("‘", "'").replace("’", "'"), r.stderr


def test_fmpy_example_writes_a_png(tmpdir_path):
    import sys

    png = os.path.join(tmpdir_path, "forced_heave.png")
    subprocess.run([sys.executable, os.path.join(ROOT, "examples", "fmpy_forced_heave.py"), "0.5", png], check=True, capture_output=True)
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("version", [2, 3])
def test_rust_declarations_of_every_export_agree_with_the_official_header(tmpdir_path, version):
    import re

    header = os.path.join(tmpdir_path, f"fmi{version}_exports.h")
    subprocess.run(
        ["cbindgen", "--quiet", "--config", "examples/c/fmi_exports.toml", f"src/fmi/fmi{version}.rs", "--output", header],
        cwd=ROOT, check=True,
    )
    declared = set(re.findall(rf"\b(fmi{version}\w+)\(", open(header).read()))
    official = set(re.findall(rf"FMI{version}_Export\s+fmi{version}\w+TYPE\s+(fmi{version}\w+);",
                              open(os.path.join(FMPY_HEADERS, f"fmi{version}Functions.h")).read()))
    assert declared == official
    src = os.path.join(tmpdir_path, "check.c")
    with open(src, "w") as f:
        f.write(f'#include "fmi{version}Functions.h"\n#include "fmi{version}_exports.h"\n')
    r = subprocess.run(["gcc", *CFLAGS, "-I" + FMPY_HEADERS, "-I" + tmpdir_path, "-c", src, "-o", src + ".o"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
