"""Drive the accpot FMU with fmpy for the paper's forced heave of the half-submerged circle
(R = 10 m, 0.1 m at 1.6 rad/s) and save a plot of the forces and the motion.

    fmu/build.sh && .venv/bin/python examples/fmpy_forced_heave.py [STOP] [OUTPUT.png]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
FMU = os.path.join(ROOT, "target", "fmu", "accpot.fmu")


def main():
    stop = float(sys.argv[1]) if len(sys.argv) > 1 else 8.0
    png = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "target", "fmu", "forced_heave.png")
    outputs = [
        "body.heave.position", "body.heave.acceleration", "force.heave.total", "force.heave.hydrostatic",
        "force.heave.phi_t", "force.heave.memory", "impulsive_added_mass.heave_heave",
    ]
    res = simulate_fmu(FMU, stop_time=stop, output_interval=0.05, output=outputs,
                       start_values={"motion.heave.amplitude": 0.1, "motion.heave.frequency": 1.6})
    t = res["time"]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, res["body.heave.position"], label="heave position [m]")
    ax[0].plot(t, res["body.heave.acceleration"], label="heave acceleration [m/s2]")
    ax[0].legend()
    ax[0].set_title("Forced heave of a half-submerged circle, R = 10 m (accpot FMU in fmpy)")
    dyn = res["force.heave.total"] - res["force.heave.hydrostatic"][0]
    ax[1].plot(t, dyn / 1e3, label="total - initial hydrostatic")
    ax[1].plot(t, res["force.heave.phi_t"] / 1e3, label="from -rho phi_t")
    ax[1].plot(t, (res["force.heave.memory"] - res["force.heave.hydrostatic"][0]) / 1e3, "--", label="memory F* - initial hydrostatic")
    ax[1].set_ylabel("heave force [kN/m]")
    ax[1].legend()
    ax[2].plot(t, res["impulsive_added_mass.heave_heave"] / 1e3)
    ax[2].set_ylabel("M*_heave,heave [t/m]")
    ax[2].set_xlabel("time [s]")
    fig.tight_layout()
    os.makedirs(os.path.dirname(png), exist_ok=True)
    fig.savefig(png, dpi=100)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
