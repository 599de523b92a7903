"""The case matrix of ``oleostrut certify``: a TOML file (stdlib tomllib) read into cases.

    title = "default double-stage main gear"
    [design]
    config = "double"                # "single" or "double" (docs/oleostrut.md §9)
    servicing_temperature = 15.0     # degC: the charge pressures hold at this temperature
    set = { "orifice.diameter" = 0.0055 }   # other FMU start values (optional)
    [matrix]                         # every combination is one case
    weight = [3000.0, 3500.0]        # kg: the upper mass (the gear's share of the weight)
    drop_height = [0.2032, 0.4743]   # m, limit drop (29.725(a): at least 8 in = 0.2032 m);
    # or sink_speed = [2.0, 3.05]    # m/s, instead of drop_height (h = v^2 / 2g)
    lift = [0.6667]                  # rotor lift / weight (29.473(a): at most 2/3)
    temperature = [-40.0, 15.0, 50.0]  # degC, operating gas temperature
    [reserve]                        # 29.727
    height_factor = 1.5
    lift_factor = 1.5
    [criteria]
    limit_load_factor = 3.5          # n_725 must not exceed it
    limit_stroke_margin = 0.0        # m, no bottoming in the limit drop
    reserve_stroke_margin = 0.0      # m, no bottoming in the reserve-energy drop
    [airframe]                       # optional: 3-gear landings (oleostrut.workbench.airframe)
    scenario = ["landing-level", "landing-pitched", "landing-rolled"]
    sink_speed = [3.05]
    lift = [0.6667]
    temperature = [15.0]

The files of the package are in ``python/oleostrut/workbench/matrices`` (``default.toml``,
``quick.toml``).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import tomllib
from dataclasses import asdict, dataclass, field

from .. import configurations

MATRICES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "matrices")
G = 9.80665
MIN_DROP_HEIGHT = 0.2032  # 8 in, 29.725(a)
MAX_LIFT = 2.0 / 3.0  # 29.473(a)


@dataclass(frozen=True)
class Criteria:
    limit_load_factor: float = 3.5
    limit_stroke_margin: float = 0.0
    reserve_stroke_margin: float = 0.0


@dataclass(frozen=True)
class DropCase:
    """One point of the matrix: a limit drop (29.725) and its reserve-energy drop (29.727)."""

    config: str
    weight: float
    drop_height: float
    lift: float
    temperature: float
    servicing_temperature: float = 15.0
    design: tuple = ()  # (name, value) pairs: the charge at the servicing temperature
    reserve_height_factor: float = 1.5
    reserve_lift_factor: float = 1.5
    criteria: Criteria = field(default_factory=Criteria)
    kind: str = "drop"

    @property
    def id(self) -> str:
        """Stable across runs and processes: the hash of everything that defines the case."""
        text = json.dumps(asdict(self), sort_keys=True, default=str)
        return self.kind + "-" + hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def sink_speed(self) -> float:
        return math.sqrt(2 * G * self.drop_height)

    def charge(self) -> dict:
        return dict(self.design)


@dataclass
class Matrix:
    title: str
    cases: list
    criteria: Criteria
    source: str
    warnings: list
    airframe: list = field(default_factory=list)

    @property
    def all_cases(self) -> list:
        return self.cases + self.airframe


def _list(table, key, default=None):
    v = table.get(key, default)
    if v is None:
        return None
    return [float(x) for x in (v if isinstance(v, list) else [v])]


def load(path: str) -> Matrix:
    """Read a case-matrix file; ValueError with the reason for a bad one."""
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    design = doc.get("design", {})
    config = design.get("config", "double")
    if config not in configurations.CONFIGS:
        raise ValueError(f"{path}: design.config must be single or double, not {config!r}")
    charge = configurations.configuration_values(config, design.get("set", {}))
    servicing = float(design.get("servicing_temperature", 15.0))
    m = doc.get("matrix", {})
    heights = _list(m, "drop_height")
    speeds = _list(m, "sink_speed")
    if (heights is None) == (speeds is None):
        raise ValueError(f"{path}: give matrix.drop_height or matrix.sink_speed (one of them)")
    if heights is None:
        heights = [v * v / (2 * G) for v in speeds]
    weights = _list(m, "weight", [3500.0])
    lifts = _list(m, "lift", [MAX_LIFT])
    temps = _list(m, "temperature", [servicing])
    warnings = []
    if min(heights) < MIN_DROP_HEIGHT - 1e-9:
        warnings.append("a drop height is below the 8 in (0.2032 m) minimum of 29.725(a)")
    if max(lifts) > MAX_LIFT + 1e-4:
        warnings.append("a lift is above the 2/3 of 29.473(a)")
    r = doc.get("reserve", {})
    crit = Criteria(**{k: float(v) for k, v in doc.get("criteria", {}).items()})
    cases = [
        DropCase(
            config=config,
            weight=w,
            drop_height=h,
            lift=lam,
            temperature=t,
            servicing_temperature=servicing,
            design=tuple(sorted(charge.items())),
            reserve_height_factor=float(r.get("height_factor", 1.5)),
            reserve_lift_factor=float(r.get("lift_factor", 1.5)),
            criteria=crit,
        )
        for w, h, lam, t in itertools.product(weights, heights, lifts, temps)
    ]
    af = doc.get("airframe")
    airframe_cases = []
    if af:
        from .airframe import AirframeCase

        airframe_cases = [
            AirframeCase(scenario=sc, sink_speed=v, lift=lam, temperature=t,
                         servicing_temperature=servicing)
            for sc, v, lam, t in itertools.product(
                af.get("scenario", ["landing-level"]),
                _list(af, "sink_speed", [3.05]),
                _list(af, "lift", [MAX_LIFT]),
                _list(af, "temperature", [servicing]),
            )
        ]  # fmt: skip
    return Matrix(
        airframe=airframe_cases,
        title=doc.get("title", os.path.basename(path)),
        cases=cases,
        criteria=crit,
        source=os.path.abspath(path),
        warnings=warnings,
    )


def builtin(name: str) -> str:
    """Path of a matrix file of the package (``default`` or ``quick``)."""
    return os.path.join(MATRICES, f"{name}.toml")
