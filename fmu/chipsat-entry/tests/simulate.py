"""Simulate the packaged ChipSatEntry FMU with FMPy's defaults: the default experiment
(0 to 1000 s on a 1 s grid) starts at h0 = 150 km, v0 = 7237 m/s and shows the entry
pulse: the peak acceleration load of 10.81 g0 (the README's), sampled on the grid within 2 %.

usage: simulate.py ChipSatEntry.fmu EXPECTED_GUID
"""
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

fmu, guid = sys.argv[1], sys.argv[2]
md = read_model_description(fmu)
assert md.guid == guid, (
    f"stale FMU {fmu}: GUID {md.guid}, the crate's is {guid} (run cargo xtask fmu)"
)

res = simulate_fmu(
    fmu,
    output=["altitude", "velocity", "acceleration_load", "peak_acceleration_load", "impact"],
)
t = res["time"]
peak = res["peak_acceleration_load"][-1]
sampled = np.max(res["acceleration_load"])
print(f"rows={len(res)} t_end={t[-1]} peak={peak:.6f} sampled={sampled:.6f}")
assert len(res) == 1001 and t[0] == 0.0 and t[-1] == 1000.0, (len(res), t[0], t[-1])
assert np.all(np.diff(t) == 1.0)
assert res["altitude"][0] == 150e3 and res["velocity"][0] == 7237.0
assert abs(peak - 10.81) < 0.01, peak
assert peak * 0.98 < sampled <= peak * (1 + 1e-9), (sampled, peak)
assert np.all(np.diff(res["altitude"]) < 0) and not res["impact"].any()
print("OK")
