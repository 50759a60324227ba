#!/usr/bin/env python3
"""Brings model/data/ussa1976_earth.csv above 86 km onto the printed tables of the U.S.
Standard Atmosphere 1976 (NOAA-S/T 76-1562, Table I: geometric altitude, SI).

Why: the file was computed with the PyPI package ussa1976 0.3.4, whose number densities above
about 95 km drift from the standard's own tables: density +0.15 % at 100 km, +1.6 % at 150 km,
+6.7 % at 500 km, back to +0.3 % at 1000 km; pressure +2.5 % at 150 km, +6 % at 300-500 km.
The temperature agrees (it is analytic). Below 86 km nothing changes.

How: at the printed levels below (4-5 significant digits as printed) the correction factors
rho_table / rho_file and p_table / p_file are exact; between them ln(factor) is interpolated
linearly in altitude (the factors vary smoothly: < 0.3 % between adjacent density levels).
Then the mean free path, inversely proportional to the number density n = p / (k T) at the
unchanged T, is divided by the pressure factor, and the gas constant p / (rho T) is recomputed.
Idempotent: a file that carries the note this script writes is left alone (the input must be
the file as computed by ussa1976, see git history).

Usage: python3 scripts/ussa1976_table1.py model/data/ussa1976_earth.csv   (rewrites in place)
"""

import math
import sys

# Table I of the standard, density [kg/m3] at geometric altitude [km].
RHO = {
    86: 6.958e-6, 90: 3.416e-6, 100: 5.604e-7, 110: 9.708e-8, 120: 2.222e-8, 130: 8.152e-9,
    140: 3.831e-9, 150: 2.076e-9, 160: 1.233e-9, 180: 5.194e-10, 200: 2.541e-10,
    250: 6.073e-11, 300: 1.916e-11, 350: 7.014e-12, 400: 2.803e-12, 450: 1.184e-12,
    500: 5.215e-13, 600: 1.137e-13, 700: 3.070e-14, 800: 1.136e-14, 900: 5.759e-15,
    1000: 3.561e-15,
}
# Table I, pressure [Pa].
P = {
    86: 3.7338e-1, 90: 1.8359e-1, 100: 3.2011e-2, 110: 7.1042e-3, 120: 2.5382e-3,
    150: 4.5422e-4, 200: 8.4736e-5, 300: 8.7704e-6, 500: 3.0236e-7, 1000: 7.5138e-9,
}
MARK = "# Above 86 km: density and pressure scaled onto the standard's printed Table I"


def interp_log_factor(levels: dict, file_values: dict, h: float) -> float:
    keys = sorted(levels)
    if h <= keys[0]:
        return 1.0
    for a, b in zip(keys, keys[1:]):
        if a <= h <= b:
            fa = math.log(levels[a] / file_values[a])
            fb = math.log(levels[b] / file_values[b])
            w = (h - a) / (b - a)
            return math.exp(fa + w * (fb - fa))
    raise ValueError(f"{h} km is above the table")


def main(path: str) -> int:
    lines = open(path).read().splitlines()
    if any(l.startswith(MARK) for l in lines):
        print(f"{path}: already scaled onto Table I", file=sys.stderr)
        return 0
    comments = [l for l in lines if l.startswith("#")]
    body = [l for l in lines if not l.startswith("#")]
    header = body[0].split(",")
    rows = [l.split(",") for l in body[1:]]
    col = {name: i for i, name in enumerate(header)}
    by_alt = {float(r[col["altitude_km"]]): r for r in rows}
    rho_file = {h: float(by_alt[h][col["density_kg_m3"]]) for h in RHO}
    p_file = {h: float(by_alt[h][col["pressure_Pa"]]) for h in P}
    out_rows = []
    for r in rows:
        h = float(r[col["altitude_km"]])
        if h > 86:
            t = float(r[col["temperature_K"]])
            fr = interp_log_factor(RHO, rho_file, h)
            fp = interp_log_factor(P, p_file, h)
            rho = float(r[col["density_kg_m3"]]) * fr
            p = float(r[col["pressure_Pa"]]) * fp
            lam = float(r[col["mean_free_path_m"]]) / fp
            r[col["density_kg_m3"]] = f"{rho:.7e}"
            r[col["pressure_Pa"]] = f"{p:.7e}"
            r[col["mean_free_path_m"]] = f"{lam:.7e}"
            r[col["gas_constant_J_kgK"]] = f"{p / (rho * t):.4f}"
        out_rows.append(",".join(r))
    note = (
        f"{MARK} (NOAA-S/T 76-1562): the package's values"
        " drift from the printed tables above ~95 km (rho +1.6 % at 150 km, +6.7 % at 500 km);"
        " factors exact at the printed levels 86-1000 km, ln-interpolated in altitude between;"
        " mean free path / pressure factor; gas constant = p/(rho T). scripts/ussa1976_table1.py."
    )
    text = "\n".join(comments + [note] + [",".join(header)] + out_rows) + "\n"
    open(path, "w").write(text)
    print(f"{path}: {sum(1 for r in rows if float(r[0]) > 86)} levels above 86 km scaled")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
