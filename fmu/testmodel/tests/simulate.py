"""Simulate the packaged AemDahlquist FMU with FMPy and compare with x0*exp(-k t): as a
Co-Simulation FMU (exact steps) and as a Model Exchange FMU (FMPy's CVODE), then the state
event of x_min in Model Exchange and an FMU state round trip in each interface."""
import sys

import numpy as np
from fmpy import simulate_fmu

fmu = sys.argv[1]
k, x0 = 0.7, 2.5
res = simulate_fmu(
    fmu,
    start_time=0.0,
    stop_time=2.0,
    output_interval=0.05,
    start_values={"k": k, "x0": x0},
    output=["x", "steps"],
)
want = x0 * np.exp(-k * res["time"])
err = np.max(np.abs(res["x"] - want) / want)
print(f"rows={len(res)} max_rel_err={err:.3e} last_steps={res['steps'][-1]}")
assert len(res) == 41, len(res)
assert err < 1e-12, err
assert res["steps"][-1] == 40

# FMU state round trip through FMPy's own binding
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave

md = read_model_description(fmu)
d = extract(fmu)
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="a")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
for i in range(5):
    s.doStep(currentCommunicationPoint=i * 0.1, communicationStepSize=0.1)
state = s.getFMUState()
blob = s.serializeFMUstate(state)
s.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.1)
x1 = s.getReal([4])[0]
s.setFMUState(s.deSerializeFMUstate(blob))
s.doStep(currentCommunicationPoint=0.5, communicationStepSize=0.1)
x2 = s.getReal([4])[0]
assert abs(x1 - np.exp(-0.6)) < 1e-14, (x1, x2)
assert x1 == x2
s.terminate()
s.freeInstance()

# Model Exchange: FMPy's CVODE integrates x' = -k x; the error is the solver's (rtol 1e-10)
res = simulate_fmu(
    fmu,
    fmi_type="ModelExchange",
    solver="CVode",
    relative_tolerance=1e-10,
    start_time=0.0,
    stop_time=2.0,
    output_interval=0.05,
    start_values={"k": k, "x0": x0},
    output=["x", "der_x"],
)
want = x0 * np.exp(-k * res["time"])
err = np.max(np.abs(res["x"] - want) / want)
print(f"ME rows={len(res)} max_rel_err={err:.3e}")
assert res["time"][-1] == 2.0, res["time"][-1]
assert err < 1e-8, err
assert np.max(np.abs(res["der_x"] + k * res["x"])) < 1e-14 * x0

# the state event: x' = -x from 1 with x_min = 0.5 ends the simulation at t = ln 2
res = simulate_fmu(
    fmu,
    fmi_type="ModelExchange",
    solver="CVode",
    relative_tolerance=1e-10,
    stop_time=3.0,
    output_interval=0.01,
    start_values={"x_min": 0.5},
    output=["x", "x_margin"],
)
t_end = res["time"][-1]
print(f"ME terminated at t={t_end!r} (ln 2 = {np.log(2.0)!r})")
assert abs(t_end - np.log(2.0)) < 1e-8, t_end
assert abs(res["x"][-1] - 0.5) < 1e-8, res["x"][-1]

# FMU state round trip in Model Exchange through FMPy's binding
import ctypes

from fmpy.fmi2 import FMU2Model


def ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


m = FMU2Model(guid=md.guid, unzipDirectory=d, modelIdentifier=md.modelExchange.modelIdentifier, instanceName="m")
m.instantiate()
m.setupExperiment(startTime=0.0)
m.enterInitializationMode()
m.exitInitializationMode()
m.newDiscreteStates()
m.enterContinuousTimeMode()
m.setTime(0.4)
m.setContinuousStates(ptr(np.array([0.8])), 1)
blob = m.serializeFMUstate(m.getFMUState())
m.setTime(0.9)
m.setContinuousStates(ptr(np.array([0.1])), 1)
m.setFMUState(m.deSerializeFMUstate(blob))
dx = np.zeros(1)
m.getDerivatives(ptr(dx), 1)
assert dx[0] == -0.8, dx
assert m.getReal([0])[0] == 0.4
m.terminate()
m.freeInstance()
print("OK")
