"""Swarm Monte Carlo of the coupled ChipSat system through the FMUs with FMPy on Dask workers:
the Python counterpart of `aem montecarlo` (src/campaign.rs), member for member.

Usage:
    .venv/bin/python examples/swarm_dask.py --members N --workers W [--scheduler ADDRESS]
        [--seed S] [--dist NAME=SPEC ...] [--system FILE] [--out DIR] [--temperature-limit K]

What it does:
  * reads the system file (default examples/venus_mission.toml) and checks it against the FMUs
    (the runner of examples/venus_mission_fmpy.py, which follows the Rust master step for step);
  * draws every member's parameters with the documented SplitMix64 scheme of `aem montecarlo`:
    member i of seed S uses the stream started at S + i * 0x9E3779B97F4A7C15 (mod 2^64);
    uniform = (x >> 11) * 2^-53; normal = sqrt(-2 ln(1 - u1)) cos(2 pi u2) (two fresh
    uniforms per normal); lognormal = exp(mu + sigma * normal); distributions drawn in the
    order given. `--dist NAME=uniform:LOW:HIGH | normal:MEAN:STD | lognormal:MU:SIGMA`
    (repeatable); NAME is `instance.variable`, a bare variable name that exactly one FMU has,
    or several joined with `+` that receive the same value. Default (as the Rust CLI):
    density_scale=lognormal:0:0.1 and v0=normal:7237:20;
  * runs the members on Dask: with no --scheduler, a
    `LocalCluster(n_workers=W, threads_per_worker=1, processes=True)`; with --scheduler, a
    `Client(ADDRESS)` of an existing cluster, waiting (--timeout) until it has W workers
    (default 1). The runner module is sent to the workers with
    `Client.upload_file` and the FMU files are broadcast with `Client.scatter`, so workers need
    FMPy but neither the repository nor the FMU folder. Each worker process loads the FMUs
    once and instantiates them per member;
  * writes DIR/members.csv (parameter columns, the system's metrics, error), DIR/stats.json
    and DIR/stats.csv with the statistics of `aem montecarlo`: per metric count, mean, std
    (n - 1), p5/p50/p95 (numpy's default linear interpolation), min, max over the members
    that ran without error, failed_runs, failed (index, values and error of each failed
    member), thermal_criterion and fraction_under_thermal_limits (the entry pulse's
    peak_entry_chip_temperature_K <= limit) and fraction_with_power_at_47km
    (brownout_at_47km == 0), and DIR/dask_workers.json: which worker ran which member.

The system may be in either mode of the Rust master: with `mode = "model-exchange"` in its
[experiment] (examples/venus_mission_me.toml) the runner loads the FMUs as Model Exchange and
integrates the coupled system with one CVODE (FMPy's SUNDIALS), as `aem montecarlo` does.

The same seed and distributions give the same members and statistics as `aem montecarlo`
(same FMU binaries, either mode); results do not depend on the number of workers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import venus_mission_fmpy as vm  # noqa: E402

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15
DEFAULT_DISTS = [("density_scale", "lognormal:0:0.1"), ("v0", "normal:7237:20")]


# ------------------------------------------------------------------ random numbers


class SplitMix64:
    """SplitMix64 (Steele, Lea and Flood 2014; the constants of Vigna's reference code)."""

    def __init__(self, seed: int):
        self.state = seed & MASK

    @classmethod
    def for_member(cls, seed: int, i: int) -> "SplitMix64":
        return cls((seed + i * GOLDEN) & MASK)

    def next_u64(self) -> int:
        self.state = (self.state + GOLDEN) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def uniform(self) -> float:
        return float(self.next_u64() >> 11) * (1.0 / 9007199254740992.0)

    def normal(self) -> float:
        u1 = self.uniform()
        u2 = self.uniform()
        return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


def parse_distribution(spec: str) -> tuple[str, float, float]:
    """`uniform:low:high`, `normal:mean:std` or `lognormal:mu:sigma` (as Distribution::parse)."""
    parts = spec.split(":")

    def bad(m):
        return ValueError(f"distribution '{spec}': {m}")

    if len(parts) != 3:
        raise bad("expected uniform:low:high, normal:mean:std or lognormal:mu:sigma")
    try:
        a = float(parts[1])
    except ValueError:
        raise bad("first argument is not a number") from None
    try:
        b = float(parts[2])
    except ValueError:
        raise bad("second argument is not a number") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise bad("arguments must be finite")
    kind = parts[0]
    if kind == "uniform":
        if not b > a:
            raise bad("high must be > low")
    elif kind in ("normal", "lognormal"):
        if not b >= 0.0:
            raise bad("the spread must be >= 0")
    else:
        raise bad(f"unknown kind '{kind}'")
    return (kind, a, b)


def draw(dist: tuple[str, float, float], rng: SplitMix64) -> float:
    kind, a, b = dist
    if kind == "uniform":
        return a + (b - a) * rng.uniform()
    if kind == "normal":
        return a + b * rng.normal()
    return math.exp(a + b * rng.normal())


def draw_members(dists, members: int, seed: int) -> list[list[float]]:
    out = []
    for i in range(members):
        rng = SplitMix64.for_member(seed, i)
        out.append([draw(d, rng) for d in dists])
    return out


# ------------------------------------------------------------------ parameters


def resolve_param(prepared: vm.Prepared, name: str) -> list[tuple[str, str]]:
    """(instance, variable) targets of a user-written parameter name (as campaign.rs)."""
    targets = []
    names = [u.name for u in prepared.units]
    for part in name.split("+"):
        part = part.strip()
        inst, dot, var = part.partition(".")
        if dot and inst in names:
            targets.append((inst, var))
            continue
        owners = [u.name for u in prepared.units if u.var(part) is not None]
        if len(owners) == 1:
            targets.append((owners[0], part))
        elif not owners:
            raise ValueError(f"parameter '{part}': no FMU of the system has a variable of that name")
        else:
            raise ValueError(f"parameter '{part}' is ambiguous (in {', '.join(owners)}): write instance.{part}")
    return targets


def overrides_for(params, values) -> dict:
    o: dict = {}
    for targets, v in zip(params, values):
        for inst, var in targets:
            o.setdefault(inst, {})[var] = float(v)
    return o


# ------------------------------------------------------------------ statistics


def percentile(sorted_values: list[float], q: float) -> float:
    pos = q / 100.0 * float(len(sorted_values) - 1)
    lo, hi = math.floor(pos), math.ceil(pos)
    return sorted_values[lo] + (sorted_values[hi] - sorted_values[lo]) * (pos - float(lo))


def stats(values: list[float]) -> dict | None:
    if not values:
        return None
    n = float(len(values))
    total = 0.0
    for v in values:  # sequential, like Rust's Iterator::sum (no compensated summation)
        total += v
    mean = total / n
    var = 0.0
    if len(values) > 1:
        acc = 0.0
        for v in values:
            d = v - mean
            acc += d * d
        var = acc / (n - 1.0)
    s = sorted(values)
    return {"count": len(values), "mean": mean, "std": math.sqrt(var), "p5": percentile(s, 5.0),
            "p50": percentile(s, 50.0), "p95": percentile(s, 95.0), "min": s[0], "max": s[-1]}


THERMAL_METRIC = "peak_entry_chip_temperature_K"


def campaign_stats(records, metric_names, seed: int, temperature_limit: float,
                   columns=(), runs=(), mode: str = "co-simulation") -> dict:
    ok = [r for r in records if r["error"] is None]
    metrics = {}
    for m in sorted(metric_names):
        metrics[m] = stats([r["metrics"][m] for r in ok if r["metrics"].get(m) is not None])

    def frac(f):
        v = [x for x in (f(r) for r in ok) if x is not None]
        if not v or not ok:
            return None
        return sum(1 for x in v if x) / float(len(ok))

    has_thermal = THERMAL_METRIC in metric_names

    def thermal(r):
        t = r["metrics"].get(THERMAL_METRIC)
        return t is not None and t <= temperature_limit

    def power(r):
        if "brownout_at_47km" not in r["metrics"]:
            return None
        return r["metrics"]["brownout_at_47km"] == 0.0

    return {
        "members": len(records),
        "seed": seed,
        "mode": mode,
        "failed_runs": len(records) - len(ok),
        "failed": [{"index": i, "values": dict(zip(columns, values)),
                    "error": r["error"].replace("\n", " | ")}
                   for i, (r, values) in enumerate(zip(records, runs)) if r["error"] is not None],
        "metrics": metrics,
        "thermal_criterion": (f"{THERMAL_METRIC} <= {vm.rust_float(temperature_limit)} K"
                              if has_thermal else None),
        "fraction_under_thermal_limits": frac(thermal) if has_thermal else None,
        "fraction_with_power_at_47km": frac(power),
    }


def write_outputs(out: Path, columns, metric_names, runs, records, st):
    out.mkdir(parents=True, exist_ok=True)
    lines = [",".join(list(columns) + list(metric_names) + ["error"])]
    for values, r in zip(runs, records):
        row = [vm.rust_float(v) for v in values]
        for m in metric_names:
            x = r["metrics"].get(m)
            row.append("" if x is None else vm.rust_float(x))
        e = r["error"]
        row.append("" if e is None else '"' + e.replace('"', "'").replace("\n", " | ") + '"')
        lines.append(",".join(row))
    (out / "members.csv").write_text("\n".join(lines) + "\n")
    csv = ["metric,count,mean,std,p5,p50,p95,min,max"]
    for m, s in st["metrics"].items():
        if s is None:
            csv.append(f"{m},0,,,,,,,")
        else:
            csv.append(",".join([m, str(s["count"])] + [vm.rust_float(s[k]) for k in
                                                        ("mean", "std", "p5", "p50", "p95", "min", "max")]))
    (out / "stats.csv").write_text("\n".join(csv) + "\n")
    js = dict(st)
    js["metrics"] = {m: None if s is None else {k: (vm.json_float(v) if isinstance(v, float) else v)
                                                for k, v in s.items()} for m, s in st["metrics"].items()}
    (out / "stats.json").write_text(json.dumps(js, indent=2))


def write_histogram(out: Path, metric: str, records, members: int, seed: int):
    """Histogram of one metric over the successful members (20 bins, as `aem montecarlo`)."""
    values = [r["metrics"][metric] for r in records if r["error"] is None and r["metrics"].get(metric) is not None]
    if not values:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(10, 3.8))
    ax.hist(values, bins=20)
    ax.set_title(f"{metric} over {members} members (seed {seed})")
    ax.set_xlabel(metric)
    ax.set_ylabel("members")
    fig.tight_layout()
    path = out / f"histogram_{metric}.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


# ------------------------------------------------------------------ command line


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--members", type=int, default=100)
    ap.add_argument("--workers", type=int,
                    help="without --scheduler: the LocalCluster's worker processes (default: the "
                         "number of cores); with --scheduler: wait until the cluster has at "
                         "least this many workers (default 1)")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="seconds to wait for the scheduler and its workers (default: %(default)s)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dist", action="append", default=[], metavar="NAME=SPEC")
    ap.add_argument("--system", default=str(vm.DEFAULT_SYSTEM))
    ap.add_argument("--out", default="results/swarm_dask")
    ap.add_argument("--metric", default="useful_time_s", help="metric shown in the histogram PNG (default: %(default)s)")
    ap.add_argument("--temperature-limit", type=float, default=398.15,
                    help="electronics limit for the thermal fraction [K] (default: %(default)s)")
    args = ap.parse_args(argv)
    if args.members < 1:
        ap.error("--members must be at least 1")
    if not 0 <= args.seed <= MASK:
        ap.error("--seed must fit an unsigned 64-bit integer")
    if args.workers is not None and args.workers < 1:
        ap.error("--workers must be at least 1")
    if not args.timeout > 0:
        ap.error("--timeout must be positive")

    pairs = []
    for s in args.dist:
        name, eq, spec = s.partition("=")
        if not eq:
            ap.error(f"--dist {s}: expected NAME=VALUE")
        pairs.append((name.strip(), spec.strip()))
    if not pairs:
        pairs = list(DEFAULT_DISTS)

    system_path = Path(args.system)
    system = vm.load_system(system_path)
    with vm.Prepared(system, system_path.parent) as prepared:
        params, dists = [], []
        for name, spec in pairs:
            try:
                params.append(resolve_param(prepared, name))
                dists.append(parse_distribution(spec))
            except ValueError as e:
                ap.error(f"--dist {name}: {e}")
        runs = draw_members(dists, args.members, args.seed)
        prepared.check_overrides(overrides_for(params, runs[0]))
        metric_names = [name for name, _, _ in prepared.metrics]
        if args.metric not in metric_names:
            ap.error(f"--metric {args.metric}: the system defines the metrics {', '.join(metric_names)}")
        fmus = {u.name: (u.path.name, u.path.read_bytes()) for u in prepared.units}

    from dask.distributed import Client, LocalCluster, as_completed

    started = time.perf_counter()
    cluster = None
    if args.scheduler:
        try:
            client = Client(args.scheduler, timeout=args.timeout)
        except (OSError, TimeoutError) as e:
            raise vm.MasterError(f"--scheduler {args.scheduler}", f"cannot connect ({e})") from e
        wanted = args.workers or 1
        try:
            client.wait_for_workers(wanted, timeout=args.timeout)
        except (OSError, TimeoutError) as e:
            have = len(client.scheduler_info().get("workers", {}))
            client.close()
            raise vm.MasterError(f"--scheduler {args.scheduler}",
                                 f"{have} workers after {args.timeout:g} s, --workers asks "
                                 f"for {wanted}") from e
    else:
        cluster = LocalCluster(n_workers=args.workers or os.cpu_count() or 1,
                               threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        # The runner module travels to every worker (now and joining later); it is imported
        # there when the first task is unpickled.
        client.upload_file(str(HERE / "venus_mission_fmpy.py"), load=False)
        [fmus_f] = client.scatter([fmus], broadcast=True)
        # Every worker holds the FMUs before the members go out: the scheduler then spreads
        # them by load, instead of keeping them near the first copies of their input.
        client.replicate([fmus_f])
        holders = set(client.who_has([fmus_f]).get(fmus_f.key, ()))
        missing = set(client.scheduler_info().get("workers", {})) - holders
        if missing:
            print(f"swarm_dask.py: the FMUs are not yet on {len(missing)} worker(s); "
                  "they will be copied on demand", file=sys.stderr)
        futures = [client.submit(vm.run_member, system, fmus_f, overrides_for(params, v), pure=False)
                   for v in runs]
        index = {f.key: i for i, f in enumerate(futures)}
        records: list = [None] * len(runs)
        done = 0
        for fut in as_completed(futures):
            records[index[fut.key]] = fut.result()
            done += 1
            if done == len(runs) or done % max(len(runs) // 20, 1) == 0:
                print(f"\r{done}/{len(runs)} members", end="\n" if done == len(runs) else "", file=sys.stderr)
        n_workers = len(client.scheduler_info().get("workers", {}))
        # Where each member ran: the worker that holds its result.
        placement = {index[k]: sorted(v)[0] if v else None
                     for k, v in client.who_has(futures).items()}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.perf_counter() - started

    out = Path(args.out)
    mode = system["experiment"].get("mode", "co-simulation")
    st = campaign_stats(records, metric_names, args.seed, args.temperature_limit,
                        [name for name, _ in pairs], runs, mode)
    write_outputs(out, [name for name, _ in pairs], metric_names, runs, records, st)
    by_worker: dict = {}
    for i in range(len(runs)):
        by_worker.setdefault(placement.get(i) or "unknown", []).append(i)
    (out / "dask_workers.json").write_text(json.dumps(
        {"workers": n_workers, "members_by_worker": dict(sorted(by_worker.items()))},
        indent=2) + "\n")
    print(f"{st['members']} members, seed {st['seed']}, {st['failed_runs']} failed "
          f"({mode}, {n_workers} Dask workers, {elapsed:.1f} s)")
    for w, ms in sorted(by_worker.items()):
        print(f"  {w}: {len(ms)} members")
    print(f"{'metric':<30} {'mean':>12} {'std':>12} {'p5':>12} {'p50':>12} {'p95':>12}")
    for m, s in st["metrics"].items():
        if s is not None:
            print(f"{m:<30} " + " ".join(f"{s[k]:>12.5e}" for k in ("mean", "std", "p5", "p50", "p95")))
    if st["fraction_under_thermal_limits"] is not None:
        print(f"under the thermal limit ({st['thermal_criterion']}): "
              f"fraction {st['fraction_under_thermal_limits']:.3f}")
    if st["fraction_with_power_at_47km"] is not None:
        print(f"fraction with power left at 47 km: {st['fraction_with_power_at_47km']:.3f}")
    png = write_histogram(out, args.metric, records, args.members, args.seed)
    print(f"statistics: {out / 'stats.json'}")
    if png:
        print(f"histogram: {png}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (vm.MasterError, OSError, vm.tomllib.TOMLDecodeError, json.JSONDecodeError) as e:
        print(f"swarm_dask.py: {e}", file=sys.stderr)
        sys.exit(1)
