#!/usr/bin/env python3
"""The exact reference of the benchmark case `thermal_analytic`, without the FMU.

Usage: python3 reference.py [--out FILE]   (default: reference.csv beside this script)

A bare silicon chip (thickness d, density rho_Si, mass per area m = rho_Si d) radiating from
both faces (emissivity eps) to a sink at T_s, heated on one face by the constant
free-molecular flux q = 1/2 rho v^3 (Kn = 1e6: no convection), from T_0:

    m c(T) dT/dt = q - 2 eps sigma (T^4 - T_s^4) = k (a^4 - T^4),
    k = 2 eps sigma,  a^4 = q / k + T_s^4   (a: the radiative-equilibrium temperature).

c(T) is silicon's NIST Shomate fit (Chase 1998), M c = A + B tau + C tau^2 + D tau^3 + E/tau^2,
tau = T / 1000 K, valid 298.15-1685 K (the whole case stays inside: 300 K to a = 911.6 K).
Separating the variables gives t(T) in closed form, by partial fractions of 1/(a^4 - T^4):

    t(T) = m / (k M) [A J0 + B/1e3 J1 + C/1e6 J2 + D/1e9 J3 + E 1e6 Jm2]  from T_0 to T,
    J0  = (artanh(T/a) + arctan(T/a)) / (2 a^3)      (integral of   1 / (a^4 - T^4))
    J1  = artanh(T^2/a^2) / (2 a^2)                  (            T   / (a^4 - T^4))
    J2  = (artanh(T/a) - arctan(T/a)) / (2 a)        (            T^2 / (a^4 - T^4))
    J3  = -ln(a^4 - T^4) / 4                         (            T^3 / (a^4 - T^4))
    Jm2 = -1 / (a^4 T) + J2 / a^4                    (     T^-2 / (a^4 - T^4))

written in terms of the gap g = a - T (every singular part is -ln g) so that it stays exact as
T approaches a. T(t) is its inverse: bisection on ln g to the last bit (t(g) is monotonic),
polished by Newton steps. Then

    heat_load       = q t                                    (the flux is constant)
    radiated_energy = q t - m (h(T) - h(T_0))                (energy balance; h = int c dT,
                                                              the Shomate enthalpy, exact)

Pure Python (math only): no FMU, no ODE integrator. The time grid is the case's output grid,
t_i = i h (h = step_size), as the co-simulation master writes it.
"""

import argparse
import math
import os

# The case (options.toml): inputs and parameters of ChipSatThermal.
DENSITY = 1e-6  # kg/m3
VELOCITY = 5000.0  # m/s
SINK_TEMPERATURE = 200.0  # K: the ambient gas temperature input (sink_mode = "ambient")
EMISSIVITY = 0.8
INITIAL_TEMPERATURE = 300.0  # K
STOP_TIME, STEP_SIZE = 20.0, 0.1  # s

# Model constants (ChipSatThermal defaults; physics).
SIGMA = 5.670374419e-8  # W/(m2 K4), CODATA 2018 (exact)
CHIP_THICKNESS = 25e-6  # m
CHIP_DENSITY = 2330.0  # kg/m3
MOLAR_MASS = 28.0855e-3  # kg/mol, silicon
# NIST Chemistry WebBook, silicon (solid), Shomate coefficients 298-1685 K (Chase 1998).
SHOMATE = (22.81719, 3.89951, -0.082885, 0.042111, -0.354063)
SHOMATE_RANGE = (298.15, 1685.0)

Q = 0.5 * DENSITY * VELOCITY**3  # W/m2, free molecular, accommodation 1
K = 2.0 * EMISSIVITY * SIGMA
A4 = Q / K + SINK_TEMPERATURE**4
A_EQ = A4**0.25
M_AREA = CHIP_DENSITY * CHIP_THICKNESS  # kg/m2


def cp(t_k):
    """Specific heat, J/(kg K)."""
    a, b, c, d, e = SHOMATE
    x = t_k / 1000.0
    return (a + b * x + c * x * x + d * x**3 + e / (x * x)) / MOLAR_MASS


def enthalpy(t_k):
    """Specific enthalpy, J/kg, up to a constant: the antiderivative of cp."""
    a, b, c, d, e = SHOMATE
    x = t_k / 1000.0
    return 1000.0 * (a * x + b * x * x / 2 + c * x**3 / 3 + d * x**4 / 4 - e / x) / MOLAR_MASS


def antiderivative(g):
    """k M / m times t, up to a constant, at T = a - g (0 < g < a)."""
    a = A_EQ
    t = a - g
    ln_g = math.log(g)
    artanh = 0.5 * (math.log(a + t) - ln_g)  # artanh(T/a)
    arctan = math.atan(t / a)
    j0 = (artanh + arctan) / (2 * a**3)
    j1 = 0.5 * (math.log(a * a + t * t) - math.log(a + t) - ln_g) / (2 * a * a)
    j2 = (artanh - arctan) / (2 * a)
    j3 = -(ln_g + math.log(a + t) + math.log(a * a + t * t)) / 4
    jm2 = -1.0 / (A4 * t) + j2 / A4
    ca, cb, cc, cd, ce = SHOMATE
    return ca * j0 + cb / 1e3 * j1 + cc / 1e6 * j2 + cd / 1e9 * j3 + ce * 1e6 * jm2


SCALE = M_AREA / (K * MOLAR_MASS)
G0 = A_EQ - INITIAL_TEMPERATURE
F0 = antiderivative(G0)


def time_at_gap(g):
    """Time at which T = a - g, s."""
    return SCALE * (antiderivative(g) - F0)


def gap_at_time(t_s):
    """a - T(t): bisection on ln g (time decreases as g grows), then Newton steps."""
    if t_s == 0.0:
        return G0
    lo, hi = math.log(G0), -700.0  # ln g: time_at_gap(e^lo) = 0 < t_s < time_at_gap(e^hi)
    assert time_at_gap(math.exp(hi)) > t_s, "the case runs past the exponent range"
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if time_at_gap(math.exp(mid)) < t_s:
            lo = mid
        else:
            hi = mid
    s = 0.5 * (lo + hi)
    for _ in range(3):
        g = math.exp(s)
        temp = A_EQ - g
        # dt/ds = dt/dT dT/ds = m c / (k (a^4 - T^4)) (-g)
        dt_ds = -M_AREA * cp(temp) * g / (K * (A4 - temp**4)) if temp < A_EQ else 0.0
        if dt_ds == 0.0:
            break
        s -= (time_at_gap(g) - t_s) / dt_ds
    return math.exp(s)


def fmt(x):
    """Shortest round-trip decimal, integers without '.0' (as the Rust master writes them)."""
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


def rows():
    n = round(STOP_TIME / STEP_SIZE)
    h0 = enthalpy(INITIAL_TEMPERATURE)
    for i in range(n + 1):
        t = i * STEP_SIZE
        temp = A_EQ - gap_at_time(t)
        assert SHOMATE_RANGE[0] <= temp <= SHOMATE_RANGE[1]
        heat_load = Q * t
        radiated = heat_load - M_AREA * (enthalpy(temp) - h0)
        yield t, temp, heat_load, radiated


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = os.path.dirname(os.path.abspath(__file__))
    p.add_argument("--out", default=os.path.join(here, "reference.csv"))
    out = p.parse_args().out
    with open(out, "w", encoding="ascii", newline="\n") as f:
        f.write("time,chip_temperature,heat_load,radiated_energy\n")
        for row in rows():
            f.write(",".join(fmt(v) for v in row) + "\n")
    print(f"wrote {out} (equilibrium {A_EQ:.6f} K)")


if __name__ == "__main__":
    main()
