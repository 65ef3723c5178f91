"""The two accpot instances of examples/osp under libcosim's adaptive ECCO algorithm.

"vessel" (the paper's forced heave at the defaults) drives "hydro" in input mode (position,
velocity and acceleration), and the hydro instance's total heave force goes back to the vessel's
force input: the vessel's heave velocity and that force are the power bond whose energy residual
sets ECCO's step. Prints the steps ECCO took and how closely the host-side force F* - M* a (the
hydro instance's memory force and impulsive added mass with the vessel's own acceleration)
follows the vessel's force, and saves a plot of the step lengths and the forces.

    fmu/build.sh
    LD_LIBRARY_PATH=.venv/lib .venv/bin/python examples/osp/ecco_coupling.py [STOP] [OUTPUT.png]

(libcosimpy needs the venv's lib directory, which holds its TBB, on the library path.)
`tests/python/test_masters.py` runs `run` and replays its steps in fmpy.
"""

import os
import sys

NS = 1_000_000_000
ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
FMU = os.path.join(ROOT, "target", "fmu", "accpot.fmu")


def run(fmu, stop, names):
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



def main():
    import numpy as np

    stop = float(sys.argv[1]) if len(sys.argv) > 1 else 8.0
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "target", "fmu", "ecco_coupling.png")
    names = ["vessel:force.heave.total", "vessel:body.heave.acceleration", "hydro:force.heave.total",
             "hydro:force.heave.memory", "hydro:impulsive_added_mass.heave_heave"]
    res = run(FMU, stop, names)
    t = np.asarray(res["time_ns"]) / NS
    h = np.diff(t)
    vessel = np.asarray(res["vessel:force.heave.total"])
    host = (np.asarray(res["hydro:force.heave.memory"])
            - np.asarray(res["hydro:impulsive_added_mass.heave_heave"]) * np.asarray(res["vessel:body.heave.acceleration"]))
    span = float(np.ptp(vessel))
    print(f"ECCO: {len(h)} steps to t = {t[-1]:.3f} s, {len(set(np.diff(res['time_ns'])))} different lengths, "
          f"{1e3 * h.min():.1f} to {1e3 * h.max():.1f} ms")
    print(f"host-side force F* - M* a against the vessel's: {np.max(np.abs(host - vessel)) / span:.1e} of its range; "
          f"the transferred total force: {np.max(np.abs(np.asarray(res['hydro:force.heave.total']) - vessel)) / span:.1e}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    ax[0].step(t[1:], 1e3 * h, where="pre")
    ax[0].set_ylabel("ECCO step [ms]")
    ax[0].set_title("accpot vessel + hydro instances under libcosim's ECCO")
    base = vessel[0]
    ax[1].plot(t, (vessel - base) / 1e3, label="vessel: total heave force")
    ax[1].plot(t, (host - base) / 1e3, "--", label="hydro: F* - M* a (vessel's a)")
    ax[1].plot(t, (np.asarray(res["hydro:force.heave.total"]) - base) / 1e3, ":", label="hydro: total, as transferred")
    ax[1].set_ylabel("heave force - initial [kN/m]")
    ax[1].set_xlabel("t [s]")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print(f"plot: {png}")


if __name__ == "__main__":
    main()
