"""A minimal fmpy low-level master for both FMI versions (also run as a script in a fresh
process by the state tests)."""

import json
import sys
from ctypes import byref

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2True
from fmpy.fmi3 import FMU3Slave, fmi3Boolean, fmi3Float64, fmi3True


class Master:
    def __init__(self, version, unzipdir, name="accpot", params=None, ints=None, init=True, logging=False):
        self.version = version
        self.md = read_model_description(unzipdir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        kw = dict(unzipDirectory=unzipdir, modelIdentifier="accpot", instanceName=name)
        if version == 2:
            self.fmu = FMU2Slave(guid=self.md.guid, **kw)
        else:
            self.fmu = FMU3Slave(guid=self.md.guid, **kw)
        self.fmu.instantiate(loggingOn=logging)
        self.t = 0.0
        if init:
            self.initialize(params or {}, ints or {})

    def initialize(self, params, ints):
        if self.version == 2:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        self.set_real(params)
        for n, v in ints.items():
            if self.version == 2:
                self.fmu.setInteger([self.vr[n]], [v])
            else:
                self.fmu.setInt64([self.vr[n]], [v])
        self.fmu.exitInitializationMode()

    def set_real(self, values):
        if values:
            vrs = [self.vr[n] for n in values]
            if self.version == 2:
                self.fmu.setReal(vrs, list(values.values()))
            else:
                self.fmu.setFloat64(vrs, list(values.values()))

    def get_real(self, names):
        vrs = [self.vr[n] for n in names]
        return self.fmu.getReal(vrs) if self.version == 2 else self.fmu.getFloat64(vrs)

    def step(self, h, t=None):
        """DoStep from `t` (the master's time by default); returns the call's status (fmpy raises
        on Discard, Error and Fatal, and lets OK and Warning through)."""
        t = self.t if t is None else t
        if self.version == 2:
            status = self.fmu.fmi2DoStep(self.fmu.component, t, h, fmi2True)
        else:
            flags = [fmi3Boolean() for _ in range(3)]
            last = fmi3Float64()
            status = self.fmu.fmi3DoStep(self.fmu.component, t, h, fmi3True, *(byref(f) for f in flags), byref(last))
        self.t = t + h
        return status

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def restore_and_continue(version, unzipdir, blob_path, t, h, steps, names):
    """Fresh instance, deserialize the blob, set it, step on, return the outputs."""
    m = Master(version, unzipdir, init=False)
    if version == 2:
        m.fmu.setupExperiment(startTime=0.0)
        m.fmu.enterInitializationMode()
        m.fmu.exitInitializationMode()
    else:
        m.fmu.enterInitializationMode(startTime=0.0)
        m.fmu.exitInitializationMode()
    blob = open(blob_path, "rb").read()
    state = m.fmu.deSerializeFMUstate(blob) if version == 2 else m.fmu.deserializeFMUState(blob)
    if version == 2:
        m.fmu.setFMUstate(state)
    else:
        m.fmu.setFMUState(state)
    m.t = t
    for _ in range(steps):
        m.step(h)
    out = m.get_real(names)
    m.free()
    return out


if __name__ == "__main__":
    version, unzipdir, blob_path, t, h, steps = sys.argv[1:7]
    names = sys.argv[7:]
    out = restore_and_continue(int(version), unzipdir, blob_path, float(t), float(h), int(steps), names)
    print(json.dumps([float(x).hex() for x in out]))
