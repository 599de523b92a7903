"""Study settings (docs/oleostrut.md §8) of the paper's studies: the grids of the three studies in a
full and a reduced (``--quick``) version. The two struts are oleostrut.configurations."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .. import roads

STUDIES = ("landing", "bump", "sine", "checks")


@dataclass(frozen=True)
class LandingSettings:
    """docs/oleostrut.md §8.2: drop at v_0 (the FMU's initial.sink_speed, 3.05 m/s) for each lift
    fraction."""

    lift_fractions: tuple = (2.0 / 3.0, 1.0)
    stop_time: float = 1.5
    step: float = 1e-3  # communication step = output spacing (the §8.2 time series are at 1 ms)


@dataclass(frozen=True)
class BumpSettings:
    """docs/oleostrut.md §8.3: MIL-A-8863C 1 - cos bumps at V from static equilibrium, no lift."""

    heights: dict = field(default_factory=lambda: dict(roads.BUMP_HEIGHTS))
    length: float = 0.6096
    speed: float = 3.0
    t0: float = 0.2
    stop_time: float = 3.0
    step: float = 1e-3


# The frequencies of docs/oleostrut.md §8.4 and a denser grid around the heave resonance (about
# 1.45 Hz) and up to the wheel-hop mode (about 26 Hz); every run is cheap, so the dense grid is the
# default.
SINE_REQUIRED = (0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0)
SINE_DENSE = (
    0.5,
    0.6,
    0.7,
    0.8,
    0.9,
    1.0,
    1.1,
    1.2,
    1.3,
    1.4,
    1.5,
    1.6,
    1.7,
    1.8,
    1.9,
    2.0,
    2.2,
    2.4,
    2.6,
    2.8,
    3.0,
    3.5,
    4.0,
    4.5,
    5.0,
    6.0,
    7.0,
    8.0,
    10.0,
    12.0,
    15.0,
    17.5,
    20.0,
)
SINE_QUICK = (0.5, 1.0, 1.3, 1.6, 2.0, 5.0)


@dataclass(frozen=True)
class SineSettings:
    """docs/oleostrut.md §8.4: stepped sine from static equilibrium, lambda = 0."""

    amplitudes: tuple = (0.02, 0.05)
    frequencies: tuple = SINE_DENSE
    ramp_periods: float = 5.0  # T_r = 5 / f
    window_periods: int = 5  # evaluation window and settling-check window, in periods
    steps_per_period: int = 400  # communication step = period / 400 (<= 1/200 of the period)

    @staticmethod
    def settling_periods(f: float) -> int:
        """N_s = max(25, ceil(15 f / Hz)); the tiny offset keeps 15 * 0.2 = 3.0000000000000004 at
        3."""
        return max(25, math.ceil(15.0 * f - 1e-9))


@dataclass(frozen=True)
class Grid:
    landing: LandingSettings = LandingSettings()
    bump: BumpSettings = BumpSettings()
    sine: SineSettings = SineSettings()


FULL = Grid()
# The reduced grid of --quick (CI): every landing and bump case (they are cheap), the sine at
# both amplitudes on six frequencies that bracket the resonance of both struts.
QUICK = Grid(sine=SineSettings(frequencies=SINE_QUICK))
