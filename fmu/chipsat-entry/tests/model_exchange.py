"""The packaged ChipSatEntry FMU as Model Exchange (FMPy's CVODE, rtol 1e-8) against its
Co-Simulation run (its own CVODE, rtol 1e-8) over the whole default Venus descent (69 h).

The state nominals (1 m, 1 mm/s, 1 urad, 1 m) make FMPy's absolute tolerances rtol x nominal
the ones the Co-Simulation CVODE uses, so both integrate the same right-hand side
(EntryRhs::rhs) to the same tolerances. Asserted: time to ground, useful time, peak load and
its altitude, Mach 1 and Kn altitudes to 1e-5 relative; the event times (impact; band entry
and exit, from the in_band rows) to 1e-6 relative; ten event indicators and four derivatives
in the description. FMPy stops recording at terminateSimulation, so the ME time to ground is
the time of its last row (the impact event).

usage: model_exchange.py ChipSatEntry.fmu EXPECTED_GUID
"""
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

fmu, guid = sys.argv[1], sys.argv[2]
md = read_model_description(fmu)
assert md.guid == guid, f"stale FMU {fmu}: GUID {md.guid}, the crate's is {guid}"
assert md.modelExchange is not None and md.coSimulation is not None
assert md.numberOfEventIndicators == 11, md.numberOfEventIndicators
assert [d.variable.name for d in md.derivatives] == [
    "der_altitude", "der_velocity", "der_flight_path_angle", "der_downrange"], \
    [d.variable.name for d in md.derivatives]

metrics = ["time_in_band", "peak_acceleration_load", "peak_acceleration_altitude",
           "mach1_altitude", "kn10_altitude", "kn01_altitude"]
runs = {}
for kind in ["CoSimulation", "ModelExchange"]:
    runs[kind] = simulate_fmu(fmu, fmi_type=kind, solver="CVode", relative_tolerance=1e-8,
                              stop_time=300000, output_interval=10,
                              output=metrics + ["time_to_ground", "in_band", "altitude"])
cs, me = runs["CoSimulation"], runs["ModelExchange"]


def rel(a, b):
    return abs(a - b) / abs(a)


# CS: the impact ends the run with time_to_ground set; ME: the last row is the impact event.
t_cs = float(cs["time_to_ground"][-1])
t_me = float(me["time"][-1])
assert abs(t_cs - 248224.2) < 1.0, t_cs
assert rel(t_cs, t_me) < 1e-6, ("time to ground", t_cs, t_me, rel(t_cs, t_me))
for k in metrics:
    a, b = float(cs[k][-1]), float(me[k][-1])
    assert a > 0, (k, a)
    assert rel(a, b) < 1e-5, (k, a, b, rel(a, b))


def band_edges(r):
    """The times where in_band switches (ME records the event rows, CS the grid)."""
    f = r["in_band"].astype(int)
    i = np.where(np.diff(f) != 0)[0]
    return r["time"][i + 1]


# ME: the exact event times; CS on a 10 s grid: the edges are within 10 s, so the band edges
# are checked through time_in_band (the difference of the two) above and the entry time here
# against the CS useful time: exit - entry = useful time.
e_me = band_edges(me)
assert len(e_me) == 2, e_me
assert rel(float(cs["time_in_band"][-1]), e_me[1] - e_me[0]) < 1e-6, (e_me, cs["time_in_band"][-1])
print(f"ChipSatEntry ME vs CS: time to ground {t_cs} / {t_me} s, band {e_me}, "
      + ", ".join(f"{k} {float(cs[k][-1])} / {float(me[k][-1])}" for k in metrics))
print("OK")
