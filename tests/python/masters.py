"""Run the FMU in libcosim (libcosimpy) or Ecos (ecospy) and print the results as JSON.

Run as a separate process by test_masters.py, so that a crash of a master cannot take the test
session down: `python masters.py libcosim CASE_DIR STOP STEP NAME...` (CASE_DIR holds
OspSystemStructure.xml, which names the FMUs and sets the parameters), `python masters.py ecos FMU PARAMS STOP STEP NAME...` (PARAMS
a JSON object of parameter values) or `python masters.py ecco FMU STOP NAME...` (the vessel and
hydro instances of examples/osp under libcosim's adaptive ECCO algorithm).
"""

import json
import os
import sys
from xml.etree import ElementTree

NS = 1_000_000_000


def libcosim(case_dir, stop, step, names):
    """NAME is `variable` (of the simulator `hydro`) or `simulator:variable`."""
    from fmpy import read_model_description
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    # Every simulator of these cases is an accpot FMU: the first one's variables serve for all.
    root = ElementTree.parse(os.path.join(case_dir, "OspSystemStructure.xml")).getroot()
    source = next(e for e in root.iter() if e.tag.endswith("Simulator")).get("source")
    md = read_model_description(os.path.join(case_dir, source))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ex = CosimExecution.from_osp_config_file(osp_path=case_dir)
    series = []
    for n in names:
        sim, var = n.split(":") if ":" in n else ("hydro", n)
        i = ex.slave_index_from_instance_name(sim)
        assert i is not None, f"no simulator named {sim}"
        series.append((n, i, vr[var]))
    obs = CosimObserver.create_time_series()
    ex.add_observer(obs)
    for _, i, r in series:
        obs.start_time_series(i, r, CosimVariableType.REAL)
    n_steps = int(round(stop / step))
    assert ex.simulate_until(int(round(stop * NS))), "simulate_until failed"
    result = {}
    for n, i, r in series:
        times, _steps, values = obs.time_series_real_samples(i, r, from_step=0, sample_count=n_steps + 1)
        result["time"] = [t / NS for t in times]
        result[n] = [float(x) for x in values]
    return result


def ecco(fmu, stop, names):
    """`vessel` (the default forced heave) drives `hydro` (input mode) as in examples/osp, and
    `hydro`'s total heave force goes back to `vessel`'s force input: the vessel's velocity and
    that force are the power bond whose energy residual sets libcosim's ECCO step (its first
    connection out of each simulator). Returns the step's times and the outputs at them."""
    from fmpy import read_model_description
    from libcosimpy.CosimAlgorithm import CosimAlgorithm, EccoParams
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    params = EccoParams(safety_factor=0.8, step_size=0.02, min_step_size=0.005, max_step_size=0.1,
                        min_change_rate=0.2, max_change_rate=1.5, abs_tolerance=500.0, rel_tolerance=0.1,
                        p_gain=0.2, i_gain=0.15)
    algorithm = CosimAlgorithm.create_ecco_algorithm(params)
    ex = CosimExecution.from_algorithm(algorithm)
    index = {name: ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name=name)) for name in ("vessel", "hydro")}
    assert index == {"vessel": 0, "hydro": 1}, index
    assert ex.integer_initial_value(index["hydro"], vr["motion.heave.mode_number"], 3)
    for m in ("velocity", "position", "acceleration"):
        assert ex.connect_real_variables(index["vessel"], vr[f"body.heave.{m}"], index["hydro"], vr[f"input.heave.{m}"]) == 0
    assert ex.connect_real_variables(index["hydro"], vr["force.heave.total"], index["vessel"], vr["input.heave.force"]) == 0
    assert algorithm.add_power_bond(index["vessel"], vr["body.heave.velocity"], vr["input.heave.force"],
                                    index["hydro"], vr["force.heave.total"], vr["input.heave.velocity"]) == 0
    obs = CosimObserver.create_time_series()
    ex.add_observer(obs)
    series = []
    # ECCO reads the bond's inputs too, which only an observer exposes for reading.
    bond_inputs = ["vessel:input.heave.force", "hydro:input.heave.velocity"]
    for n in names + [b for b in bond_inputs if b not in names]:
        sim, var = n.split(":")
        series.append((n, index[sim], vr[var]))
        obs.start_time_series(index[sim], vr[var], CosimVariableType.REAL)
    from libcosimpy._internal import get_last_error_message

    assert ex.simulate_until(int(round(stop * NS))), f"simulate_until failed: {get_last_error_message()}"
    result = {}
    for n, i, r in series:
        times, _steps, values = obs.time_series_real_samples(i, r, from_step=0, sample_count=100_000)
        result["time_ns"] = [int(t) for t in times]
        result[n] = [float(x) for x in values]
    return result


def ecos(fmu, params, stop, step, names):
    from ecospy import EcosSimulation, EcosSimulationStructure

    ss = EcosSimulationStructure()
    ss.add_model("hydro", fmu)
    ss.add_parameter_set("p", {f"hydro::{k}": v for k, v in json.loads(params).items()})
    n_steps = int(round(stop / step))
    with EcosSimulation(structure=ss, step_size=step) as sim:
        sim.init(parameter_set="p")
        sim.step(n_steps)
        values = {n: sim.get_real(f"hydro::{n}") for n in names}
        sim.terminate()
    return values


if __name__ == "__main__":
    which, path, *rest = sys.argv[1:]
    if which == "libcosim":
        stop, step, *names = rest
        result = libcosim(path, float(stop), float(step), names)
    elif which == "ecco":
        stop, *names = rest
        result = ecco(path, float(stop), names)
    else:
        params, stop, step, *names = rest
        result = ecos(path, params, float(stop), float(step), names)
    print("RESULT " + json.dumps(result))
