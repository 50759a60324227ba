#!/usr/bin/env python3
"""The Python baseline a user would otherwise write: the paper's Venus ChipSat descent with
scipy's solve_ivp (LSODA, rtol 1e-8), same equations, same VIRA table and interpolation rules
as aem-model (log-linear rho and lambda, linear T and R; lambda filled from lambda*rho).

Phase 1 runs to the Kn = 10 crossing (terminal event), where the Storch C_D is frozen; phase 2
runs to the ground with the transitional rule linear in altitude and C_D = 1.28 below Kn = 0.1.
Prints wall time (best of N), RHS evaluations and the headline numbers.
Compared with the Rust descent benchmark beside it (descent.rs).
Usage: .venv/bin/python benches/scipy_baseline.py [--repeat N]
"""
import argparse
import csv
import math
import os
import time

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
TABLE = os.path.join(HERE, "..", "model", "data", "vira_venus.csv")

R0, G0 = 6051.8e3, 8.87
L, THICK, RHO_M = 0.01, 25e-6, 2330.0
MASS, AREA = RHO_M * L * L * THICK, L * L


def load_table():
    rows = []
    with open(TABLE) as f:
        lines = [l for l in f if not l.startswith("#")]
    for r in csv.DictReader(lines):
        rows.append(r)
    h = np.array([float(r["altitude_km"]) * 1e3 for r in rows])
    T = np.array([float(r["temperature_K"]) for r in rows])
    rho = np.array([float(r["density_kg_m3"]) for r in rows])
    R = np.array([float(r["gas_constant_J_kgK"]) for r in rows])
    lam = np.array([float(r["mean_free_path_m"]) if r["mean_free_path_m"] else np.nan for r in rows])
    known = ~np.isnan(lam)
    lam_rho = np.interp(h, h[known], (lam * rho)[known])
    lam = np.where(known, lam, lam_rho / rho)
    return h, T, np.log(rho), R, np.log(lam)


H, T, LNRHO, R, LNLAM = load_table()


def atm(h):
    h = min(max(h, 0.0), H[-1])
    return math.exp(np.interp(h, H, LNRHO)), np.interp(h, H, T), np.interp(h, H, R), math.exp(np.interp(h, H, LNLAM))


def storch(v, Rg, T):
    vw = math.sqrt(math.pi * Rg * T / 2.0)
    return 2.0 + 2.0 * vw / v  # alpha = 90 deg, eta_n = eta_t = 1


def altitude_of_kn(kn):
    target = math.log(kn * L)
    for i in range(len(H) - 1, 0, -1):
        if LNLAM[i - 1] < target <= LNLAM[i]:
            return H[i - 1] + (target - LNLAM[i - 1]) * (H[i] - H[i - 1]) / (LNLAM[i] - LNLAM[i - 1])
    raise ValueError(kn)


H10, H01 = altitude_of_kn(10.0), altitude_of_kn(0.1)
NFEV = [0]


def make_rhs(cd10):
    def rhs(t, y):
        NFEV[0] += 1
        h, v, gam, x = y
        rho, Tk, Rg, lam = atm(h)
        kn = lam / L
        if cd10 is None or kn > 10.0:
            cd = storch(v, Rg, Tk)
        elif kn >= 0.1:
            w = min(max((h - H01) / (H10 - H01), 0.0), 1.0)
            cd = 1.28 + (cd10 - 1.28) * w
        else:
            cd = 1.28
        r = R0 + h
        g = G0 * R0 * R0 / (r * r)
        d = 0.5 * rho * v * v * cd * AREA / MASS
        return [-v * math.sin(gam), -d + g * math.sin(gam), (g * math.cos(gam) - v * v * math.cos(gam) / r) / v, v * math.cos(gam) * R0 / r]
    return rhs


def descent():
    NFEV[0] = 0
    y0 = [150e3, 7237.0, 0.0, 0.0]
    kn10 = lambda t, y: math.log(atm(y[0])[3] / L) - math.log(10.0)
    kn10.terminal, kn10.direction = True, -1
    ground = lambda t, y: y[0]
    ground.terminal, ground.direction = True, -1
    band = [lambda t, y: y[0] - 51e3, lambda t, y: y[0] - 47e3]
    atol = [1e-8, 1e-11, 1e-14, 1e-8]
    s1 = solve_ivp(make_rhs(None), (0, 1e6), y0, method="LSODA", rtol=1e-8, atol=atol, events=[kn10])
    t1, y1 = s1.t_events[0][0], s1.y_events[0][0]
    rho, Tk, Rg, lam = atm(y1[0])
    cd10 = storch(y1[1], Rg, Tk)
    s2 = solve_ivp(make_rhs(cd10), (t1, 1e6), y1, method="LSODA", rtol=1e-8, atol=atol, events=[ground] + band)
    t_ground = s2.t_events[0][0]
    useful = s2.t_events[2][0] - s2.t_events[1][0]
    return t_ground, useful, NFEV[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    best = float("inf")
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        t_ground, useful, nfev = descent()
        best = min(best, time.perf_counter() - t0)
    print(f"scipy LSODA: {best * 1e3:.1f} ms  rhs {nfev}  time to ground {t_ground / 3600:.3f} h  useful time {useful / 3600:.4f} h")


if __name__ == "__main__":
    main()
