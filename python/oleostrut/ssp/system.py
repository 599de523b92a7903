"""The coupled helicopter landing-gear system and its scenarios, as plain data.

One Airframe (heave, pitch, roll; three attachment points) and three OleoStrut instances in
attachment mode: the nose gear with its own parameters and two main gears. Everything the SSP
builder (`oleostrut.ssp.build`) writes into SystemStructure.ssd comes from here.

Sign conventions (Airframe documentation, section 2): x forward, y to starboard, z up; pitch
nose-up positive, roll right-wing-down positive; z_i = z + x_i theta - y_i phi.
"""

import math
from dataclasses import dataclass, field

from ..configurations import ATTACHMENT, DOUBLE_STAGE, STATIC
from ..roads import SEMI_PREPARED, BumpRoad

G = 9.80665
P_ATM = 101325.0

# The default double-stage main gear of docs/oleostrut.md §9 carries 3500 kg; the airframe of 8.7 t
# puts 1700 kg on the nose gear at x = 3.5 m and 3500 kg on each main gear at x = -0.85 m.
MAIN_SHARE = 3500.0
NOSE_SHARE = 1700.0
P10, P20 = DOUBLE_STAGE["gas.primary.pressure"], DOUBLE_STAGE["gas.secondary.pressure"]

#: gear name -> Airframe attachment index
GEARS = {"nose": 1, "left": 2, "right": 3}


def _scaled(pressure, ratio):
    """Pre-charge whose gauge pressure is scaled with the static load."""
    return P_ATM + ratio * (pressure - P_ATM)


NOSE_STRUT = {
    # Smaller upper-mass share and a charge scaled with it: the same static stroke fraction
    # and break-over at 1.2 x the (smaller) static load; a lighter wheel and a softer tyre.
    "upper.mass": NOSE_SHARE,
    "lower.mass": 40.0,
    "tire.stiffness": 8.0e5,
    "tire.damping": 700.0,
    "gas.primary.pressure": _scaled(P10, NOSE_SHARE / MAIN_SHARE),
    "gas.secondary.pressure": _scaled(P20, NOSE_SHARE / MAIN_SHARE),
}
MAIN_STRUT = {"upper.mass": MAIN_SHARE}

#: Parameters shared by every strut instance (attachment mode; docs/oleostrut.md §6.2, §12).
STRUT_COMMON = {"coupling": ATTACHMENT, "initial.condition": STATIC}  # static: hanging in the air


@dataclass
class Scenario:
    """One run of the coupled system."""

    name: str
    description: str
    stop_time: float
    airframe: dict = field(default_factory=dict)
    struts: dict = field(default_factory=dict)  # gear -> extra parameters
    #: (gear, road): a 1 - cos bump (docs/oleostrut.md §8.3) under that gear, driven by the master
    bump: tuple[str, BumpRoad] | None = None


def landing(name, description, pitch=0.0, roll=0.0):
    return Scenario(
        name=name,
        description=description,
        stop_time=1.5,
        airframe={
            "lift_fraction": 2.0 / 3.0,
            "initial.sink_speed": 3.05,
            "initial.clearance": 1e-3,
            "initial.pitch.angle": pitch,
            "initial.roll.angle": roll,
        },
    )


DEG = math.pi / 180.0

SCENARIOS = {
    s.name: s
    for s in [
        landing("landing-level", "Level touchdown at 3.05 m/s, rotor lift 2/3 of the weight"),
        landing(
            "landing-pitched",
            "Nose-up touchdown (5 deg): main gears first, then the nose gear",
            pitch=5.0 * DEG,
        ),
        landing(
            "landing-rolled",
            "Rolled touchdown (4 deg right wing down): right main gear first",
            roll=4.0 * DEG,
        ),
        Scenario(
            name="taxi-bump",
            description="Taxi at 3 m/s over a MIL-A-8863C semi-prepared bump (53.2 mm) under the "
            "right main gear, from static equilibrium without lift",
            stop_time=3.0,
            airframe={"lift_fraction": 0.0, "initial.sink_speed": 0.0},  # attitude: static_trim()
            bump=("right", SEMI_PREPARED),
        ),
    ]
}


def strut_parameters(gear, scenario=None):
    """All parameters of one strut instance in a scenario."""
    p = dict(STRUT_COMMON)
    p.update(NOSE_STRUT if gear == "nose" else MAIN_STRUT)
    if scenario is not None:
        p.update(scenario.struts.get(gear, {}))
    return p
