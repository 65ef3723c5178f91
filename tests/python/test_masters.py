"""The FMUs in other masters: libcosim (OSP) from an OspSystemStructure.xml, Ecos for FMI 2 and 3.
Each master runs in its own process (a master that crashes must fail the test, not the session);
results are compared with fmpy's on the same grid."""

import json
import os
import shutil
import subprocess
import sys

import numpy as np
from fmpy import simulate_fmu

from conftest import FMU2, FMU3, OSP_MD, STEP, STOP

NAMES = ["force.heave.total", "force.heave.memory", "body.heave.position", "impulsive_added_mass.heave_heave"]
HERE = os.path.dirname(__file__)


def run_master(*args):
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.path.join(sys.prefix, "lib") + ":" + env.get("LD_LIBRARY_PATH", "")
    r = subprocess.run([sys.executable, os.path.join(HERE, "masters.py"), *args], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, f"master exited with {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    line = next(l for l in r.stdout.splitlines() if l.startswith("RESULT "))
    return json.loads(line[len("RESULT "):])


OSP_SYSTEM = """<?xml version="1.0" encoding="UTF-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>{step}</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="hydro" source="accpot.fmu">
      <InitialValues>
{initial_values}
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections/>
</OspSystemStructure>
"""


def run_libcosim(tmpdir_path, params):
    """The FMI 2 FMU in libcosim with `params` as the OspSystemStructure's initial values."""
    shutil.copy(FMU2, tmpdir_path)
    shutil.copy(OSP_MD, tmpdir_path)
    kind = {int: "Integer", float: "Real"}
    values = "\n".join(
        f'        <InitialValue variable="{k}"><{kind[type(v)]} value="{v!r}"/></InitialValue>'
        for k, v in params.items()
    )
    with open(os.path.join(tmpdir_path, "OspSystemStructure.xml"), "w") as f:
        f.write(OSP_SYSTEM.format(step=STEP, initial_values=values))
    return run_master("libcosim", tmpdir_path, repr(STOP), repr(STEP), *NAMES)


def assert_equal_to_fmpy(res, ref):
    n = len(res["time"])
    assert n >= int(round(STOP / STEP)), res["time"]
    np.testing.assert_allclose(res["time"], ref["time"][:n], rtol=0, atol=1e-12)
    for name in NAMES:
        scale = max(1.0, float(np.max(np.abs(ref[name]))))
        np.testing.assert_allclose(res[name], ref[name][:n], rtol=0, atol=1e-12 * scale, err_msg=name)


def test_libcosim_runs_the_fmi2_fmu_from_an_osp_system_structure(tmpdir_path):
    res = run_libcosim(tmpdir_path, {"section.radius": 9.5})
    ref = simulate_fmu(FMU2, stop_time=STOP, output_interval=STEP, start_values={"section.radius": 9.5})
    assert_equal_to_fmpy(res, ref)


# A free heave decay from 0.3 m, chosen through the Integer twin of the enumeration
# motion.heave.mode (libcosim and Ecos skip enumeration variables).
FREE_DECAY = {"motion.heave.mode_number": 4, "motion.heave.initial_position": 0.3}
FREE_DECAY_FMPY = {"motion.heave.mode": 4, "motion.heave.initial_position": 0.3}


def test_libcosim_chooses_the_motion_mode_by_its_item_number(tmpdir_path):
    res = run_libcosim(tmpdir_path, FREE_DECAY)
    free = simulate_fmu(FMU2, stop_time=STOP, output_interval=STEP, start_values=FREE_DECAY_FMPY)
    assert_equal_to_fmpy(res, free)
    # Not the default harmonic heave about the same mean position: the body falls back freely.
    harmonic = simulate_fmu(FMU2, stop_time=STOP, output_interval=STEP,
                            start_values={"motion.heave.initial_position": 0.3})
    n = len(res["time"])
    moved = np.max(np.abs(np.asarray(res["body.heave.position"]) - harmonic["body.heave.position"][:n]))
    assert moved > 1e-2, moved


def test_ecos_runs_both_fmus_like_fmpy():
    # The radius as in the libcosim test, and the free decay through the motion mode's number.
    cases = [
        ({"section.radius": 9.5},
         simulate_fmu(FMU2, stop_time=STOP, output_interval=STEP, start_values={"section.radius": 9.5})),
        (FREE_DECAY, simulate_fmu(FMU2, stop_time=STOP, output_interval=STEP, start_values=FREE_DECAY_FMPY)),
    ]
    for fmu in (FMU2, FMU3):
        for params, ref in cases:
            res = run_master("ecos", fmu, json.dumps(params), repr(STOP), repr(STEP), *NAMES)
            for name in NAMES:
                # Ecos accumulates t += h; its end time differs from fmpy's n*h in the last bits.
                scale = max(1.0, float(np.max(np.abs(ref[name]))))
                assert abs(res[name] - ref[name][-1]) <= 1e-9 * scale, (fmu, params, name, res[name], ref[name][-1])
