"""Run the FMU in libcosim (libcosimpy) or Ecos (ecospy) and print the results as JSON.

Run as a separate process by test_masters.py, so that a crash of a master cannot take the test
session down: `python masters.py libcosim CASE_DIR STOP STEP NAME...` (CASE_DIR holds
OspSystemStructure.xml, which names the FMUs and sets the parameters), `python masters.py ecos FMU PARAMS STOP STEP NAME...` (PARAMS
a JSON object of parameter values) or `python masters.py ecco FMU STOP NAME...` (the vessel and
hydro instances of examples/osp under libcosim's adaptive ECCO algorithm,
examples/osp/ecco_coupling.py).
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
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples", "osp"))
        from ecco_coupling import run

        result = run(path, float(stop), names)
    else:
        params, stop, step, *names = rest
        result = ecos(path, params, float(stop), float(step), names)
    print("RESULT " + json.dumps(result))
