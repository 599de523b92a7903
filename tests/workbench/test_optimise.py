"""The optimiser's result satisfies every constraint when re-run on its own: a short
differential_evolution on a local Dask cluster, then the optimum's figures recomputed here from
independent runs (simulate_fmu for the drops, the studies' driver for the 3 s bump, the closed
forms of docs/oleostrut.md §8.1 for the static stroke and heave frequency)."""

from __future__ import annotations

import math

import fmpy
import pytest

from oleostrut import fmu, metrics, roads
from oleostrut.studies.scenarios import Case
from oleostrut.workbench import drops, execution, optimise


@pytest.fixture(scope="module")
def client():
    c, _ = execution.open_client(workers=2)
    yield c
    execution.close_client(c)


def test_optimum_satisfies_constraints(client, fmu_path, unzipdir, params, model):
    problem = optimise.Problem(
        config="double", bounds=tuple(optimise.BOUNDS_DOUBLE.items()), bump_limit=0.45
    )
    best = optimise.optimise(client, fmu_path, problem, popsize=3, maxiter=3, seed=3)
    assert best["feasible"], best["violations"]
    values = best["design"]
    p = {**params, **values, "upper.mass": problem.weight, "lift_fraction": 0.0}
    cf = metrics.closed_forms(p)
    assert problem.heave_band[0] <= cf["heave_frequency"] <= problem.heave_band[1]
    lo, hi = problem.static_stroke_band
    assert lo <= cf["static_stroke"] <= hi
    assert best["static_stroke"] == pytest.approx(cf["static_stroke"], rel=1e-9)

    g, h = params["gravity"], problem.sink_speed**2 / (2 * 9.80665)

    def drop(speed, lift, weight=problem.weight):
        sv = drops.landing_values(values, weight, speed, lift)
        res = fmpy.simulate_fmu(
            unzipdir, stop_time=1.5, output_interval=1e-3, start_values=sv,
            output=list(drops.REALS) + list(drops.BOOLS), relative_tolerance=1e-6,
        )  # fmt: skip
        return metrics.landing_metrics(res, {**params, **{k: float(x) for k, x in sv.items()}})

    lim = drop(math.sqrt(2 * g * h), problem.lift)
    assert lim["stroke_peak"] < params["strut.stroke_max"]
    res = drop(math.sqrt(2 * g * 1.5 * h), min(1.5 * problem.lift, 1.0))
    margin = params["strut.stroke_max"] - res["stroke_peak"]
    assert margin >= problem.reserve_margin
    assert best["reserve_stroke_margin"] == pytest.approx(margin, rel=1e-9)
    bump = Case(
        "bump", "custom", "semi", {**values, "initial.condition": 2, "lift_fraction": 0.0},
        roads.SEMI_PREPARED, 3.0, 1e-3, ("strut.force", "tire.in_contact", "strut.stroke",
        "energy.balance_error", "gas.secondary_active", "tire.force"),
    )  # fmt: skip
    dn = metrics.bump_metrics(fmu.simulate(model, bump).data, p, 0.2)["delta_n_max"]
    assert dn <= problem.bump_limit
    assert best["bump_delta_n"] == pytest.approx(dn, rel=1e-9)
