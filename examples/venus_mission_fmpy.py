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

With `mode = "model-exchange"` in [experiment] (examples/venus_mission_me.toml) the FMUs are
loaded as Model Exchange (`fmpy.fmi2.FMU2Model`) and the run follows the Rust master's
src/master/me.rs instead: one CVODE (FMPy's SUNDIALS; BDF, dense, rtol = experiment.tolerance
or 1e-6, atol = rtol x each state's nominal) over the concatenated states; every FMU's time
and states set and the continuous connections passed at each right-hand side and root
function; the metrics on the grid by CVodeGetDky; event iteration with fmi2NewDiscreteStates
at roots, time and step events; terminateSimulation ends the run. Same FMUs, same numbers as
the Rust master (tests/python_examples.rs). Unlike the master it does not check for
algebraic loops (the connections are passed sources first).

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
    FMU2Model,
    FMU2Slave,
    fmi2EventInfo,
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
MODES = ("co-simulation", "model-exchange")
DEFAULT_RTOL = 1e-6  # the Rust master's CVODE tolerance without experiment.tolerance (me.rs)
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
    mode = exp.setdefault("mode", "co-simulation")
    if mode not in MODES:
        raise config_error(f"{path}: experiment.mode = {mode!r}: expected \"co-simulation\" or \"model-exchange\"")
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


def n_steps_of(exp: dict) -> int:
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

    def __init__(self, name: str, path: Path, unzip_root: Path, mode: str = "co-simulation"):
        self.name = name
        self.path = Path(path)
        if not self.path.is_file():
            raise config_error(f"fmus.{name}: FMU file {self.path} does not exist")
        self.md = read_model_description(str(self.path))
        self.me = mode == "model-exchange"
        if self.me and self.md.modelExchange is None:
            raise config_error(f"fmus.{name}: {self.path} is not a Model Exchange FMU "
                               "(experiment.mode = \"model-exchange\")")
        if not self.me and self.md.coSimulation is None:
            raise config_error(f"fmus.{name}: {self.path} is not a Co-Simulation FMU")
        self.unzip_dir = extract(str(self.path), unzipdir=str(Path(unzip_root) / name))
        self.vars = [Var(sv) for sv in self.md.modelVariables]
        self.by_name = {v.name: v for v in self.vars}
        self.log: list[str] = []
        # One class per interface: FMU2Model's functions are those of Model Exchange.
        kind, iface = (FMU2Model, self.md.modelExchange) if self.me else (FMU2Slave, self.md.coSimulation)
        self.slave = kind(
            guid=self.md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=iface.modelIdentifier,
            instanceName=name,
        )
        self.nx = self.md.numberOfContinuousStates if self.me else 0
        self.nz = (self.md.numberOfEventIndicators or 0) if self.me else 0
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
        self.me = self.exp.get("mode", "co-simulation") == "model-exchange"
        self._tmp = None
        if unzip_root is None:
            self._tmp = tempfile.mkdtemp(prefix="aem_fmpy_")
            unzip_root = self._tmp
        self.units: list[Unit] = []
        try:
            for name in sorted(system["fmus"]):
                path = (fmu_paths or {}).get(name) or resolve_fmu_path(system["fmus"][name], Path(system_dir))
                self.units.append(Unit(name, path, Path(unzip_root), self.exp.get("mode", "co-simulation")))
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
            if self.me:
                continue  # Model Exchange passes the connections at every right-hand side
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
            if self.me:
                _run_me(self, lives, out, csv, all_variables, progress)
            else:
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
            # fmi2ModelExchange = 0, fmi2CoSimulation = 1
            c = s.fmi2Instantiate(u.name.encode("utf-8"), 0 if self.me else 1, u.md.guid.encode("utf-8"),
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

    def _updaters(self, lives, out) -> list:
        """Per metric (in the sorted name order of the Rust master) a function of the time
        that updates it from the FMUs' present values."""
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
        return updaters

    def _run_inner(self, lives, out, csv, all_variables, progress):
        exp = self.exp
        start, h, stop = float(exp["start_time"]), float(exp["step_size"]), float(exp["stop_time"])
        movers = [self._mover(lives, *link) for link in self.links]
        movers += [self._derivative_mover(lives, *link) for link in self.derivative_links]
        updaters = self._updaters(lives, out)

        write_row = self._row_writer(lives, csv, all_variables) if csv is not None else None
        if write_row:
            write_row(start)
        for up in updaters:
            up(start)

        n_total = n_steps_of(exp)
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


# ------------------------------------------------------------------ Model Exchange

# CVODE through FMPy's SUNDIALS (the bindings FMPy itself uses), with the few functions FMPy
# does not bind.
_CV_ONE_STEP = 2
_CV_TSTOP_RETURN = 1
_CV_ROOT_RETURN = 2
_SUNDIALS = None


def _sundials():
    """FMPy's SUNDIALS bindings plus CVodeGetDky, CVodeSetStopTime, CVodeSetMaxHnilWarns and
    the destructors (loaded on first use: a co-simulation never needs them)."""
    global _SUNDIALS
    if _SUNDIALS is None:
        from ctypes import POINTER as P, c_double, c_int, c_void_p
        import fmpy.sundials as sd
        from fmpy.sundials import libraries as lib
        from fmpy.sundials.sundials_nvector import N_Vector

        def bind(library, name, argtypes, restype=c_int):
            f = getattr(library, name, None)
            if f is None:  # a destructor missing: the few bytes are not freed
                return lambda *args: None
            f.argtypes, f.restype = argtypes, restype
            return f

        sd.CVodeGetDky = bind(lib.sundials_cvode, "CVodeGetDky", [c_void_p, c_double, c_int, N_Vector])
        sd.CVodeSetStopTime = bind(lib.sundials_cvode, "CVodeSetStopTime", [c_void_p, c_double])
        sd.CVodeSetMaxHnilWarns = bind(lib.sundials_cvode, "CVodeSetMaxHnilWarns", [c_void_p, c_int])
        sd.SUNLinSolFree_ = bind(lib.sundials_core, "SUNLinSolFree", [c_void_p])
        sd.SUNMatDestroy_ = bind(lib.sundials_core, "SUNMatDestroy", [c_void_p], None)
        sd.N_VDestroy_ = bind(lib.sundials_core, "N_VDestroy", [c_void_p], None)
        sd.SUNContext_Free_ = bind(lib.sundials_core, "SUNContext_Free", None)
        _SUNDIALS = sd
    return _SUNDIALS


class _MeFmu:
    """One Model Exchange FMU of the coupled system: its slices of the state and indicator
    vectors and its raw FMI functions (status checked here)."""

    def __init__(self, lv: _Live, x0: int, z0: int):
        self.lv, self.unit, self.c = lv, lv.unit, lv.c
        self.nx, self.nz = lv.unit.nx, lv.unit.nz
        self.x0, self.z0 = x0, z0
        fns = lv.s._functions
        self.f = {k: fns[k] for k in ("fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
                                      "fmi2GetEventIndicators", "fmi2GetContinuousStates",
                                      "fmi2NewDiscreteStates", "fmi2CompletedIntegratorStep",
                                      "fmi2EnterEventMode", "fmi2EnterContinuousTimeMode",
                                      "fmi2GetNominalsOfContinuousStates")}
        self.info = fmi2EventInfo()

    def call(self, name: str, *args, what: str | None = None):
        res = self.f[name](self.c, *args)
        if res > 1:  # worse than fmi2Warning
            label = _STATUS[res] if 0 <= res < len(_STATUS) else str(res)
            raise MasterError(f"{self.unit.name}: {what or name}", f"returned {label}", self.unit.take_log())


def _run_me(prep: "Prepared", lives, out, csv, all_variables, progress):
    """The model-exchange run of the Rust master (src/master/me.rs), call for call: one CVODE
    (BDF, dense, rtol = experiment.tolerance or 1e-6, atol = rtol x each state's nominal) over
    every FMU's states; at every right-hand side and root function each FMU gets the time and
    its states and the continuous Real connections are passed (sources first); discrete
    connections only in event mode. Grid points t = start + n h inside a step come from
    CVodeGetDky (the points that write a CSV row; the metrics there, at every step's end and
    after every event: me.rs reads only the sampled extrema at a step's end, with the same
    metrics, as `final` takes the last point and the Booleans of `first_true`/`at_fall`
    change only at events); at a root,
    time or step event every FMU enters event mode and iterates fmi2NewDiscreteStates, and
    CVODE restarts (CVodeReInit). terminateSimulation ends the run as the entry FMU's impact
    Discard ends a co-simulation. Unlike me.rs this does not check for algebraic loops."""
    from ctypes import POINTER as P, c_double, c_int, c_void_p, cast

    sd = _sundials()
    exp = prep.exp
    t0, h, stop = float(exp["start_time"]), float(exp["step_size"]), float(exp["stop_time"])
    rtol = float(exp.get("tolerance") or DEFAULT_RTOL)
    fmus, nx, nz = [], 0, 0
    for lv in lives:
        fmus.append(_MeFmu(lv, nx, nz))
        nx, nz = nx + lv.unit.nx, nz + lv.unit.nz
    n = max(nx, 1)  # a system without states integrates one dummy state, x' = 0
    order = prep._init_order()
    all_movers = [prep._mover(lives, *prep.links[k]) for k in order]
    cont_movers = [prep._mover(lives, *prep.links[k]) for k in order
                   if prep.links[k][1].type == "Real" and prep.links[k][1].continuous
                   and prep.links[k][3].continuous]
    all_getters = [prep._getter(lives, prep.links[k][0], prep.links[k][1]) for k in order]
    updaters = prep._updaters(lives, out)
    write_row = prep._row_writer(lives, csv, all_variables) if csv is not None else None
    counts = {"rhs": 0, "g": 0}
    failure = []

    def set_point(t, base):
        """Every FMU at t with its states from the doubles at address `base`."""
        for f in fmus:
            f.call("fmi2SetTime", c_double(t))
            if f.nx:
                f.call("fmi2SetContinuousStates", cast(base + 8 * f.x0, P(c_double)), f.nx)
        for m in cont_movers:
            m()

    def read_states(yp, which):
        for f, w in zip(fmus, which):
            if f.nx and w:
                f.call("fmi2GetContinuousStates", cast(yp + 8 * f.x0, P(c_double)), f.nx)

    def record(t, row):
        for up in updaters:
            up(t)
        if row and write_row:
            write_row(t)

    def event_iteration(t):
        states_changed = [False] * len(fmus)
        for _ in range(1000):
            for m in all_movers:
                m()
            before = [g() for g in all_getters]
            needed, next_event = False, None
            for i, f in enumerate(fmus):
                f.call("fmi2NewDiscreteStates", byref(f.info))
                needed |= bool(f.info.newDiscreteStatesNeeded)
                states_changed[i] |= bool(f.info.valuesOfContinuousStatesChanged)
                if f.info.terminateSimulation:
                    return i, None, states_changed
                if f.info.nextEventTimeDefined:
                    te = f.info.nextEventTime
                    if next_event is None or te < next_event[0]:
                        next_event = (te, i)
            if needed:
                continue
            for m in all_movers:
                m()
            if before == [g() for g in all_getters]:
                return None, next_event, states_changed
        raise MasterError(f"event iteration at t = {rust_float(t)} s",
                          "fmi2NewDiscreteStates did not settle in 1000 rounds")

    def end(i, t):
        out["terminated_by"] = {"fmu": fmus[i].unit.name, "time_s": t}
        out["final_time_s"] = t
        record(t, True)

    def evaluate(t, y, result, name, what, recoverable):
        """set_point(t, y), then every FMU's `name` (derivatives or event indicators) into its
        slice of `result` (x0/nx or z0/nz): CVODE's callback status."""
        try:
            set_point(t, cast(sd.NV_DATA_S(y), c_void_p).value)
            base = cast(result, c_void_p).value
            if what == "x" and nx == 0:
                cast(base, P(c_double))[0] = 0.0  # the dummy state
            for f in fmus:
                k, m = (f.x0, f.nx) if what == "x" else (f.z0, f.nz)
                if m:
                    f.call(name, cast(base + 8 * k, P(c_double)), m)
            return 0
        except MasterError as e:
            failure[:] = [e]
            return 1 if recoverable and e.message == "returned Discard" else -1

    def rhs(t, y, ydot, _ud):
        counts["rhs"] += 1
        return evaluate(t, y, sd.NV_DATA_S(ydot), "fmi2GetDerivatives", "x", True)

    def roots(t, y, g, _ud):
        counts["g"] += 1
        return evaluate(t, y, g, "fmi2GetEventIndicators", "z", False)

    # Initialization Mode is left by _instantiate; an ME FMU is now in Event Mode.
    started = time.perf_counter()
    term, next_event, _ = event_iteration(t0)
    if term is not None:
        end(term, t0)
        return
    for f in fmus:
        f.call("fmi2EnterContinuousTimeMode")

    ctx = sd.SUNContext()
    mem = c_void_p()
    y = atol = dky = mat = ls = None
    if sd.SUNContext_Create(sd.SUN_COMM_NULL, byref(ctx)) != 0:
        raise MasterError("SUNContext_Create", "failed")
    try:
        y, atol, dky = (sd.N_VNew_Serial(n, ctx) for _ in range(3))
        yp = cast(sd.NV_DATA_S(y), c_void_p).value
        yarr = cast(yp, P(c_double))
        yarr[0] = 0.0
        read_states(yp, [True] * len(fmus))
        nominal = (c_double * n)(*([1.0] * n))
        for f in fmus:
            if f.nx:
                f.call("fmi2GetNominalsOfContinuousStates", cast(cast(nominal, c_void_p).value + 8 * f.x0,
                                                                 P(c_double)), f.nx)
        ap = cast(sd.NV_DATA_S(atol), c_void_p).value
        aarr = cast(ap, P(c_double))
        for k in range(n):
            nom = abs(nominal[k])
            aarr[k] = rtol * (nom if math.isfinite(nom) and nom > 0.0 else 1.0)
        set_point(t0, yp)
        record(t0, True)

        def check(name, flag):
            if flag < 0:
                if failure:
                    raise failure[0]
                raise MasterError(f"CVODE: {name}", f"failed with flag {flag}")
            return flag

        mem.value = sd.CVodeCreate(sd.CV_BDF, ctx)
        rhs_c, roots_c = sd.CVRhsFn(rhs), sd.CVRootFn(roots)
        check("CVodeInit", sd.CVodeInit(mem, rhs_c, t0, y))
        check("CVodeSetMaxHnilWarns", sd.CVodeSetMaxHnilWarns(mem, -1))
        check("CVodeSVtolerances", sd.CVodeSVtolerances(mem, rtol, atol))
        mat = sd.SUNDenseMatrix(n, n, ctx)
        ls = sd.SUNLinSol_Dense(y, mat, ctx)
        check("CVodeSetLinearSolver", sd.CVodeSetLinearSolver(mem, ls, mat))
        check("CVodeSetMaxNumSteps", sd.CVodeSetMaxNumSteps(mem, 100_000))
        if nz:
            check("CVodeRootInit", sd.CVodeRootInit(mem, nz, roots_c))
            check("CVodeSetNoInactiveRootWarn", sd.CVodeSetNoInactiveRootWarn(mem))

        n_steps = n_steps_of(exp)

        def grid(k):
            return stop if k >= n_steps else t0 + float(k) * h

        def stop_for(ev):
            return stop if ev is None else min(ev[0], stop)

        report_every = max(n_steps // 100, 1)

        def at_grid_point(k, t, row):
            """Grid point k (the FMUs at t): the metrics and a row, if `row`; returns k + 1."""
            if row:
                record(t, True)
            out["communication_steps"], out["final_time_s"] = k, t
            if progress and k % report_every == 0:
                progress(k / n_steps)
            return k + 1

        k = 1
        tret = c_double(t0)
        dp = cast(sd.NV_DATA_S(dky), c_void_p).value
        check("CVodeSetStopTime", sd.CVodeSetStopTime(mem, stop_for(next_event)))
        while True:
            for u in prep.units:
                u.take_log()
            failure.clear()
            flag = check("CVode", sd.CVode(mem, stop, y, byref(tret), _CV_ONE_STEP))
            out["integrator_steps"] = out.get("integrator_steps", 0) + 1
            t = tret.value
            # The grid points inside the step that write a row, by interpolation (the metrics
            # are sampled there, at every step's end and after every event).
            while k <= n_steps and t >= grid(k) and t != grid(k):
                tg = grid(k)
                row = writes_row(exp, k, tg) or k == n_steps
                if row:
                    check("CVodeGetDky", sd.CVodeGetDky(mem, tg, 0, dky))
                    set_point(tg, dp)
                k = at_grid_point(k, tg, row)
            time_event = next_event is not None and t >= next_event[0]
            set_point(t, yp)
            step_event, ended = False, None
            enter, terminate = fmi2Boolean(), fmi2Boolean()
            for i, f in enumerate(fmus):
                f.call("fmi2CompletedIntegratorStep", fmi2True, byref(enter), byref(terminate))
                step_event |= bool(enter.value)
                if terminate.value and ended is None:
                    ended = i
            if ended is not None:
                end(ended, t)
                break
            at_grid = k <= n_steps and t == grid(k)
            event = flag == _CV_ROOT_RETURN or time_event or step_event
            if not event and not at_grid:
                record(t, False)
            if event:
                for f in fmus:
                    f.call("fmi2EnterEventMode")
                term, next_event, changed = event_iteration(t)
                out.setdefault("event_times", []).append(t)
                if term is not None:
                    end(term, t)
                    break
                for f in fmus:
                    f.call("fmi2EnterContinuousTimeMode")
                read_states(yp, changed)
                if next_event is not None and next_event[0] <= t:
                    raise MasterError(f"{fmus[next_event[1]].unit.name}: fmi2NewDiscreteStates",
                                      f"nextEventTime = {next_event[0]} s is not after the event at t = {t} s")
                set_point(t, yp)
                if not at_grid:
                    record(t, False)
                check("CVodeReInit", sd.CVodeReInit(mem, t, y))
            if at_grid:
                k = at_grid_point(k, t, True)
            if k > n_steps or t >= stop:
                break
            check("CVodeSetStopTime", sd.CVodeSetStopTime(mem, stop_for(next_event)))
    finally:
        out["rhs_evaluations"], out["event_indicator_evaluations"] = counts["rhs"], counts["g"]
        out["simulation_wall_time_s"] = time.perf_counter() - started
        if mem.value:
            sd.CVodeFree(byref(mem))
        if ls:
            sd.SUNLinSolFree_(ls)
        if mat:
            sd.SUNMatDestroy_(mat)
        for v in (y, atol, dky):
            if v:
                sd.N_VDestroy_(v)
        sd.SUNContext_Free_(byref(ctx))
    for lv in lives:
        try:
            lv.s.fmi2Terminate(lv.c)
        except Exception:
            pass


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
