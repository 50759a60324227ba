"""The coupled Venus mission (ChipSatEntry -> ChipSatThermal -> ChipSatPower) scripted with
FMPy's low-level FMI 2.0 API, following the Rust master (`aem cosim` / `aem mission`,
src/master.rs) step for step.

Usage:
    .venv/bin/python examples/venus_mission_fmpy.py [--system examples/venus_mission.toml]
        [--out DIR] [--stop-time T] [--all-variables]

What it does:
  * reads the same system file as the Rust master (TOML, or JSON with a .json extension):
    [experiment], [fmus.NAME] with `fmu = "Id"` (resolved to $AEM_FMU_DIR/Id.fmu, else a
    distribution's share/aem/fmu/Id.fmu (`cargo xtask dist`), else
    $CARGO_TARGET_DIR/fmu/Id.fmu, else <repo>/target/fmu/Id.fmu) or `path = ...` (relative to
    the system file), [[connections]] and [metrics];
  * loads every FMU with `fmpy.extract`, `read_model_description` and `fmpy.fmi2.FMU2Slave`,
    instantiates them (visible = false, logging on) in the order of the instance names sorted
    alphabetically, calls fmi2SetupExperiment(tolerance, start, stop), sets the parameters
    (sorted by name), enters initialisation mode, sets every connection's output (read in
    Initialization Mode) on its input, sources first, and then exits it for every FMU;
  * steps on the fixed grid t = start + n*h (never accumulated; the last step ends exactly at
    the stop time), Jacobi style: before each step every connection's output is read and set
    into its input (in the order of [[connections]]), then, with experiment.input_interpolation
    (default true), every continuous Real connection from an FMU with
    maxOutputDerivativeOrder >= 1 to one with canInterpolateInputs carries the output's first
    derivative into fmi2SetRealInputDerivatives; then every FMU does doStep(t, h) in the
    sorted order; a Discard with fmi2Terminated (the entry FMU at ground impact) ends the run
    after that step, any other failure ends it with an error;
  * evaluates the metrics (final, max, max_until, min, first_true, at_fall, terminated) at the
    start and after every step, exactly like the Rust master;
  * writes DIR/results.csv (time and the connected and metric variables, `instance.variable`,
    on the system's output grid; --all-variables writes every variable like `aem cosim`) and
    DIR/summary.json (metrics, final_time_s, communication_steps, terminated_by, error: the
    fields of `aem cosim`'s summary).

`--stop-time T` overrides experiment.stop_time (for quick tests). Floats are written like Rust's
`{}` formatting (shortest round-trip digits, no exponent), so the numbers can be compared with
the Rust master's CSV.

The runner is importable: `Prepared(system_dict, system_dir)` checks the system against the
FMUs and `Prepared.run(overrides)` runs it (examples/swarm_dask.py uses it on Dask workers).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
import time
import tomllib
from ctypes import byref
from decimal import Decimal
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2False,
    fmi2Integer,
    fmi2LastSuccessfulTime,
    fmi2Real,
    fmi2String,
    fmi2Terminated,
    fmi2True,
    fmi2ValueReference,
    free,
)

REPO = Path(__file__).resolve().parent.parent
DEFAULT_SYSTEM = REPO / "examples" / "venus_mission.toml"

_DISCARD = 2
_STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


class MasterError(Exception):
    """A failed call: which FMU and call, why, and the FMU's log."""

    def __init__(self, call: str, message: str, log: list[str] | None = None):
        self.call, self.message, self.log = call, message, list(log or [])
        text = f"{call}: {message}"
        if self.log:
            text += "\nFMU log:" + "".join(f"\n  {line}" for line in self.log)
        super().__init__(text)


def config_error(message: str) -> MasterError:
    return MasterError("system file", message)


# ------------------------------------------------------------------ system files


def fmu_dir() -> Path:
    """$AEM_FMU_DIR, else a distribution's share/aem/fmu beside this examples/ folder, else
    $CARGO_TARGET_DIR/fmu, else <repo>/target/fmu."""
    if os.environ.get("AEM_FMU_DIR"):
        return Path(os.environ["AEM_FMU_DIR"])
    if REPO.parent.name == "share" and (REPO / "fmu").is_dir():
        return REPO / "fmu"
    if os.environ.get("CARGO_TARGET_DIR"):
        return Path(os.environ["CARGO_TARGET_DIR"]) / "fmu"
    return REPO / "target" / "fmu"


def load_system(path: str | os.PathLike) -> dict:
    """Reads a system file (TOML, or JSON for a .json extension) and checks the experiment."""
    path = Path(path)
    with open(path, "rb") as f:
        system = json.load(f) if path.suffix == ".json" else tomllib.load(f)
    exp = system.get("experiment")
    if not isinstance(exp, dict) or "stop_time" not in exp or "step_size" not in exp:
        raise config_error(f"{path}: [experiment] needs stop_time and step_size")
    exp.setdefault("start_time", 0.0)
    if not system.get("fmus"):
        raise config_error(f"{path}: no [fmus]")
    for name, f in system["fmus"].items():
        if ("fmu" in f) == ("path" in f):
            raise config_error(f"fmus.{name}: give exactly one of 'fmu' (model identifier) or 'path'")
    for name, text in system.get("metrics", {}).items():
        parse_metric(name, text)
    return system


def resolve_fmu_path(entry: dict, system_dir: Path) -> Path:
    if "fmu" in entry:
        return fmu_dir() / f"{entry['fmu']}.fmu"
    p = Path(entry["path"])
    return p if p.is_absolute() else Path(system_dir) / p


def split_name(s: str) -> tuple[str, str]:
    """'instance.variable', split at the first dot."""
    a, dot, b = s.partition(".")
    if not dot or not a or not b:
        raise config_error(f"'{s}' is not of the form instance.variable")
    return a, b


def parse_metric(name: str, text: str) -> tuple:
    """'kind:instance.variable' -> (kind, ...) as src/system.rs MetricSpec::parse."""
    kind, colon, target = text.partition(":")
    if not colon:
        raise config_error(f"metric '{name}': expected \"kind:instance.variable\", got \"{text}\"")
    if kind == "terminated":
        return ("terminated", target)
    if kind == "max_until":
        t, colon, what = target.partition(":")
        if not colon:
            raise config_error(f"metric '{name}': expected \"max_until:time:instance.variable\", got \"{text}\"")
        try:
            tv = float(t)
        except ValueError:
            raise config_error(f"metric '{name}': '{t}' is not a time") from None
        return ("max_until", tv, *split_name(what))
    if kind == "at_fall":
        cond, colon, what = target.partition(":")
        if not colon:
            raise config_error(f"metric '{name}': expected \"at_fall:instance.boolean:instance.variable\", got \"{text}\"")
        return ("at_fall", *split_name(cond), *split_name(what))
    if kind in ("final", "max", "min", "first_true"):
        return (kind, *split_name(target))
    raise config_error(
        f"metric '{name}': unknown kind '{kind}' (expected final, max, max_until, min, first_true, at_fall or terminated)"
    )


def rust_float(x: float) -> str:
    """A float as Rust's `{}` prints it: shortest round-trip digits, positional notation."""
    if x != x:
        return "NaN"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return format(Decimal(repr(float(x))).normalize(), "f")


def json_float(x):
    """None for NaN/inf (serde_json writes null for them)."""
    if x is None or not math.isfinite(x):
        return None
    return float(x)


def rust_round(x: float) -> int:
    """f64::round (half away from zero) for x >= 0."""
    r = math.floor(x)
    return int(r + 1 if x - r >= 0.5 else r)


def n_steps(exp: dict) -> int:
    span = exp["stop_time"] - exp["start_time"]
    ratio = span / exp["step_size"]
    if abs(ratio - rust_round(ratio)) < 1e-9 * max(ratio, 1.0):
        return rust_round(ratio)
    return math.ceil(ratio)


def writes_row(exp: dict, n_done: int, t: float) -> bool:
    """Whether the step ending at step count n_done (time t) writes a CSV row (system.rs)."""
    h = exp["step_size"]
    every = None
    for until, e in exp.get("output_schedule", []):
        if t <= until + 1e-9 * h:
            every = e
            break
    if every is None:
        every = exp.get("output_interval", h)
    return n_done % max(rust_round(every / h), 1) == 0


# ------------------------------------------------------------------ FMUs

_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean", "String": "String"}


class Var:
    __slots__ = ("name", "vr", "type", "kind", "causality", "continuous")

    def __init__(self, sv):
        self.name = sv.name
        self.vr = sv.valueReference
        self.type = sv.type  # Real, Integer, Enumeration, Boolean, String
        self.kind = _TYPES[sv.type]  # the get/set family
        self.causality = sv.causality
        self.continuous = sv.variability in (None, "continuous")


class Unit:
    """One FMU of the system: extracted once, its library loaded once, instantiated per run."""

    def __init__(self, name: str, path: Path, unzip_root: Path):
        self.name = name
        self.path = Path(path)
        if not self.path.is_file():
            raise config_error(f"fmus.{name}: FMU file {self.path} does not exist")
        self.md = read_model_description(str(self.path))
        if self.md.coSimulation is None:
            raise config_error(f"fmus.{name}: {self.path} is not a Co-Simulation FMU")
        self.unzip_dir = extract(str(self.path), unzipdir=str(Path(unzip_root) / name))
        self.vars = [Var(sv) for sv in self.md.modelVariables]
        self.by_name = {v.name: v for v in self.vars}
        self.log: list[str] = []
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        # FMU log messages are kept (and attached to the error of a failing call).
        self._logger = fmi2CallbackLoggerTYPE(self._on_log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(self.callbacks))
        except Exception:  # pragma: no cover - the proxy only formats printf arguments
            pass

    def _on_log(self, component, instance, status, category, message):
        if len(self.log) < 10_000:
            label = _STATUS[status] if 0 <= status < len(_STATUS) else str(status)
            self.log.append(f"[{label}] {self.name}: {message.decode('utf-8', 'replace')}")

    def take_log(self) -> list[str]:
        log, self.log = self.log, []
        return log

    def var(self, name: str) -> Var | None:
        return self.by_name.get(name)

    def close(self):
        try:
            self.slave.freeLibrary()
        except Exception:
            pass
        shutil.rmtree(self.unzip_dir, ignore_errors=True)


def check_parameter(u: Unit, pname: str, value) -> None:
    what = f"fmus.{u.name}.parameters.{pname}"
    v = u.var(pname)
    if v is None:
        raise config_error(f"{what}: FMU '{u.name}' has no variable '{pname}'")
    if v.causality not in ("parameter", "input"):
        raise config_error(f"{what}: '{pname}' has causality {v.causality}, not a parameter or input")
    ok = (
        (v.type == "Real" and isinstance(value, (int, float)) and not isinstance(value, bool))
        or (v.type in ("Integer", "Enumeration") and isinstance(value, int) and not isinstance(value, bool))
        or (v.type == "Boolean" and isinstance(value, bool))
        or (v.type == "String" and isinstance(value, str))
    )
    if not ok:
        raise config_error(f"{what}: '{pname}' is a {v.type} variable, got {value!r}")


class _Live:
    """An instantiated FMU during one run, with ready-made ctypes buffers."""

    def __init__(self, unit: Unit):
        self.unit = unit
        self.s = unit.slave
        self.c = None


class Prepared:
    """A system checked against its FMUs, ready to run (possibly many times)."""

    def __init__(self, system: dict, system_dir: str | os.PathLike = ".", fmu_paths: dict | None = None,
                 unzip_root: str | os.PathLike | None = None):
        self.system = system
        self.exp = system["experiment"]
        self._tmp = None
        if unzip_root is None:
            self._tmp = tempfile.mkdtemp(prefix="aem_fmpy_")
            unzip_root = self._tmp
        self.units: list[Unit] = []
        try:
            for name in sorted(system["fmus"]):
                path = (fmu_paths or {}).get(name) or resolve_fmu_path(system["fmus"][name], Path(system_dir))
                self.units.append(Unit(name, path, Path(unzip_root)))
            self._check()
        except BaseException:
            self.close()
            raise

    # ---- checks (as master.rs prepare)
    def _check(self):
        index = {u.name: i for i, u in enumerate(self.units)}
        self.index = index

        def lookup(what, full):
            inst, var = split_name(full)
            if inst not in index:
                raise config_error(f"{what}: no FMU instance named '{inst}' (in '{full}')")
            v = self.units[index[inst]].var(var)
            if v is None:
                raise config_error(f"{what}: FMU '{inst}' has no variable '{var}' (in '{full}')")
            return index[inst], v

        for name, entry in self.system["fmus"].items():
            u = self.units[index[name]]
            for pname, value in entry.get("parameters", {}).items():
                check_parameter(u, pname, value)

        self.links = []
        self.derivative_links = []
        fed = {}
        for k, c in enumerate(self.system.get("connections", [])):
            what = f"connections[{k}] ({c['from']} -> {c['to']})"
            fu, fv = lookup(what, c["from"])
            tu, tv = lookup(what, c["to"])
            if fv.causality != "output":
                raise config_error(f"{what}: '{c['from']}' has causality {fv.causality}; a connection starts at an output")
            if tv.causality != "input":
                raise config_error(f"{what}: '{c['to']}' has causality {tv.causality}; a connection ends at an input")
            if fv.kind != tv.kind or (fv.type == "Enumeration") != (tv.type == "Enumeration"):
                raise config_error(f"{what}: incompatible types, {c['from']} is {fv.type} but {c['to']} is {tv.type}")
            if fv.kind == "String":
                raise config_error(f"{what}: String connections are not supported")
            if (tu, tv.vr) in fed:
                raise config_error(f"{what}: input '{c['to']}' is already fed by '{fed[(tu, tv.vr)]}'")
            fed[(tu, tv.vr)] = c["from"]
            if tv.name in self.system["fmus"][self.units[tu].name].get("parameters", {}):
                raise config_error(f"{what}: input '{c['to']}' is connected and also set")
            self.links.append((fu, fv, tu, tv))
            # First-order coupling (master.rs's derivative_links): the source's output
            # derivative goes into the target's fmi2SetRealInputDerivatives before each step.
            src_cs, dst_cs = self.units[fu].md.coSimulation, self.units[tu].md.coSimulation
            if (self.exp.get("input_interpolation", True) and fv.type == "Real"
                    and fv.continuous and tv.continuous
                    and (src_cs.maxOutputDerivativeOrder or 0) >= 1 and dst_cs.canInterpolateInputs):
                self.derivative_links.append((fu, fv, tu, tv))

        self.metrics = []  # (name, kind, data) in sorted name order (a BTreeMap in Rust)
        for name in sorted(self.system.get("metrics", {})):
            spec = parse_metric(name, self.system["metrics"][name])
            what = f"metrics.{name}"
            kind = spec[0]
            if kind == "terminated":
                if spec[1] not in index:
                    raise config_error(f"{what}: no FMU instance named '{spec[1]}'")
                self.metrics.append((name, kind, (index[spec[1]],)))
            elif kind == "max_until":
                u, v = lookup(what, f"{spec[2]}.{spec[3]}")
                if v.kind == "String":
                    raise config_error(f"{what}: '{spec[2]}.{spec[3]}' is String, not numeric")
                self.metrics.append((name, kind, (spec[1], u, v)))
            elif kind == "at_fall":
                cu, cv = lookup(what, f"{spec[1]}.{spec[2]}")
                wu, wv = lookup(what, f"{spec[3]}.{spec[4]}")
                if cv.type != "Boolean":
                    raise config_error(f"{what}: at_fall needs a Boolean condition, '{spec[1]}.{spec[2]}' is {cv.type}")
                if wv.kind == "String":
                    raise config_error(f"{what}: '{spec[3]}.{spec[4]}' is String, not numeric")
                self.metrics.append((name, kind, (cu, cv, wu, wv)))
            else:
                u, v = lookup(what, f"{spec[1]}.{spec[2]}")
                if kind == "first_true" and v.type != "Boolean":
                    raise config_error(f"{what}: first_true needs a Boolean, '{spec[1]}.{spec[2]}' is {v.type}")
                if v.kind == "String":
                    raise config_error(f"{what}: '{spec[1]}.{spec[2]}' is String, not numeric")
                self.metrics.append((name, kind, (u, v)))

    def check_overrides(self, overrides: dict) -> None:
        for inst, params in overrides.items():
            if inst not in self.index:
                raise config_error(f"no FMU instance named '{inst}'")
            for p, v in params.items():
                check_parameter(self.units[self.index[inst]], p, v)

    # ---- CSV columns
    def selected_variables(self) -> set[tuple[str, str]]:
        """(instance, variable) of every connection end and every metric."""
        sel = set()
        for fu, fv, tu, tv in self.links:
            sel.add((self.units[fu].name, fv.name))
            sel.add((self.units[tu].name, tv.name))
        for _, kind, data in self.metrics:
            for i in range(0, len(data) - 1):
                if isinstance(data[i], int) and isinstance(data[i + 1], Var):
                    sel.add((self.units[data[i]].name, data[i + 1].name))
        return sel

    def csv_columns(self, all_variables: bool = False) -> list[tuple[int, Var]]:
        """Columns in the Rust master's order: per FMU (sorted), Reals, Integers, Booleans."""
        sel = None if all_variables else self.selected_variables()
        cols = []
        for ui, u in enumerate(self.units):
            for kind in ("Real", "Integer", "Boolean"):
                for v in u.vars:
                    if v.kind == kind and (sel is None or (u.name, v.name) in sel):
                        cols.append((ui, v))
        return cols

    def close(self):
        for u in self.units:
            u.close()
        self.units = []
        if self._tmp:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- running
    def run(self, overrides: dict | None = None, csv=None, all_variables: bool = False, progress=None) -> dict:
        """Runs the system once. `overrides`: {instance: {parameter: value}}; `csv`: a text file
        for the rows. Returns {metrics, final_time_s, communication_steps, terminated_by, error}."""
        overrides = overrides or {}
        out = {
            "metrics": {name: None for name, _, _ in self.metrics},
            "final_time_s": float(self.exp["start_time"]),
            "communication_steps": 0,
            "terminated_by": None,
            "error": None,
        }
        lives: list[_Live] = []
        try:
            self.check_overrides(overrides)
            lives = self._instantiate(overrides)
            self._run_inner(lives, out, csv, all_variables, progress)
        except MasterError as e:
            out["error"] = str(e)
        finally:
            for lv in lives:
                if lv.c is not None:
                    try:
                        lv.s.fmi2FreeInstance(lv.c)
                    except Exception:
                        pass
                    lv.c = None
            for u in self.units:
                u.take_log()
        return out

    def _call(self, unit: Unit, call: str, f, *args):
        try:
            return f(*args)
        except FMICallException as e:
            raise MasterError(f"{unit.name}: {call}", f"returned {_STATUS[e.status] if 0 <= e.status < 6 else e.status}",
                              unit.take_log()) from None

    def _instantiate(self, overrides: dict) -> list[_Live]:
        exp = self.exp
        lives = []
        for u in self.units:
            lv = _Live(u)
            s = u.slave
            c = s.fmi2Instantiate(u.name.encode("utf-8"), 1, u.md.guid.encode("utf-8"),
                                  Path(u.unzip_dir, "resources").as_uri().encode("utf-8"),
                                  byref(u.callbacks), fmi2False, fmi2True)
            if not c:
                raise MasterError(f"{u.name}: fmi2Instantiate", "failed", u.take_log())
            lv.c = c
            s.component = c
            lives.append(lv)
            tol = exp.get("tolerance")
            self._call(u, "fmi2SetupExperiment", s.fmi2SetupExperiment, c,
                       fmi2True if tol is not None else fmi2False, float(tol or 0.0),
                       float(exp["start_time"]), fmi2True, float(exp["stop_time"]))
            params = dict(self.system["fmus"][u.name].get("parameters", {}))
            params.update(overrides.get(u.name, {}))
            for pname in sorted(params):
                value = params[pname]
                v = u.var(pname)
                vr = (fmi2ValueReference * 1)(v.vr)
                if v.type == "Real":
                    self._call(u, f"fmi2SetReal({pname})", s.fmi2SetReal, c, vr, 1, (fmi2Real * 1)(float(value)))
                elif v.type in ("Integer", "Enumeration"):
                    if not -(2**31) <= value < 2**31:
                        raise config_error(f"fmus.{u.name}.parameters.{pname}: {value} does not fit a 32-bit Integer")
                    self._call(u, f"fmi2SetInteger({pname})", s.fmi2SetInteger, c, vr, 1, (fmi2Integer * 1)(value))
                elif v.type == "Boolean":
                    self._call(u, f"fmi2SetBoolean({pname})", s.fmi2SetBoolean, c, vr, 1,
                               (fmi2Boolean * 1)(fmi2True if value else fmi2False))
                else:
                    if "\0" in value:
                        raise config_error(f"fmus.{u.name}.parameters.{pname}: contains a NUL byte")
                    self._call(u, f"fmi2SetString({pname})", s.fmi2SetString, c, vr, 1,
                               (fmi2String * 1)(value.encode("utf-8")))
            self._call(u, "fmi2EnterInitializationMode", s.fmi2EnterInitializationMode, c)
        # As OMSimulator (and master.rs): outputs read in Initialization Mode go to the
        # connected inputs before anyone exits, sources first (topological order).
        for k in self._init_order():
            self._mover(lives, *self.links[k])()
        for lv in lives:
            self._call(lv.unit, "fmi2ExitInitializationMode", lv.s.fmi2ExitInitializationMode, lv.c)
        return lives

    def _init_order(self) -> list[int]:
        """The links by the topological rank of their source unit (Kahn, ties in unit order,
        units on a cycle last), stable: master.rs's init_order."""
        n = len(self.units)
        edges = sorted({(fu, tu) for fu, _, tu, _ in self.links if fu != tu})
        indegree = [0] * n
        for _, tu in edges:
            indegree[tu] += 1
        rank = [None] * n
        nxt = 0
        while True:
            free = [u for u in range(n) if rank[u] is None and indegree[u] == 0]
            if not free:
                break
            u = free[0]
            rank[u] = nxt
            nxt += 1
            for fu, tu in edges:
                if fu == u:
                    indegree[tu] -= 1
        big = n + 1
        return sorted(range(len(self.links)),
                      key=lambda k: (rank[self.links[k][0]] if rank[self.links[k][0]] is not None else big,
                                     self.links[k][0]))

    def _getter(self, lives, ui: int, v: Var):
        """A function returning the variable as a float (Booleans 1.0/0.0)."""
        lv = lives[ui]
        u, s, c = lv.unit, lv.s, lv.c
        vr = (fmi2ValueReference * 1)(v.vr)
        call = f"fmi2Get{v.kind}({v.name})"
        if v.kind == "Real":
            buf = (fmi2Real * 1)()
            f = s.fmi2GetReal
        elif v.kind == "Integer":
            buf = (fmi2Integer * 1)()
            f = s.fmi2GetInteger
        else:
            buf = (fmi2Boolean * 1)()
            f = s.fmi2GetBoolean
        boolean = v.kind == "Boolean"

        def get():
            try:
                f(c, vr, 1, buf)
            except FMICallException as e:
                raise MasterError(f"{u.name}: {call}", f"returned {_STATUS[e.status]}", u.take_log()) from None
            x = buf[0]
            return (1.0 if x != 0 else 0.0) if boolean else float(x)

        return get

    def _mover(self, lives, fu: int, fv: Var, tu: int, tv: Var):
        """A function copying one output into one input (one get, one set, as master.rs)."""
        src, dst = lives[fu], lives[tu]
        sname, dname = src.unit.name, dst.unit.name
        fvr = (fmi2ValueReference * 1)(fv.vr)
        tvr = (fmi2ValueReference * 1)(tv.vr)
        if fv.kind == "Real":
            buf, get, put = (fmi2Real * 1)(), src.s.fmi2GetReal, dst.s.fmi2SetReal
        elif fv.kind == "Integer":
            buf, get, put = (fmi2Integer * 1)(), src.s.fmi2GetInteger, dst.s.fmi2SetInteger
        else:
            buf, get, put = (fmi2Boolean * 1)(), src.s.fmi2GetBoolean, dst.s.fmi2SetBoolean
        sc, dc = src.c, dst.c
        kind = fv.kind

        def move():
            try:
                get(sc, fvr, 1, buf)
            except FMICallException as e:
                raise MasterError(f"{sname}: fmi2Get{kind}", f"returned {_STATUS[e.status]}", src.unit.take_log()) from None
            try:
                put(dc, tvr, 1, buf)
            except FMICallException as e:
                raise MasterError(f"{dname}: fmi2Set{kind}", f"returned {_STATUS[e.status]}", dst.unit.take_log()) from None

        return move

    def _row_writer(self, lives, csv, all_variables):
        cols = self.csv_columns(all_variables)
        csv.write(",".join(["time"] + [f"{self.units[ui].name}.{v.name}" for ui, v in cols]) + "\n")
        groups = []  # per (unit, kind): vr array, buffer, getter, column positions
        for ui, lv in enumerate(lives):
            for kind, ctype, fname in (("Real", fmi2Real, "fmi2GetReal"), ("Integer", fmi2Integer, "fmi2GetInteger"),
                                       ("Boolean", fmi2Boolean, "fmi2GetBoolean")):
                vs = [v for uj, v in cols if uj == ui and v.kind == kind]
                if vs:
                    groups.append((lv, kind, (fmi2ValueReference * len(vs))(*[v.vr for v in vs]),
                                   (ctype * len(vs))(), getattr(lv.s, fname), fname))

        def write(t):
            fields = [rust_float(t)]
            for lv, kind, vrs, buf, f, fname in groups:
                try:
                    f(lv.c, vrs, len(vrs), buf)
                except FMICallException as e:
                    raise MasterError(f"{lv.unit.name}: {fname}", f"returned {_STATUS[e.status]}", lv.unit.take_log()) from None
                if kind == "Real":
                    fields.extend(rust_float(x) for x in buf)
                elif kind == "Integer":
                    fields.extend(str(x) for x in buf)
                else:
                    fields.extend("1" if x != 0 else "0" for x in buf)
            csv.write(",".join(fields) + "\n")

        return write

    def _derivative_mover(self, lives, fu: int, fv: Var, tu: int, tv: Var):
        """A function copying one output's first derivative into the input's (master.rs)."""
        src, dst = lives[fu], lives[tu]
        fvr = (fmi2ValueReference * 1)(fv.vr)
        tvr = (fmi2ValueReference * 1)(tv.vr)
        order = (fmi2Integer * 1)(1)
        buf = (fmi2Real * 1)()

        def move():
            try:
                src.s.fmi2GetRealOutputDerivatives(src.c, fvr, 1, order, buf)
            except FMICallException as e:
                raise MasterError(f"{src.unit.name}: fmi2GetRealOutputDerivatives", f"returned {_STATUS[e.status]}",
                                  src.unit.take_log()) from None
            try:
                dst.s.fmi2SetRealInputDerivatives(dst.c, tvr, 1, order, buf)
            except FMICallException as e:
                raise MasterError(f"{dst.unit.name}: fmi2SetRealInputDerivatives", f"returned {_STATUS[e.status]}",
                                  dst.unit.take_log()) from None

        return move

    def _run_inner(self, lives, out, csv, all_variables, progress):
        exp = self.exp
        start, h, stop = float(exp["start_time"]), float(exp["step_size"]), float(exp["stop_time"])
        movers = [self._mover(lives, *link) for link in self.links]
        movers += [self._derivative_mover(lives, *link) for link in self.derivative_links]
        metrics = out["metrics"]

        # Metric updaters (in the sorted name order of the Rust master).
        updaters = []
        cond_prev = {}
        for name, kind, data in self.metrics:
            if kind == "terminated":
                ui = data[0]
                uname = self.units[ui].name

                def up(t, name=name, uname=uname):
                    tb = out["terminated_by"]
                    if tb is not None and tb["fmu"] == uname:
                        metrics[name] = tb["time_s"]
            elif kind == "at_fall":
                cu, cv, wu, wv = data
                gc, gw = self._getter(lives, cu, cv), self._getter(lives, wu, wv)
                cond_prev[name] = False

                def up(t, name=name, gc=gc, gw=gw):
                    c = gc() != 0.0
                    if metrics[name] is None and cond_prev[name] and not c:
                        metrics[name] = gw()
                    cond_prev[name] = c
            elif kind == "max_until":
                until, ui, v = data
                g = self._getter(lives, ui, v)

                def up(t, name=name, g=g, until=until):
                    if t <= until:
                        x = g()
                        s = metrics[name]
                        metrics[name] = x if s is None else _fmax(s, x)
            else:
                ui, v = data
                g = self._getter(lives, ui, v)
                if kind == "final":
                    def up(t, name=name, g=g):
                        metrics[name] = g()
                elif kind == "max":
                    def up(t, name=name, g=g):
                        x = g()
                        s = metrics[name]
                        metrics[name] = x if s is None else _fmax(s, x)
                elif kind == "min":
                    def up(t, name=name, g=g):
                        x = g()
                        s = metrics[name]
                        metrics[name] = x if s is None else _fmin(s, x)
                else:  # first_true
                    def up(t, name=name, g=g):
                        if metrics[name] is None and g() != 0.0:
                            metrics[name] = t
            updaters.append(up)

        write_row = self._row_writer(lives, csv, all_variables) if csv is not None else None
        if write_row:
            write_row(start)
        for up in updaters:
            up(start)

        n_total = n_steps(exp)
        report_every = max(n_total // 100, 1)
        steppers = [(lv.unit, lv.s.fmi2DoStep, lv.c, lv.s) for lv in lives]
        for n in range(n_total):
            t = start + float(n) * h
            t_next = stop if n + 1 == n_total else start + float(n + 1) * h
            hh = t_next - t
            for m in movers:
                m()
            for u, do_step, c, s in steppers:
                try:
                    do_step(c, t, hh, fmi2True)
                except FMICallException as e:
                    call = f"fmi2DoStep(t = {rust_float(t)}, h = {rust_float(hh)})"
                    if e.status != _DISCARD:
                        raise MasterError(f"{u.name}: {call}", f"returned {_STATUS[e.status]}", u.take_log()) from None
                    flag = fmi2Boolean(fmi2False)
                    self._call(u, "fmi2GetBooleanStatus(fmi2Terminated)", s.fmi2GetBooleanStatus, c,
                               fmi2Terminated, byref(flag))
                    if not flag.value:
                        raise MasterError(f"{u.name}: {call}",
                                          "returned fmi2Discard without terminating (a fixed-step master cannot retry)",
                                          u.take_log())
                    tl = fmi2Real(0.0)
                    self._call(u, "fmi2GetRealStatus(fmi2LastSuccessfulTime)", s.fmi2GetRealStatus, c,
                               fmi2LastSuccessfulTime, byref(tl))
                    if out["terminated_by"] is None:
                        out["terminated_by"] = {"fmu": u.name, "time_s": tl.value}
            out["communication_steps"] = n + 1
            out["final_time_s"] = t_next
            for up in updaters:
                up(t_next)
            last = n + 1 == n_total or out["terminated_by"] is not None
            if write_row and (writes_row(exp, n + 1, t_next) or last):
                write_row(t_next)
            if progress and (n + 1) % report_every == 0:
                progress((n + 1) / n_total)
            if last:
                break
        for lv in lives:
            try:
                lv.s.fmi2Terminate(lv.c)
            except Exception:
                pass


def _fmax(a: float, b: float) -> float:
    """f64::max: NaN is ignored."""
    if a != a:
        return b
    if b != b:
        return a
    return b if b > a else a


def _fmin(a: float, b: float) -> float:
    if a != a:
        return b
    if b != b:
        return a
    return b if b < a else a


# ------------------------------------------------------------------ Monte Carlo members (Dask)

_WORKER_CACHE: dict = {}


def run_member(system: dict, fmus: dict, overrides: dict) -> dict:
    """Runs one member on a (Dask) worker. `fmus`: {instance: (file name, FMU bytes)}; the FMUs
    are written and loaded once per worker process and reused for later members."""
    key = (json.dumps(system, sort_keys=True),
           tuple(sorted((k, hashlib.sha256(b).hexdigest()) for k, (_, b) in fmus.items())))
    prepared = _WORKER_CACHE.get(key)
    if prepared is None:
        root = Path(tempfile.mkdtemp(prefix="aem_worker_"))
        paths = {}
        for inst, (fname, data) in fmus.items():
            p = root / "fmus" / inst / fname
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
            paths[inst] = p
        prepared = Prepared(system, root, fmu_paths=paths, unzip_root=root / "unzipped")
        _WORKER_CACHE[key] = prepared
    return prepared.run(overrides)


# ------------------------------------------------------------------ command line


def summary_json(out: dict) -> str:
    s = {
        "communication_steps": out["communication_steps"],
        "error": out["error"],
        "final_time_s": json_float(out["final_time_s"]),
        "metrics": {k: json_float(v) for k, v in sorted(out["metrics"].items())},
        "terminated_by": None if out["terminated_by"] is None else
        {"fmu": out["terminated_by"]["fmu"], "time_s": json_float(out["terminated_by"]["time_s"])},
    }
    return json.dumps(s, indent=2, sort_keys=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--system", default=str(DEFAULT_SYSTEM), help="system file (default: %(default)s)")
    ap.add_argument("--out", default="results/fmpy", help="output folder (default: %(default)s)")
    ap.add_argument("--stop-time", type=float, help="override experiment.stop_time [s]")
    ap.add_argument("--all-variables", action="store_true", help="write every variable to the CSV")
    args = ap.parse_args(argv)

    system_path = Path(args.system)
    system = load_system(system_path)
    if args.stop_time is not None:
        if not args.stop_time > system["experiment"]["start_time"]:
            ap.error("--stop-time must be > experiment.start_time")
        system["experiment"]["stop_time"] = args.stop_time
    out_dir = Path(args.out)
    started = time.perf_counter()
    with Prepared(system, system_path.parent) as prepared:
        out_dir.mkdir(parents=True, exist_ok=True)
        with open(out_dir / "results.csv", "w", newline="\n") as csv:
            out = prepared.run(csv=csv, all_variables=args.all_variables)
    elapsed = time.perf_counter() - started
    (out_dir / "summary.json").write_text(summary_json(out) + "\n")
    for k, v in sorted(out["metrics"].items()):
        print(f"{k:<32}{'n/a' if v is None else rust_float(v)}")
    print(f"{out['communication_steps']} steps in {elapsed:.1f} s")
    print(f"results: {out_dir / 'results.csv'}\nsummary: {out_dir / 'summary.json'}")
    if out["error"]:
        print(f"stopped early (rows so far are kept):\n{out['error']}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (MasterError, OSError, tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        print(f"venus_mission_fmpy.py: {e}", file=sys.stderr)
        sys.exit(1)
