"""Wall time of the accpot FMU (FMI 2.0 co-simulation) driven by fmpy for a fixed run, for
`accpot bench`, which times the same run through `Simulation::step_to` and reports the ratio.

    .venv/bin/python examples/fmpy_timing.py FMU STOP STEP

The FMU runs with its default parameters (the paper's forced heave) from t = 0 to STOP at the
communication step STEP, reading every output after each step, the way fmpy's own
`simulate_fmu` records a run. The timed span is from fmi2Instantiate to the last fmi2DoStep
(unzipping the FMU and loading its library are not timed: they are the program start of the
library run); beside the wall time, the CPU time of the calling thread over the same span
(`time.thread_time`: the FMU computes on the thread that calls it), which leaves out the time
other jobs held the core. Before the timed run, an untimed one of WARM_UP_STEPS steps in the
same process instantiates and frees the FMU once; `accpot bench --library-run STOP STEP`
(`accpot::bench::library_run`) does the same with the library in a process of its own, so that
the two sides are timed alike. Prints one JSON object: seconds, cpu_seconds, steps, the final
time and the final heave force, and the parts of the timed span: setup_seconds (fmi2Instantiate
to the first fmi2GetReal after initialisation), step_seconds (in fmi2DoStep, fmpy's wrapper
included) and outputs_seconds (in fmpy's getReal of every output).
"""

import json
import shutil
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


WARM_UP_STEPS = 20


def run(md, unzipped, outputs, steps, step):
    """Instantiate, initialise, take `steps` communication steps reading every output after
    each, and free; returns (seconds from fmi2Instantiate to the last fmi2DoStep, the thread's
    CPU seconds over the same span, final force, number of outputs)."""
    force = next(v.valueReference for v in md.modelVariables if v.name == "force.heave.total")
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="timing",
    )
    t0 = time.perf_counter()
    c0 = time.thread_time()
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0, stopTime=steps * step)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    values = fmu.getReal(outputs)
    setup = time.perf_counter() - t0
    in_do_step = in_get_real = 0.0
    for k in range(steps):
        a = time.perf_counter()
        fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
        b = time.perf_counter()
        values = fmu.getReal(outputs)
        in_do_step += b - a
        in_get_real += time.perf_counter() - b
    seconds = time.perf_counter() - t0
    cpu_seconds = time.thread_time() - c0
    final_force = fmu.getReal([force])[0]
    fmu.terminate()
    fmu.freeInstance()
    parts = {"setup_seconds": setup, "step_seconds": in_do_step, "outputs_seconds": in_get_real}
    return seconds, cpu_seconds, final_force, len(values), parts


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: fmpy_timing.py FMU STOP STEP")
    path, stop, step = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    if not (stop > 0.0 and step > 0.0):
        sys.exit(f"STOP ({stop}) and STEP ({step}) must be positive")
    md = read_model_description(path)
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    steps = int(round(stop / step))
    unzipped = extract(path)
    try:
        run(md, unzipped, outputs, min(WARM_UP_STEPS, steps), step)
        seconds, cpu_seconds, final_force, n_outputs, parts = run(md, unzipped, outputs, steps, step)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    print(json.dumps({
        "seconds": seconds,
        "cpu_seconds": cpu_seconds,
        "steps": steps,
        "time": steps * step,
        "force_heave_total": final_force,
        "outputs": n_outputs,
        **parts,
    }))


if __name__ == "__main__":
    main()
