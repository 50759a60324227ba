"""The packaged ChipSatPower FMU as Model Exchange (FMPy's CVODE, rtol 1e-10) against its
Co-Simulation run (Ros3, rtol 1e-10) on the same inputs, in three cases: the default store
under the MCU's sleep load (one brown-out), the payload on (a fast brown-out), and the payload
on with harvesting and restarts (24 brown-outs and restarts in 0.5 s).

Tolerance 1e-6 relative: both integrators run at rtol 1e-10, the brown-out times agree to
about 3e-9, and the 24 mode switches of the restart case accumulate to 2e-7 (measured). The
mode flags and the brown-out count must agree exactly, and the energy balance must close in
Model Exchange as it does in Co-Simulation.

usage: model_exchange.py ChipSatPower.fmu EXPECTED_GUID
"""
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

fmu, guid = sys.argv[1], sys.argv[2]
md = read_model_description(fmu)
assert md.guid == guid, f"stale FMU {fmu}: GUID {md.guid}, the crate's is {guid}"
assert md.modelExchange is not None and md.coSimulation is not None
assert md.numberOfEventIndicators == 5, md.numberOfEventIndicators
assert [d.variable.name for d in md.derivatives] == [
    "der_charge", "der_esr_loss", "der_leakage_loss", "der_energy_delivered",
    "der_energy_harvested", "der_payload_on_time"], [d.variable.name for d in md.derivatives]

metrics = ["voltage", "terminal_voltage", "stored_energy", "brownout_time", "energy_delivered",
           "esr_loss", "leakage_loss", "charge", "payload_on_time", "bits_transmitted"]
exact = ["brownout", "brownout_count", "at_charge_limit", "load_power"]
cases = [
    ("sleep load", {}, 60.0, 1),
    ("payload", {"payload_enable": True}, 0.05, 1),
    ("harvest and restart", {"payload_enable": True, "harvest_power": 2e-3,
                             "allow_restart": True, "restart_voltage": 2.0}, 0.5, 24),
]
for name, start, stop, n_brownouts in cases:
    runs = {}
    for kind in ["CoSimulation", "ModelExchange"]:
        runs[kind] = simulate_fmu(fmu, fmi_type=kind, solver="CVode", relative_tolerance=1e-10,
                                  stop_time=stop, output_interval=stop / 500,
                                  start_values=start, output=metrics + exact
                                  + ["energy_balance_residual"])
    cs, me = runs["CoSimulation"], runs["ModelExchange"]
    assert me["time"][-1] == stop, me["time"][-1]
    worst = 0.0
    for k in metrics:
        a, b = float(cs[k][-1]), float(me[k][-1])
        rel = abs(a - b) / abs(a) if a != 0.0 else abs(b)
        worst = max(worst, rel)
        assert rel < 1e-6, (name, k, a, b, rel)
    for k in exact:
        assert float(cs[k][-1]) == float(me[k][-1]), (name, k, cs[k][-1], me[k][-1])
    assert int(me["brownout_count"][-1]) == n_brownouts, (name, me["brownout_count"][-1])
    # the voltage on the common output grid (ME adds the event rows)
    common, i_cs, i_me = np.intersect1d(cs["time"], me["time"], return_indices=True)
    assert len(common) >= 500, len(common)
    v_cs, v_me = cs["voltage"][i_cs], me["voltage"][i_me]
    grid = np.max(np.abs(v_cs - v_me) / v_cs)
    assert grid < 1e-6, (name, grid)
    e0 = 0.5 * 0.805e-4 * 2.7**2
    assert np.max(np.abs(me["energy_balance_residual"])) < 1e-7 * e0, name
    print(f"{name}: brownout_time cs={cs['brownout_time'][-1]!r} me={me['brownout_time'][-1]!r}; "
          f"worst final rel diff {worst:.2e}, voltage on the grid {grid:.2e}")
print("OK")
