#!/usr/bin/env python3
"""The exact reference of the benchmark case `power_analytic`, without the FMU.

Usage: python3 reference.py [--out FILE]   (default: reference.csv beside this script)

An ideal capacitor C = C_A A (no ESR, no leakage, no derating: the chip temperature input is
the reference temperature) from V_0 under the constant load P of payload mode (MCU active +
science payload + radio duty cycle x radio power). With no ESR the terminal voltage is the
capacitor voltage, and the stored energy E = 1/2 C V^2 falls linearly:

    dE/dt = -P,   E(t) = E_0 - P t,   V(t) = sqrt(2 E(t) / C),

until the brown-out at V_min, at t_b = (E_0 - E_min) / P = C (V_0^2 - V_min^2) / (2 P). The
loads are then off (and nothing leaks): E and V stay at E_min and V_min. brownout_time is 0
before t_b and t_b after; bits_transmitted = data_rate x duty_cycle x min(t, t_b).

Pure Python (math only): no FMU, no ODE integrator. The time grid is the case's output grid,
t_i = i h (h = step_size), as the co-simulation master writes it.
"""

import argparse
import math
import os

STOP_TIME, STEP_SIZE = 0.2, 0.001  # s (options.toml)

# ChipSatPower defaults (the case sets payload_enable = true, esr = 0, leakage_conductance = 0).
AREAL_CAPACITANCE = 0.805  # F/m2
AREA = 1e-4  # m2
V0, V_MIN = 2.7, 1.8  # V
MCU_ACTIVE, PAYLOAD, RADIO, DUTY = 3e-3, 1e-3, 25e-3, 0.1  # W, W, W, -
DATA_RATE = 84e3  # bit/s

C = AREAL_CAPACITANCE * AREA
P = MCU_ACTIVE + PAYLOAD + DUTY * RADIO
E0 = 0.5 * C * V0 * V0
E_MIN = 0.5 * C * V_MIN * V_MIN
T_BROWNOUT = (E0 - E_MIN) / P


def state(t):
    """(voltage, stored_energy, brownout_time, bits_transmitted) at time t."""
    if t < T_BROWNOUT:
        e = E0 - P * t
        return math.sqrt(2.0 * e / C), e, 0.0, DATA_RATE * DUTY * t
    return V_MIN, E_MIN, T_BROWNOUT, DATA_RATE * DUTY * T_BROWNOUT


def fmt(x):
    """Shortest round-trip decimal, integers without '.0' (as the Rust master writes them)."""
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    p.add_argument("--out", default=os.path.join(here, "reference.csv"))
    out = p.parse_args().out
    n = round(STOP_TIME / STEP_SIZE)
    with open(out, "w", encoding="ascii", newline="\n") as f:
        f.write("time,voltage,stored_energy,brownout_time,bits_transmitted\n")
        for i in range(n + 1):
            t = i * STEP_SIZE
            f.write(",".join(fmt(v) for v in (t,) + state(t)) + "\n")
    print(f"wrote {out} (brown-out at {T_BROWNOUT!r} s)")


if __name__ == "__main__":
    main()
