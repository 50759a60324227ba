"""Couple ChipSatEntry -> ChipSatThermal -> ChipSatPower in OMSimulator's initialization order,
with FMPy's low-level API (OMSimulator itself is not pip-installable).

OMSimulator's weakly-coupled master instantiates every FMU, sets the parameters, enters
Initialization Mode for all, reads the outputs of each FMU in dependency order and sets them
on the connected inputs *before* exiting Initialization Mode, and after every doStep moves the
outputs to the inputs again.

Usage: omsimulator_order.py FMU_DIR OUT.json [STOP_TIME]
Writes the peaks of thermal.heat_flux and thermal.surface_temperature over the communication
points (0 .. STOP_TIME, 1 s), the entry outputs read in Initialization Mode and right after
fmi2ExitInitializationMode, and the thermal inputs at exit.
"""

import json
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

fmu_dir, out = Path(sys.argv[1]), Path(sys.argv[2])
stop = float(sys.argv[3]) if len(sys.argv) > 3 else 1500.0

# examples/venus_mission.toml's parameters and connections.
PARAMS = {
    "entry": {"planet": "venus", "thickness": 25e-6, "side_length": 0.01, "h0": 150e3,
              "v0": 7237.0, "gamma0": 0.0},
    "thermal": {"gas": "venus", "chip_thickness": 25e-6, "emissivity": 0.8},
    "power": {},
}
IDS = {"entry": "ChipSatEntry", "thermal": "ChipSatThermal", "power": "ChipSatPower"}
CONNECTIONS = [
    ("entry", "density", "thermal", "density"),
    ("entry", "velocity", "thermal", "velocity"),
    ("entry", "temperature", "thermal", "temperature"),
    ("entry", "pressure", "thermal", "pressure"),
    ("entry", "knudsen", "thermal", "knudsen"),
    ("entry", "in_band", "power", "payload_enable"),
    ("thermal", "chip_temperature", "power", "chip_temperature"),
]
ORDER = ["entry", "thermal", "power"]  # the dependency order of the connection graph

mds, slaves, vrs, types = {}, {}, {}, {}
for name in ORDER:
    path = fmu_dir / f"{IDS[name]}.fmu"
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0, stopTime=stop)
    mds[name], slaves[name] = md, s
    vrs[name] = {v.name: v.valueReference for v in md.modelVariables}
    types[name] = {v.name: v.type for v in md.modelVariables}
    for p, x in PARAMS[name].items():
        vr = [vrs[name][p]]
        if types[name][p] == "String":
            s.setString(vr, [x])
        else:
            s.setReal(vr, [float(x)])
for name in ORDER:
    slaves[name].enterInitializationMode()


def get(name, var):
    s, vr, ty = slaves[name], [vrs[name][var]], types[name][var]
    return s.getBoolean(vr)[0] if ty == "Boolean" else s.getReal(vr)[0]


def put(name, var, x):
    s, vr, ty = slaves[name], [vrs[name][var]], types[name][var]
    if ty == "Boolean":
        s.setBoolean(vr, [bool(x)])
    else:
        s.setReal(vr, [x])


def move():
    for src in ORDER:
        for f, fv, t, tv in CONNECTIONS:
            if f == src:
                put(t, tv, get(f, fv))


ENTRY_OUT = ["altitude", "velocity", "knudsen", "density", "temperature", "pressure"]
in_init = {v: get("entry", v) for v in ENTRY_OUT}
move()  # in Initialization Mode, sources first
for name in ORDER:
    slaves[name].exitInitializationMode()
after_exit = {v: get("entry", v) for v in ENTRY_OUT}
thermal_inputs = {v: get("thermal", v) for v in ["density", "velocity", "temperature", "pressure", "knudsen"]}

peak_q = get("thermal", "heat_flux")
peak_ts = get("thermal", "surface_temperature")
n = int(round(stop))
for k in range(n):
    t = float(k)
    for name in ORDER:
        slaves[name].doStep(currentCommunicationPoint=t, communicationStepSize=1.0)
    move()
    peak_q = max(peak_q, get("thermal", "heat_flux"))
    peak_ts = max(peak_ts, get("thermal", "surface_temperature"))
for name in ORDER:
    slaves[name].terminate()
    slaves[name].freeInstance()
out.write_text(json.dumps({
    "peak_heat_flux": peak_q, "peak_surface_temperature": peak_ts,
    "entry_in_initialization_mode": in_init, "entry_after_exit": after_exit,
    "thermal_inputs_at_exit": thermal_inputs,
}, indent=1))
print("OK")
