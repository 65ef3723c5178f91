"""The FMUs in other masters: libcosim (OSP) from an OspSystemStructure.xml, Ecos for FMI 2 and 3.
Each master runs in its own process (a master that crashes must fail the test, not the session);
results are compared with fmpy's on the same grid."""

import json
import os
import shutil
import subprocess
import sys
from xml.etree import ElementTree

import numpy as np
from fmpy import simulate_fmu

from conftest import FMU2, FMU3, OSP_MD, ROOT, STEP, STOP

NAMES = ["force.heave.total", "force.heave.memory", "body.heave.position", "impulsive_added_mass.heave_heave"]
HERE = os.path.dirname(__file__)
OSP_EXAMPLE = os.path.join(ROOT, "examples", "osp")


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


def assert_series_equal(res, ref, names, n):
    """The first `n` values of each series of `res` equal `ref`'s to 1e-12 of its largest."""
    for name in names:
        scale = max(1.0, float(np.max(np.abs(ref[name]))))
        np.testing.assert_allclose(res[name], ref[name][:n], rtol=0, atol=1e-12 * scale, err_msg=name)


def assert_equal_to_fmpy(res, ref):
    n = len(res["time"])
    assert n >= int(round(STOP / STEP)), res["time"]
    np.testing.assert_allclose(res["time"], ref["time"][:n], rtol=0, atol=1e-12)
    assert_series_equal(res, ref, NAMES, n)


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


MOTION = ["position", "velocity", "acceleration"]
COUPLED = ["force.heave.total", "force.heave.memory", "impulsive_added_mass.heave_heave", "body.heave.acceleration"]


def jacobi_in_fmpy(steps, feedback=False):
    """What libcosim's algorithms do, by hand in fmpy: `vessel` in the default harmonic heave,
    `hydro` in input mode, stepped by the `(t, h)` of `steps`; after every step the vessel's
    motion goes to the hydro instance's inputs (and, with `feedback`, the hydro instance's total
    heave force to the vessel's force input), and the outputs are read between the step and that
    transfer."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(FMU2)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(FMU2)
    sims = {}
    for name in ("vessel", "hydro"):
        f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        sims[name] = f
    sims["hydro"].setInteger([vr["motion.heave.mode_number"]], [3])
    source = [vr[f"body.heave.{m}"] for m in MOTION]
    target = [vr[f"input.heave.{m}"] for m in MOTION]
    for f in sims.values():
        f.exitInitializationMode()

    def transfer():
        sims["hydro"].setReal(target, sims["vessel"].getReal(source))
        if feedback:
            sims["vessel"].setReal([vr["input.heave.force"]], sims["hydro"].getReal([vr["force.heave.total"]]))

    transfer()
    names = [f"{s}:{n}" for s in sims for n in COUPLED]
    out = {n: [] for n in names}

    def read():
        for n in names:
            s, v = n.split(":")
            out[n].append(sims[s].getReal([vr[v]])[0])

    read()
    for t, h in steps:
        for f in sims.values():
            f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        read()
        transfer()
    for f in sims.values():
        f.terminate()
        f.freeInstance()
    shutil.rmtree(unzipped, ignore_errors=True)
    return {n: np.array(v) for n, v in out.items()}


def assert_couples_the_vessel(res):
    """The host-side force `F* - M* a`, from the hydro instance's memory force and impulsive
    added mass with the vessel's own acceleration, is the vessel's force to 1e-3 of its range;
    the total force as transferred carries the acceleration held over the step."""
    vessel = np.asarray(res["vessel:force.heave.total"])
    span = float(np.ptp(vessel))
    host = (np.asarray(res["hydro:force.heave.memory"])
            - np.asarray(res["hydro:impulsive_added_mass.heave_heave"]) * np.asarray(res["vessel:body.heave.acceleration"]))
    assert np.max(np.abs(host - vessel)) <= 1e-3 * span, (np.max(np.abs(host - vessel)), span)
    lagged = np.max(np.abs(np.asarray(res["hydro:force.heave.total"]) - vessel))
    assert lagged > 0.05 * span, (lagged, span)
    return np.max(np.abs(host - vessel)) / span, lagged / span


def test_libcosim_drives_an_input_mode_instance_from_another_and_the_memory_force_couples_it():
    """examples/osp: the vessel's forced heave drives the hydro instance in input mode (chosen by
    its mode number). libcosim gives what the same fixed-step master gives by hand in fmpy, to
    1e-12; and the host-side force F* - M* a, from the hydro instance's memory force and
    impulsive added mass with the vessel's own acceleration, is the vessel's force to 1e-3 of its
    range, while the total force as transferred carries the acceleration held over the step."""
    root = ElementTree.parse(os.path.join(OSP_EXAMPLE, "OspSystemStructure.xml")).getroot()
    step = float(next(e for e in root.iter() if e.tag.endswith("BaseStepSize")).text)
    stop = 80 * step
    names = [f"{s}:{n}" for s in ("vessel", "hydro") for n in COUPLED]
    res = run_master("libcosim", OSP_EXAMPLE, repr(stop), repr(step), *names)
    n_steps = int(round(stop / step))
    ref = jacobi_in_fmpy([(k * step, step) for k in range(n_steps)])
    n = len(res["time"])
    assert n >= n_steps, res["time"]
    assert_series_equal(res, ref, names, n)
    assert_couples_the_vessel(res)


def test_libcosim_ecco_varies_the_step_and_the_hydro_instance_follows():
    """The same two instances under libcosim's adaptive ECCO algorithm, the vessel's velocity and
    the hydro instance's total heave force as the power bond: a different communication step
    almost every step (17 to 100 ms). libcosim gives what fmpy gives for the same sequence of
    steps, to 1e-12, and the host-side force couples the vessel as with fixed steps."""
    names = [f"{s}:{n}" for s in ("vessel", "hydro") for n in COUPLED]
    res = run_master("ecco", FMU2, repr(8.0), *names)
    t_ns = res["time_ns"]
    steps_ns = np.diff(t_ns)
    assert t_ns[-1] > 7.9e9, t_ns[-1]
    assert len(set(steps_ns.tolist())) > 0.9 * len(steps_ns) > 100, sorted(set(steps_ns.tolist()))[:20]
    assert steps_ns.min() < 0.5 * steps_ns.max(), (steps_ns.min(), steps_ns.max())
    ref = jacobi_in_fmpy([(a / 1e9, (b - a) / 1e9) for a, b in zip(t_ns, t_ns[1:])], feedback=True)
    assert_series_equal(res, ref, names, len(t_ns))
    print("host-side force off by %.1e of the range, the transferred total by %.1e" % assert_couples_the_vessel(res))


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
