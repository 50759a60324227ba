"""The packaged ChipSatThermal FMU (the bare chip) as Model Exchange (FMPy's CVODE, rtol 1e-10)
against its Co-Simulation run (Ros3) on the same constant inputs: the default experiment (the
chip heats through the temperature limit to its 572 K radiative equilibrium in 100 s) and a
melt case (velocity 20 km/s: the chip reaches melting_temperature within 5 s).

Tolerance 1e-6 relative on the temperatures, energies and the melt time (both integrators
run at rtol 1e-10; the melt is a root in each, bisection on Ros3's interpolant in
Co-Simulation, CVODE's root finding on the melt indicator in Model Exchange); the flags and
the limit-crossing count exactly.

usage: model_exchange.py ChipSatThermal.fmu EXPECTED_GUID
"""
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

fmu, guid = sys.argv[1], sys.argv[2]
md = read_model_description(fmu)
assert md.guid == guid, f"stale FMU {fmu}: GUID {md.guid}, the crate's is {guid}"
assert md.numberOfEventIndicators == 5, md.numberOfEventIndicators
assert [d.variable.name for d in md.derivatives] == [
    "der_chip_temperature", "der_radiated_energy", "der_convected_energy", "der_heat_load"]

metrics = ["chip_temperature", "heat_load", "peak_chip_temperature", "radiated_energy",
           "stored_energy", "melt_time"]
exact = ["chip_over_limit", "melted", "limit_crossings", "heat_flux", "peak_heat_flux"]
cases = [("default", {}, 100.0, False), ("melt", {"velocity": 20000.0}, 5.0, True)]
for name, start, stop, melts in cases:
    runs = {}
    for kind in ["CoSimulation", "ModelExchange"]:
        runs[kind] = simulate_fmu(fmu, fmi_type=kind, solver="CVode", relative_tolerance=1e-10,
                                  stop_time=stop, output_interval=stop / 500,
                                  start_values=start, output=metrics + exact)
    cs, me = runs["CoSimulation"], runs["ModelExchange"]
    assert me["time"][-1] == stop, me["time"][-1]
    assert bool(me["melted"][-1]) == melts, (name, me["melted"][-1])
    assert int(me["limit_crossings"][-1]) == 1, (name, me["limit_crossings"][-1])
    worst = 0.0
    for k in metrics:
        a, b = float(cs[k][-1]), float(me[k][-1])
        rel = abs(a - b) / abs(a) if a != 0.0 else abs(b)
        worst = max(worst, rel)
        assert rel < 1e-6, (name, k, a, b, rel)
    for k in exact:
        assert float(cs[k][-1]) == float(me[k][-1]), (name, k, cs[k][-1], me[k][-1])
    common, i_cs, i_me = np.intersect1d(cs["time"], me["time"], return_indices=True)
    assert len(common) >= 500, len(common)
    tc, tm = cs["chip_temperature"][i_cs], me["chip_temperature"][i_me]
    grid = np.max(np.abs(tc - tm) / tc)
    assert grid < 1e-6, (name, grid)
    print(f"{name}: T_chip cs={cs['chip_temperature'][-1]!r} me={me['chip_temperature'][-1]!r}, "
          f"melt_time cs={cs['melt_time'][-1]!r} me={me['melt_time'][-1]!r}; worst final rel "
          f"diff {worst:.2e}, chip temperature on the grid {grid:.2e}")
print("OK")
