"""The cases of the three studies (docs/oleostrut.md §8.2-8.4). A *case* is one FMU run: start
values, a road (oleostrut.roads), stop time and communication step."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..configurations import STATIC, TOUCHDOWN, configuration_values
from ..roads import BumpRoad, Road, SteppedSine
from . import config

# Outputs recorded for each kind of case (the sine needs few; it runs longest).
LANDING_OUTPUTS = (
    "strut.stroke",
    "strut.stroke_rate",
    "strut.force",
    "strut.gas_force",
    "strut.hydraulic_force",
    "strut.friction_force",
    "strut.stop_force",
    "gas.pressure",
    "tire.force",
    "tire.deflection",
    "upper.position",
    "upper.velocity",
    "upper.acceleration",
    "lower.position",
    "lower.velocity",
    "load_factor",
    "energy.hydraulic",
    "energy.friction",
    "energy.balance_error",
    "gas.secondary_active",
    "tire.in_contact",
)
BUMP_OUTPUTS = LANDING_OUTPUTS + ("energy.road_work",)
SINE_OUTPUTS = (
    "upper.position",
    "lower.position",
    "strut.stroke",
    "strut.force",
    "tire.force",
    "gas.secondary_active",
    "tire.in_contact",
)


@dataclass
class Case:
    """One FMU run."""

    study: str  # landing | bump | sine | (anything else for tests)
    config: str  # single | double | custom
    # unique within the study and configuration, e.g. "lambda=0.667", "paved", "Z=0.02,f=1.5"
    key: str
    start_values: dict
    road: Road
    stop_time: float
    step: float
    outputs: tuple
    meta: dict = field(default_factory=dict)
    keep: str = "all"  # which samples to return: "all" or "sine-windows"
    # Parameter changes after initialization (tunable parameters only): (time, name, value),
    # applied before the step that starts at `time`.
    actions: tuple = ()

    @property
    def name(self) -> str:
        return f"{self.study} {self.config} {self.key}"

    @property
    def cost(self) -> float:
        """Estimated run time in communication steps (for the process pool's load balance)."""
        return self.stop_time / self.step

    def grid(self) -> np.ndarray:
        """Communication points: k * step, plus the road's breakpoints, without near-duplicates."""
        n = int(round(self.stop_time / self.step))
        t = np.arange(n + 1) * self.step
        if abs(t[-1] - self.stop_time) > 1e-12 * max(1.0, self.stop_time):
            t = np.append(t[t < self.stop_time], self.stop_time)
        bps = list(self.road.breakpoints(self.stop_time))
        bps += [a[0] for a in self.actions if 0.0 < a[0] < self.stop_time]
        bps = np.asarray(bps, dtype=float)
        if bps.size:
            # A grid point within 1e-6 of a step of a breakpoint gives way to the (exact)
            # breakpoint.
            near = np.min(np.abs(t[:, None] - bps[None, :]), axis=1) <= 1e-6 * self.step
            near[0] = near[-1] = False
            t = np.unique(np.concatenate([t[~near], bps]))
        return t


def landing_cases(configs, overrides=None, settings=config.FULL.landing):
    cases = []
    for cfg in configs:
        for lam in settings.lift_fractions:
            sv = configuration_values(cfg, overrides.get(cfg) if overrides else None)
            sv.update({"initial.condition": TOUCHDOWN, "lift_fraction": lam})
            cases.append(
                Case(
                    "landing",
                    cfg,
                    f"lambda={lam:.3f}",
                    sv,
                    Road(),
                    settings.stop_time,
                    settings.step,
                    LANDING_OUTPUTS,
                    meta={"lift_fraction": lam},
                )
            )
    return cases


def bump_cases(configs, overrides=None, settings=config.FULL.bump):
    cases = []
    for cfg in configs:
        for surface, h in settings.heights.items():
            sv = configuration_values(cfg, overrides.get(cfg) if overrides else None)
            sv.update({"initial.condition": STATIC, "lift_fraction": 0.0})
            road = BumpRoad(h, settings.length, settings.speed, settings.t0)
            cases.append(
                Case(
                    "bump",
                    cfg,
                    surface,
                    sv,
                    road,
                    settings.stop_time,
                    settings.step,
                    BUMP_OUTPUTS,
                    meta={"surface": surface, "height": h},
                )
            )
    return cases


def sine_case(cfg, amplitude, frequency, start_values, settings=config.FULL.sine):
    n_s = settings.settling_periods(frequency)
    periods = n_s + settings.window_periods
    sv = dict(start_values)
    sv.update({"initial.condition": STATIC, "lift_fraction": 0.0})
    road = SteppedSine(amplitude, frequency, settings.ramp_periods)
    step = 1.0 / (frequency * settings.steps_per_period)
    return Case(
        "sine",
        cfg,
        f"Z={amplitude:g},f={frequency:g}",
        sv,
        road,
        periods / frequency,
        step,
        SINE_OUTPUTS,
        keep="sine-windows",
        meta={
            "amplitude": amplitude,
            "frequency": frequency,
            "settling_periods": n_s,
            "window_periods": settings.window_periods,
        },
    )


def sine_cases(configs, overrides=None, settings=config.FULL.sine):
    cases = []
    for cfg in configs:
        sv = configuration_values(cfg, overrides.get(cfg) if overrides else None)
        for z in settings.amplitudes:
            for f in settings.frequencies:
                cases.append(sine_case(cfg, z, f, sv, settings))
    return cases


# The checks against closed forms (docs/oleostrut.md §8.1): a static run, and a small free heave
# oscillation about the static point. For the oscillation the seal friction is switched off: 300 N
# of Coulomb friction would hold the strut (the 1 % lift step moves it with only 343 N) and leave
# the upper mass bouncing on the tyre alone. The mass starts at the static equilibrium under 1 %
# rotor lift and the lift is removed at t = 0, so it oscillates about the lift-free static point
# whose stiffness K_s the closed form gives, with an amplitude of 1.2 mm (about 1 % of the gas
# column: the gas spring's nonlinearity shifts the frequency by far less than 0.1 %). The orifice
# damping at such small stroke rates, and the tyre damper, give a damping ratio of about 1e-3.
OSCILLATION_LIFT = 0.01


def check_cases(configs, overrides=None):
    cases = []
    for cfg in configs:
        sv = configuration_values(cfg, overrides.get(cfg) if overrides else None)
        static = dict(sv, **{"initial.condition": STATIC, "lift_fraction": 0.0})
        cases.append(
            Case(
                "checks",
                cfg,
                "static",
                static,
                Road(),
                0.5,
                1e-3,
                (
                    "strut.stroke",
                    "strut.gas_force",
                    "gas.pressure",
                    "upper.position",
                    "lower.position",
                    "tire.force",
                    "strut.force",
                    "upper.velocity",
                ),
                meta={"kind": "static"},
            )
        )
        osc = dict(
            sv,
            **{
                "initial.condition": STATIC,
                "lift_fraction": OSCILLATION_LIFT,
                "friction.force": 0.0,
            },
        )
        cases.append(
            Case(
                "checks",
                cfg,
                "free-oscillation",
                osc,
                Road(),
                6.0,
                1e-3,
                ("strut.stroke", "strut.gas_force", "upper.position", "lower.position"),
                meta={"kind": "oscillation", "lift_step": OSCILLATION_LIFT},
                actions=((0.0, "lift_fraction", 0.0),),
            )
        )
    return cases


def all_cases(studies, configs, overrides=None, grid=config.FULL):
    """The cases of the chosen studies."""
    cases = []
    if "checks" in studies:
        cases += check_cases(configs, overrides)
    if "landing" in studies:
        cases += landing_cases(configs, overrides, grid.landing)
    if "bump" in studies:
        cases += bump_cases(configs, overrides, grid.bump)
    if "sine" in studies:
        cases += sine_cases(configs, overrides, grid.sine)
    return cases
