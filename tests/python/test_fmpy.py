"""fmpy drives both FMUs; results equal the Rust library run of the same configuration."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import FMU2, FMU3, ROOT, STEP, STOP, assert_close, enum_value, output_names, reference
from driver import Master


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_forced_heave_equals_the_library(fmu, md2):
    res = simulate_fmu(fmu, stop_time=STOP, output_interval=STEP)
    ref = reference()
    names = output_names(md2)
    assert_close(res, ref, ["time"] + names)
    # Physics-independent sanity: the body follows the prescribed harmonic heave.
    assert np.max(np.abs(res["body.heave.position"])) > 0


@pytest.mark.parametrize("fmu", [FMU2, FMU3], ids=["fmi2", "fmi3"])
def test_free_decay_equals_the_library(fmu, md2):
    free = enum_value(md2, "MotionMode", "free")
    params = {"motion.heave.initial_position": 0.1}
    try:
        ref = reference(params={**params, "motion.heave.mode": "free"})
    except subprocess.CalledProcessError as e:
        if "not available" in e.stderr:
            pytest.skip(f"the library does not support free motion yet: {e.stderr.strip()}")
        raise
    res = simulate_fmu(fmu, stop_time=STOP, output_interval=STEP, start_values={**params, "motion.heave.mode": free})
    assert_close(res, ref, ["time"] + output_names(md2))
    assert res["body.heave.position"][0] == pytest.approx(0.1)


def input_motion(t, a=0.05, w=1.2):
    return {
        "input.heave.position": a * math.sin(w * t),
        "input.heave.velocity": a * w * math.cos(w * t),
        "input.heave.acceleration": -a * w * w * math.sin(w * t),
    }


@pytest.mark.parametrize("version", [2, 3])
def test_input_mode_driven_by_a_python_master(version, unzipped, md2, tmpdir_path):
    n = int(round(STOP / STEP))
    grid = [k * STEP for k in range(n + 1)]
    csv_path = os.path.join(tmpdir_path, "in.csv")
    keys = list(input_motion(0.0))
    with open(csv_path, "w") as f:
        f.write("time," + ",".join(keys) + "\n")
        for t in grid:
            f.write(repr(t) + "," + ",".join(repr(v) for v in input_motion(t).values()) + "\n")
    mode = enum_value(md2, "MotionMode", "input")
    m = Master(version, unzipped[version], init=False)
    if version == 2:
        m.fmu.setupExperiment(startTime=0.0)
        m.fmu.enterInitializationMode()
        m.fmu.setInteger([m.vr["motion.heave.mode"]], [mode])
    else:
        m.fmu.enterInitializationMode(startTime=0.0)
        m.fmu.setInt64([m.vr["motion.heave.mode"]], [mode])
    m.set_real(input_motion(0.0))
    m.fmu.exitInitializationMode()
    names = output_names(md2)
    rows = [m.get_real(names)]
    for k in range(1, n + 1):
        m.set_real(input_motion(grid[k - 1]))
        m.step(STEP, t=grid[k - 1])
        rows.append(m.get_real(names))
    m.free()
    res = {name: np.array([r[i] for r in rows]) for i, name in enumerate(names)}
    ref = reference(params={"motion.heave.mode": "input"}, input_csv=csv_path)
    assert_close(res, ref, names)
    assert np.max(np.abs(res["body.heave.position"])) > 0


@pytest.mark.parametrize("version", [2, 3])
def test_inputs_that_are_not_one_motion_are_logged_once(version, unzipped, md2, capfd):
    """The heave position input left at 0 while velocity and acceleration follow a harmonic
    motion: one warning in the log naming the position, with debug logging on or off, the step
    that finds it returns Warning and the run goes on; the same run with the position connected
    logs none and every step returns OK."""
    mode = enum_value(md2, "MotionMode", "input")
    ok, warning = (0, 1)
    for connected in (True, False):
        for logging in (True, False):
            m = Master(version, unzipped[version], ints={"motion.heave.mode": mode}, logging=logging)
            capfd.readouterr()
            statuses = []
            for k in range(10):
                motion = input_motion(k * STEP)
                if not connected:
                    motion["input.heave.position"] = 0.0
                m.set_real(motion)
                statuses.append(m.step(STEP))
            out = capfd.readouterr()
            text = out.out + out.err
            m.free()
            if connected:
                assert "not the motion of one body" not in text, text
                assert statuses == [ok] * 10, statuses
            else:
                assert text.count("not the motion of one body") == 1, (logging, text)
                assert "input.heave.position changed by 0.000000e0 m" in text, text
                assert statuses.count(warning) == 1 and statuses.count(ok) == 9, statuses


@pytest.mark.parametrize("version", [2, 3])
def test_directional_derivative_matches_finite_differences(version, unzipped, md2):
    mode = enum_value(md2, "MotionMode", "input")
    m = Master(version, unzipped[version], ints={"motion.heave.mode": mode, "motion.sway.mode": mode})
    inputs = {"input.heave.velocity": 0.1, "input.heave.position": 0.02}
    m.set_real(inputs)
    m.step(STEP)
    # As a master does at each communication point: set the inputs, then ask for the derivative
    # at that input point (after a step the body of an input dof sits where the inputs say).
    m.set_real(inputs)
    forces = ["force.sway.total", "force.heave.total", "force.roll.total"]
    for known in ["input.sway.acceleration", "input.heave.acceleration"]:
        vu = [m.vr[n] for n in forces]
        d = m.fmu.getDirectionalDerivative(vu, [m.vr[known]], [1.0])
        da = 1e-3
        m.set_real({known: da})
        fp = np.array(m.get_real(forces))
        m.set_real({known: -da})
        fm = np.array(m.get_real(forces))
        m.set_real({known: 0.0})
        fd = (fp - fm) / (2 * da)
        np.testing.assert_allclose(d, fd, rtol=1e-6, atol=1e-6 * max(1.0, float(np.max(np.abs(fd)))))
        # It is minus the impulsive added mass column the FMU outputs.
        j = known.split(".")[1]
        m_col = m.get_real([f"impulsive_added_mass.{i}_{j}" for i in ("sway", "heave", "roll")])
        np.testing.assert_array_equal(d, [-x for x in m_col])
    m.free()


@pytest.mark.parametrize("version", [2, 3])
def test_state_round_trip_same_instance_other_instance_fresh_process(version, unzipped, md2, tmpdir_path):
    names = output_names(md2)
    a = Master(version, unzipped[version])
    a.step(STEP)
    get = a.fmu.getFMUstate if version == 2 else a.fmu.getFMUState
    setst = a.fmu.setFMUstate if version == 2 else a.fmu.setFMUState
    ser = a.fmu.serializeFMUstate if version == 2 else a.fmu.serializeFMUState
    state = get()
    blob = ser(state)
    t_saved = a.t
    for _ in range(3):
        a.step(STEP)
    expected = a.get_real(names)
    setst(state)
    a.t = t_saved
    for _ in range(3):
        a.step(STEP)
    assert [x.hex() for x in a.get_real(names)] == [x.hex() for x in expected]
    # Another instance in this process.
    blob_path = os.path.join(tmpdir_path, "state.bin")
    with open(blob_path, "wb") as f:
        f.write(bytes(blob))
    from driver import restore_and_continue

    other = restore_and_continue(version, unzipped[version], blob_path, t_saved, STEP, 3, names)
    assert [x.hex() for x in other] == [x.hex() for x in expected]
    # A fresh process.
    out = subprocess.run(
        [sys.executable, os.path.join(os.path.dirname(__file__), "driver.py"), str(version), unzipped[version], blob_path, repr(t_saved), repr(STEP), "3", *names],
        check=True, capture_output=True, text=True,
    ).stdout
    assert json.loads(out) == [x.hex() for x in expected]
    a.free()


@pytest.mark.parametrize("version", [2, 3])
def test_corrupt_and_truncated_blobs_are_rejected(version, unzipped):
    from fmpy.fmi1 import FMICallException

    m = Master(version, unzipped[version])
    get = m.fmu.getFMUstate if version == 2 else m.fmu.getFMUState
    ser = m.fmu.serializeFMUstate if version == 2 else m.fmu.serializeFMUState
    de = m.fmu.deSerializeFMUstate if version == 2 else m.fmu.deserializeFMUState
    blob = bytearray(ser(get()))
    for bad in (blob[: len(blob) // 2], blob[:-1], bytes(len(blob)), blob[:8] + bytes([blob[8] ^ 1]) + blob[9:]):
        with pytest.raises(FMICallException):
            de(bytes(bad))
    # Still usable afterwards.
    m.step(STEP)
    m.free()


@pytest.mark.parametrize("name", ["box.txt", "hull.txt"])
def test_offsets_files_from_the_resources_folder_equal_the_library(name, md2):
    """A relative section.offsets_file resolves in the FMU's resources folder."""
    offsets = enum_value(md2, "SectionShape", "offsets")
    res = simulate_fmu(FMU2, stop_time=0.2, output_interval=STEP,
                       start_values={"section.shape": offsets, "section.offsets_file": name})
    ref = reference(stop=0.2, params={"section.shape": "offsets",
                                      "section.offsets_file": os.path.join(ROOT, "fmu", "resources", name)})
    assert_close(res, ref, ["time"] + output_names(md2))
