"""``oleostrut optimise``: charge and orifice design of the single- and double-stage strut
(docs/oleostrut.md §18), with SciPy's differential_evolution, every generation evaluated as Dask
tasks.

    oleostrut optimise            single and double stage, then the paper's question
    oleostrut optimise --quick    small populations and few generations (CI)
    oleostrut optimise --pareto 4 also an epsilon-constraint front of (n_725, bump dN) per stage

Design variables (bounds: --bound NAME=LO,HI): gas.primary.pressure and .volume,
gas.secondary.pressure and .volume (double stage only; the single stage is the strut with no
secondary chamber), the compression orifice area and the rebound orifice area. The FMU has no
orifice-area parameter: the areas are N_c A_o and N_e A_o with A_o = pi d_o^2/4 (§5.1), so the
compression area is optimised through ``orifice.diameter`` at the default N_c = 4 and the rebound
area through the integer ``orifice.count_extension`` N_e (1 to 6), A_e = N_e A_o.

Objective: the limit load factor n_725 of the 29.725 limit drop at the design condition (weight
3500 kg, sink speed 3.05 m/s, lift 2/3; drops.limit_drop). Constraints: the heave frequency of the
static stiffness in series with the tyre in a band (ground resonance; §8.1), the static stroke in
a band, the stroke margin of the 29.727 reserve drop at least --reserve-margin, and with
--bump-limit a semi-prepared bump dN at most that. Constraint violations are added to the
objective as penalties (each normalised by its band), so the optimiser is unconstrained; the
optimum is re-evaluated on its own and its constraints are reported.

The paper's question (can a double-stage strut have both the lower landing load and the lower bump
response?) is answered with a third optimisation: the double stage with its bump dN held at or
below that of the optimised single stage. If its n_725 is below the single stage's, it wins on
both.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .. import configurations, paths, roads
from . import drops, execution

G = 9.80665

BOUNDS_DOUBLE = {
    "gas.primary.pressure": (1.0e6, 8.0e6),
    "gas.primary.volume": (3.0e-4, 1.6e-3),
    "gas.secondary.pressure": (3.0e6, 1.6e7),
    "gas.secondary.volume": (1.0e-4, 1.2e-3),
    "orifice.diameter": (3.5e-3, 8.0e-3),
    "orifice.count_extension": (1, 6),
}
BOUNDS_SINGLE = {
    k: v
    for k, v in {
        **BOUNDS_DOUBLE,
        "gas.primary.pressure": (0.5e6, 6.0e6),
        "gas.primary.volume": (6.0e-4, 2.8e-3),
    }.items()
    if not k.startswith("gas.secondary")
}
INTEGERS = {"orifice.count_extension"}


@dataclass(frozen=True)
class Problem:
    config: str
    bounds: tuple  # ((name, (lo, hi)), ...)
    weight: float = 3500.0
    sink_speed: float = 3.05
    lift: float = 2.0 / 3.0
    heave_band: tuple = (1.3, 1.7)  # Hz
    static_stroke_band: tuple = (0.03, 0.24)  # m
    reserve_margin: float = 0.010  # m
    bump_limit: float | None = None
    bump: bool = True  # evaluate the bump dN (needed for the report and the bump limit)
    fixed: tuple = field(default_factory=tuple)  # other start values

    @property
    def names(self):
        return [n for n, _ in self.bounds]

    def values(self, x) -> dict:
        v = dict(self.fixed)
        for (name, _), xi in zip(self.bounds, x, strict=True):
            v[name] = int(round(xi)) if name in INTEGERS else float(xi)
        if self.config == "single":
            v["gas.secondary.volume"] = 0.0
        return v


def heave_frequency(static_stiffness, tire_stiffness, mass):
    k = static_stiffness * tire_stiffness / (static_stiffness + tire_stiffness)
    return math.sqrt(k / mass) / (2 * math.pi)


def evaluate_design(runner, problem: Problem, x) -> dict:
    """Every figure of one design; ``violation`` = 0 when it satisfies every constraint."""
    p = problem
    charge = p.values(x)
    out = {"design": charge}
    s_max, a_a = runner.defaults["strut.stroke_max"], runner.defaults["strut.area_pneumatic"]
    v_total = charge["gas.primary.volume"] + charge.get("gas.secondary.volume", 0.0)
    # The FMU refuses a gas volume that closes within the stroke (§4.5): infeasible, with a
    # penalty that points back into the feasible region.
    if v_total - a_a * s_max <= 1e-5:
        out.update(violation=10.0 + (a_a * s_max + 1e-5 - v_total) / 1e-4, feasible=False)
        return out
    calc = runner.start({**charge, "upper.mass": p.weight, "lift_fraction": 0.0})
    f_h = heave_frequency(
        calc["strut.static_stiffness"], runner.defaults["tire.stiffness"], p.weight
    )
    s_s = calc["strut.static_stroke"]
    h = p.sink_speed**2 / (2 * G)
    lim = drops.limit_drop(runner, charge, p.weight, h, p.lift)
    res = drops.reserve_drop(runner, charge, p.weight, h, p.lift)
    dn = drops.bump_delta_n(runner, charge, p.weight, roads.SEMI_PREPARED) if p.bump else math.nan

    def band(value, lo, hi):
        return max(0.0, lo - value, value - hi) / (hi - lo)

    parts = {
        "heave": band(f_h, *p.heave_band),
        "static_stroke": band(s_s, *p.static_stroke_band),
        "reserve": max(0.0, p.reserve_margin - res["stroke_margin"]) / 0.01,
        "limit_bottoming": max(0.0, -lim["direct"]["stroke_margin"]) / 0.01,
        "bump": 0.0 if p.bump_limit is None else max(0.0, dn - p.bump_limit) / 0.05,
    }
    out.update(
        n_725=lim["n_725"],
        n_direct=lim["n_direct"],
        strut_force_peak=lim["direct"]["force_peak"],
        stroke_peak=lim["direct"]["stroke_peak"],
        efficiency=lim["direct"]["efficiency"],
        heave_frequency=f_h,
        static_stroke=s_s,
        reserve_stroke_margin=res["stroke_margin"],
        bump_delta_n=dn,
        violations=parts,
        violation=sum(parts.values()),
        feasible=sum(parts.values()) == 0.0,
    )
    return out


def objective_value(e: dict) -> float:
    """n_725 plus 10 per unit of normalised violation (a failed design: 100)."""
    if "n_725" not in e:
        return 50.0 + 10.0 * e["violation"]
    return e["n_725"] + 10.0 * e["violation"]


class Objective:
    """The penalised objective of one problem: picklable, evaluated on the Dask workers."""

    def __init__(self, problem: Problem):
        self.problem = problem

    def __call__(self, x, runner=None):
        try:
            return objective_value(evaluate_design(runner, self.problem, x))
        except Exception:  # a design the FMU refuses or cannot integrate
            return 100.0


def evaluate(runner, case) -> dict:
    """The sweep machinery's evaluator of a DesignCase (kind "design"): a flat row."""
    e = evaluate_design(runner, case.problem, case.x)
    row = {k: v for k, v in e.items() if isinstance(v, int | float | bool)}
    row.update({f"x.{k}": float(v) for k, v in e["design"].items()})
    return row


@dataclass(frozen=True)
class DesignCase:
    problem: Problem
    x: tuple
    kind: str = "design"

    @property
    def id(self) -> str:
        import hashlib

        text = json.dumps([asdict(self.problem), list(self.x)], sort_keys=True, default=str)
        return "design-" + hashlib.sha256(text.encode()).hexdigest()[:16]


class DaskMap:
    """The ``workers`` of differential_evolution: each generation's population as Dask tasks."""

    def __init__(self, client, fmu_path, batch_size=6):
        self.client, self.fmu_path, self.batch_size = client, fmu_path, batch_size
        self.blob = execution.share_fmu(client, fmu_path)
        self.evaluations = 0
        self.generations = 0

    def __call__(self, func, xs):
        xs = [np.asarray(x, float) for x in xs]
        out = execution.parallel_map(
            self.client, _Call(func), xs, self.fmu_path, self.batch_size, blob=self.blob
        )
        self.evaluations += len(xs)
        self.generations += 1
        return out


class _Call:
    """scipy's wrapped objective takes x only: hand it this worker's runner through Objective."""

    def __init__(self, func):
        self.func = func

    def __call__(self, x, runner):
        global _RUNNER
        _RUNNER = runner
        return self.func(x)


_RUNNER = None


class _WorkerObjective(Objective):
    def __call__(self, x, runner=None):
        return super().__call__(x, runner or _RUNNER)


def default_x(problem: Problem):
    base = configurations.configuration_values(problem.config)
    defaults = {"orifice.diameter": 0.0055, "orifice.count_extension": 1, **base}
    x = []
    for name, (lo, hi) in problem.bounds:
        x.append(min(max(float(defaults[name]), lo), hi))
    return x


def optimise(client, fmu_path, problem: Problem, popsize=15, maxiter=60, seed=1, label=""):
    """differential_evolution on Dask; returns the optimum re-evaluated, and the cost."""
    from scipy.optimize import differential_evolution

    mapper = DaskMap(client, fmu_path)
    lo = [b[0] for _, b in problem.bounds]
    hi = [b[1] for _, b in problem.bounds]
    integrality = [name in INTEGERS for name in problem.names]
    t0 = time.perf_counter()
    state = {"gen": 0}

    def callback(intermediate_result):
        state["gen"] += 1
        rate = mapper.evaluations / (time.perf_counter() - t0)
        print(
            f"{label}: generation {state['gen']}/{maxiter}  best {intermediate_result.fun:.4f}  "
            f"{mapper.evaluations} designs  {rate:.1f} designs/s",
            file=sys.stderr,
            flush=True,
        )

    result = differential_evolution(
        _WorkerObjective(problem),
        bounds=list(zip(lo, hi, strict=True)),
        integrality=integrality,
        popsize=popsize,
        maxiter=maxiter,
        seed=seed,
        tol=1e-6,
        mutation=(0.5, 1.0),
        recombination=0.7,
        polish=False,
        init="sobol",
        x0=default_x(problem),
        updating="deferred",
        workers=mapper,
        callback=callback,
    )
    best = execution.parallel_map(
        client, _Recheck(problem), [list(result.x)], fmu_path, 1, blob=mapper.blob
    )[0]
    best.update(
        x=[float(v) for v in result.x],
        evaluations=mapper.evaluations,
        generations=state["gen"],
        seconds=time.perf_counter() - t0,
        message=str(result.message),
    )
    return best


class _Recheck:
    def __init__(self, problem):
        self.problem = problem

    def __call__(self, x, runner):
        return evaluate_design(runner, self.problem, x)


def problems(args) -> dict:
    overrides = {}
    for spec in args.bound or []:
        name, rng = spec.split("=", 1)
        a, b = (float(v) for v in rng.split(","))
        overrides[name] = (a, b)
    common = dict(
        weight=args.weight,
        sink_speed=args.sink_speed,
        lift=args.lift,
        heave_band=tuple(args.heave_band),
        static_stroke_band=tuple(args.static_stroke_band),
        reserve_margin=args.reserve_margin,
        bump_limit=args.bump_limit,
    )
    out = {}
    for cfg, bounds in (("single", BOUNDS_SINGLE), ("double", BOUNDS_DOUBLE)):
        b = {k: overrides.get(k, v) for k, v in bounds.items()}
        out[cfg] = Problem(config=cfg, bounds=tuple(b.items()), **common)
    return out


def parser():
    ap = paths.command_parser("optimise", __doc__)
    ap.add_argument("--quick", action="store_true", help="popsize 6, 12 generations")
    ap.add_argument("--popsize", type=int, default=15)
    ap.add_argument("--maxiter", type=int, default=60, help="generations")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--weight", type=float, default=3500.0, help="kg (upper mass)")
    ap.add_argument("--sink-speed", type=float, default=3.05, help="m/s, limit drop")
    ap.add_argument("--lift", type=float, default=2.0 / 3.0)
    ap.add_argument("--heave-band", type=float, nargs=2, default=[1.3, 1.7], metavar=("LO", "HI"))
    ap.add_argument(
        "--static-stroke-band", type=float, nargs=2, default=[0.03, 0.24], metavar=("LO", "HI")
    )
    ap.add_argument("--reserve-margin", type=float, default=0.010, help="m, 29.727 drop")
    ap.add_argument("--bump-limit", type=float, help="semi-prepared bump dN at most this")
    ap.add_argument("--bound", action="append", help="NAME=LO,HI (repeatable)")
    ap.add_argument("--pareto", type=int, default=0, help="epsilon-constraint points per stage")
    ap.add_argument("--out", default=os.path.join(paths.OUT, "optimise"))
    ap.add_argument("--scheduler", help="address of a running Dask scheduler")
    ap.add_argument("--workers", type=int, help="local cluster: worker processes")
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.quick:
        args.popsize, args.maxiter = 6, 12
    fmu_path = args.fmu
    if args.fmu == paths.DEFAULT_FMU and os.environ.get("OLEOSTRUT_FMU"):
        fmu_path = os.environ["OLEOSTRUT_FMU"]
    if not os.path.isfile(fmu_path):
        print(f"oleostrut optimise: {fmu_path} not found", file=sys.stderr)
        return 2
    probs = problems(args)
    os.makedirs(args.out, exist_ok=True)
    t0 = time.perf_counter()
    client, dashboard = execution.open_client(args.scheduler, args.workers)
    results: dict = {}
    try:
        print(f"Dask: {len(client.scheduler_info()['workers'])} workers")
        print(f"dashboard: {dashboard}" if dashboard else "dashboard: none (no Bokeh)")
        opts = dict(popsize=args.popsize, maxiter=args.maxiter, seed=args.seed)
        blob = execution.share_fmu(client, fmu_path)
        baseline = [
            execution.parallel_map(
                client, _Recheck(probs[c]), [default_x(probs[c])], fmu_path, 1, blob=blob
            )[0]
            for c in ("single", "double")
        ]
        results["default"] = {"single": baseline[0], "double": baseline[1]}
        for cfg in ("single", "double"):
            results[cfg] = optimise(client, fmu_path, probs[cfg], label=cfg, **opts)
        # The paper's question: the double stage with its bump response held at the single's.
        dn_single = results["single"]["bump_delta_n"]
        limit = dn_single if args.bump_limit is None else min(dn_single, args.bump_limit)
        probs["double-vs-single"] = replace(probs["double"], bump_limit=limit)
        results["double-vs-single"] = optimise(
            client, fmu_path, probs["double-vs-single"], label="double, dN <= single", **opts
        )
        results["pareto"] = {}
        if args.pareto:
            for cfg in ("single", "double"):
                d0 = results[cfg]["bump_delta_n"]
                front = []
                for k in range(1, args.pareto + 1):
                    eps = d0 * (1.0 - 0.6 * k / args.pareto)
                    prob = replace(probs[cfg], bump_limit=eps)
                    r = optimise(client, fmu_path, prob, label=f"{cfg} dN<={eps:.3f}", **opts)
                    r["epsilon"] = eps
                    front.append(r)
                results["pareto"][cfg] = front
    finally:
        execution.close_client(client)
    from .report import write_optimisation

    settings = {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(args).items()}
    written = write_optimisation(results, probs, settings, args.out)
    print(answer(results)["text"])
    print(f"wrote {', '.join(written)} in {time.perf_counter() - t0:.1f} s")
    return 0


def answer(results) -> dict:
    """The paper's question from the optimised designs: the best feasible double-stage design
    whose bump dN is no higher than the optimised single stage's (from the unconstrained and the
    bump-limited double-stage runs), against the optimised single stage."""
    s = results["single"]
    cands = [
        r
        for r in (results["double"], results["double-vs-single"])
        if r["feasible"] and r["bump_delta_n"] <= s["bump_delta_n"]
    ]
    d = min(cands, key=lambda r: r["n_725"]) if cands else results["double-vs-single"]
    both = bool(cands) and d["n_725"] < s["n_725"]
    text = (
        f"optimised single stage: n_725 {s['n_725']:.3f}, bump dN {s['bump_delta_n']:.3f}; "
        f"best double stage with dN no higher: n_725 {d['n_725']:.3f}, dN "
        f"{d['bump_delta_n']:.3f} ({'feasible' if d['feasible'] else 'infeasible'}). "
    )
    change = (d["n_725"] / s["n_725"] - 1) * 100
    if both:
        text += (
            "Yes: an optimised double-stage strut has both the lower landing load factor "
            f"({-change:.1f} % below the optimised single stage) and a bump dN "
            f"{(1 - d['bump_delta_n'] / s['bump_delta_n']) * 100:.1f} % lower, within the same "
            "constraints."
        )
        if -change < 3.0:
            text += " The margin in n_725 is small."
    else:
        text += (
            "No: within these bounds and constraints the double stage does not beat the "
            "optimised single stage on both; at a bump response no higher than the single's its "
            f"landing load factor is {change:+.1f} % of the single's."
        )
    front = results.get("pareto") or {}
    if front.get("single") and front.get("double"):
        text += " " + pareto_text(results)
    return {"both": both, "text": text, "double": d}


def pareto_text(results) -> str:
    """What the epsilon-constraint fronts add: the lowest bump dN each stage reaches with a
    feasible design, and the landing load factor it costs."""
    out = []
    for cfg in ("single", "double"):
        feas = [r for r in [results[cfg], *results["pareto"][cfg]] if r["feasible"]]
        low = min(feas, key=lambda r: r["bump_delta_n"])
        infeasible = [r["epsilon"] for r in results["pareto"][cfg] if not r["feasible"]]
        line = (
            f"On its front the {cfg} stage reaches bump dN {low['bump_delta_n']:.3f} at n_725 "
            f"{low['n_725']:.3f}"
        )
        if infeasible:
            worst = max(infeasible)
            r = next(x for x in results["pareto"][cfg] if x["epsilon"] == worst)
            binding = ", ".join(k for k, v in r["violations"].items() if v > 0)
            line += f"; no feasible design has dN <= {worst:.3f} (binding: {binding})"
        out.append(line + ".")
    return " ".join(out)


if __name__ == "__main__":
    sys.exit(main())
