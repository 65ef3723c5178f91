"""Misuse from a host: every wrong call gives fmi2Error/fmi3Error with a logged message and the
host keeps running (ctypes for NULLs, fmpy for the rest)."""

import ctypes
import os

import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import FMU2, FMU3, enum_value
from driver import Master

ERROR = 3


def lib(unzipped, version):
    platform = "linux64" if version == 2 else "x86_64-linux"
    return ctypes.CDLL(os.path.join(unzipped[version], "binaries", platform, "accpot.so"))


def test_null_pointers_through_ctypes(unzipped):
    so = lib(unzipped, 2)
    so.fmi2Instantiate.restype = ctypes.c_void_p
    so.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    so.fmi2GetReal.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    so.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    assert so.fmi2Instantiate(b"x", 1, b"{guid}", None, None, 0, 0) is None
    assert so.fmi2DoStep(None, 0.0, 0.1, 0) == ERROR
    assert so.fmi2GetReal(None, None, 3, None) == ERROR
    so.fmi2FreeInstance(None)
    so3 = lib(unzipped, 3)
    so3.fmi3DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_bool] + [ctypes.c_void_p] * 4
    assert so3.fmi3DoStep(None, 0.0, 0.1, False, None, None, None, None) == ERROR
    so3.fmi3InstantiateCoSimulation.restype = ctypes.c_void_p
    assert so3.fmi3InstantiateCoSimulation(None, None, None, False, False, False, False, None, 0, None, None, None) is None


@pytest.mark.parametrize("version", [2, 3])
def test_null_value_arrays_on_a_live_instance(version, unzipped, capfd):
    m = Master(version, unzipped[version])
    so = lib(unzipped, version)
    name = "fmi2GetReal" if version == 2 else "fmi3GetFloat64"
    f = getattr(so, name)
    if version == 2:
        f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
        assert f(m.fmu.component, None, 2, None) == ERROR
    else:
        f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t]
        assert f(m.fmu.component, None, 2, None, 2) == ERROR
    m.step(0.05)
    m.free()


def messages(capfd):
    out = capfd.readouterr()
    return out.out + out.err


@pytest.mark.parametrize("version", [2, 3])
def test_out_of_order_calls(version, unzipped, capfd):
    m = Master(version, unzipped[version], init=False)
    with pytest.raises(FMICallException):
        m.step(0.05)
    with pytest.raises(FMICallException):
        m.fmu.exitInitializationMode()
    assert "not allowed in Instantiated" in messages(capfd)
    m.fmu.freeInstance()


def test_wrong_guid_and_token(unzipped, md2, md3, capfd):
    s = FMU2Slave(guid="{bad}", unzipDirectory=unzipped[2], modelIdentifier="accpot", instanceName="a")
    with pytest.raises(Exception):
        s.instantiate()
    assert "GUID mismatch" in messages(capfd)
    s3 = FMU3Slave(guid="{bad}", unzipDirectory=unzipped[3], modelIdentifier="accpot", instanceName="a")
    with pytest.raises(Exception):
        s3.instantiate()
    assert "instantiation token" in messages(capfd)


@pytest.mark.parametrize("version", [2, 3])
def test_unknown_value_reference_and_nan_inputs(version, unzipped, capfd):
    m = Master(version, unzipped[version])
    get = m.fmu.getReal if version == 2 else m.fmu.getFloat64
    set_ = m.fmu.setReal if version == 2 else m.fmu.setFloat64
    with pytest.raises(FMICallException):
        get([987654])
    assert "unknown value reference 987654" in messages(capfd)
    for bad in (float("nan"), float("inf")):
        with pytest.raises(FMICallException):
            set_([m.vr["input.heave.acceleration"]], [bad])
        assert "input.heave.acceleration" in messages(capfd)
    m.step(0.05)
    m.free()


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_invalid_parameters_fail_with_the_parameter_named(fmu, md2, capfd):
    for start, expect in (
        ({"section.radius": -1.0}, "section.radius"),
        ({"mesh.body_panels": 4}, "mesh.body_panels"),
        ({"section.shape": enum_value(md2, "SectionShape", "offsets"), "section.offsets_file": "missing.txt"}, "missing.txt"),
    ):
        with pytest.raises(Exception):
            simulate_fmu(fmu, stop_time=0.1, output_interval=0.05, start_values=start)
        text = messages(capfd)
        assert expect in text, (start, text)


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_a_malformed_offsets_file_is_an_error_naming_the_line(fmu, md2, tmpdir_path, capfd):
    path = os.path.join(tmpdir_path, "bad.txt")
    with open(path, "w") as f:
        f.write("# a contour with a typo\n-5 0\n0 -5\n5 O\n-5 0\n")
    start = {"section.shape": enum_value(md2, "SectionShape", "offsets"), "section.offsets_file": path}
    with pytest.raises(Exception):
        simulate_fmu(fmu, stop_time=0.05, output_interval=0.05, start_values=start)
    text = messages(capfd)
    assert "bad.txt" in text and "line 4" in text, text


@pytest.mark.parametrize("version", [2, 3])
def test_a_step_that_fails_numerically_is_an_error_and_the_host_survives(version, unzipped, capfd):
    """A heave amplitude of four radii lifts the circle out of the water within a few steps."""
    m = Master(version, unzipped[version], params={"motion.heave.amplitude": 40.0, "motion.ramp_time": 0.0})
    with pytest.raises(FMICallException):
        for _ in range(200):
            m.step(0.05)
    text = messages(capfd)
    assert "DoStep" in text and "error" in text.lower(), text
    # The instance refuses to go on, but a reset brings it back.
    with pytest.raises(FMICallException):
        m.step(0.05)
    m.fmu.reset()
    m.fmu.freeInstance()
