"""The FMUs as archives: checkers, exported symbols, generated files."""

import os
import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile

from fmpy.validation import validate_fmu

from conftest import FMU2, FMU3, FMPY_HEADERS, OSP_MD, ROOT


def test_fmpy_validate_reports_no_problem():
    for fmu in (FMU2, FMU3):
        assert validate_fmu(fmu) == [], fmu


def test_fmutool_check_passes():
    for fmu in (FMU2, FMU3):
        r = subprocess.run(["fmutool", "-input", fmu, "-check"], capture_output=True, text=True)
        text = r.stdout + r.stderr
        assert r.returncode == 0, text
        assert "No semantic error" in text, text


def standard_functions(header):
    text = open(os.path.join(FMPY_HEADERS, header)).read()
    return set(re.findall(r"FMI[23]_Export\s+fmi[23]\w+TYPE\s+(fmi[23]\w+);", text))


def exported(fmu, platform):
    with zipfile.ZipFile(fmu) as z:
        data = z.read(f"binaries/{platform}/accpot.so")
    path = fmu + "." + platform + ".so"
    with open(path, "wb") as f:
        f.write(data)
    try:
        out = subprocess.run(["nm", "-D", "--defined-only", path], check=True, capture_output=True, text=True).stdout
    finally:
        os.remove(path)
    return {line.split()[-1] for line in out.splitlines() if line.split()[1] in "TtDdBbRr"}


def test_exported_symbols_equal_the_standard_lists():
    fmi2 = standard_functions("fmi2Functions.h")
    fmi3 = standard_functions("fmi3Functions.h")
    assert len(fmi2) == 44 and len(fmi3) > 70
    assert exported(FMU2, "linux64") == fmi2
    assert exported(FMU3, "x86_64-linux") == fmi3


def test_archive_layout():
    for fmu, platform in ((FMU2, "linux64"), (FMU3, "x86_64-linux")):
        with zipfile.ZipFile(fmu) as z:
            names = z.namelist()
        assert "modelDescription.xml" in names
        assert f"binaries/{platform}/accpot.so" in names
        assert "resources/box.txt" in names and "resources/hull.txt" in names
        assert "documentation/index.html" in names
        assert all("\\" not in n for n in names)


def test_osp_model_description_names_existing_variables():
    root = ET.parse(OSP_MD).getroot()
    refs = [e.get("ref") for e in root.iter() if e.tag.endswith("Variable")]
    names = {v.get("name") for v in ET.parse(zipfile.ZipFile(FMU2).open("modelDescription.xml")).getroot().iter("ScalarVariable")}
    assert refs and set(refs) <= names


def test_c_header_is_not_stale(tmp_path):
    out = tmp_path / "accpot.h"
    subprocess.run(["cbindgen", "--config", "cbindgen.toml", "--crate", "accpot", "--output", str(out), "--quiet"], cwd=ROOT, check=True)
    assert out.read_text() == open(os.path.join(ROOT, "include", "accpot.h")).read(), "include/accpot.h is stale: regenerate it with cbindgen"


def test_model_structure_declares_the_acceleration_feedthrough():
    """FMI 2 by 1-based index, FMI 3 by value reference: every force total depends on every
    input acceleration; wave elevations depend on no input."""
    for fmu in (FMU2, FMU3):
        root = ET.parse(zipfile.ZipFile(fmu).open("modelDescription.xml")).getroot()
        variables = [v for v in root.find("ModelVariables")]
        name = lambda v: v.get("name")
        if fmu == FMU2:
            key = {str(i + 1): name(v) for i, v in enumerate(variables)}
            unknowns = root.find("ModelStructure/Outputs").findall("Unknown")
            ref = "index"
        else:
            key = {v.get("valueReference"): name(v) for v in variables}
            unknowns = root.find("ModelStructure").findall("Output")
            ref = "valueReference"
        deps = {key[u.get(ref)]: {key[d] for d in u.get("dependencies", "").split()} for u in unknowns}
        accelerations = {f"input.{d}.acceleration" for d in ("sway", "heave", "roll")}
        for d in ("sway", "heave", "roll"):
            assert accelerations <= deps[f"force.{d}.total"], fmu
            assert not (accelerations & deps[f"force.{d}.memory"]), fmu
        assert deps["wave.1.elevation"] == set()
        outputs = [name(v) for v in variables if v.get("causality") == "output"]
        assert sorted(deps) == sorted(outputs)


def test_binaries_need_only_the_platform_c_runtime(unzipped):
    allowed = ("linux-vdso", "libc.so", "libm.so", "libgcc_s.so", "ld-linux", "libdl.so", "libpthread.so", "librt.so")
    for version, platform in ((2, "linux64"), (3, "x86_64-linux")):
        out = subprocess.run(["ldd", os.path.join(unzipped[version], "binaries", platform, "accpot.so")],
                             check=True, capture_output=True, text=True).stdout
        libs = [line.split()[0] for line in out.splitlines() if line.strip()]
        assert libs and all(l.startswith(allowed) or l.startswith("/lib") for l in libs), libs
