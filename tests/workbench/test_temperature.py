"""The gas charge against temperature (docs/oleostrut.md §17) against its closed form: the
isochoric ideal-gas law for the pre-charge, and the static stroke the FMU computes from it."""

from __future__ import annotations

import math

import pytest

from oleostrut import configurations
from oleostrut.workbench import temperature

pytestmark = pytest.mark.no_memcheck


def test_isochoric_law():
    ch = {"gas.primary.pressure": 3.0e6, "gas.secondary.pressure": 8.0e6, "x": 1.0}
    hot = temperature.charge_at(ch, 55.0, 15.0)
    assert hot["gas.primary.pressure"] == pytest.approx(3.0e6 * 328.15 / 288.15, rel=1e-15)
    assert hot["gas.secondary.pressure"] == pytest.approx(8.0e6 * 328.15 / 288.15, rel=1e-15)
    assert hot["x"] == 1.0
    assert temperature.charge_at(ch, 15.0, 15.0) == ch
    # Charged cold and warmed back to the servicing temperature: the same charge.
    cold = temperature.charge_at(ch, -40.0, 15.0)
    assert temperature.charge_at(cold, 15.0, -40.0)["gas.primary.pressure"] == pytest.approx(3e6)
    with pytest.raises(ValueError):
        temperature.ratio(-300.0, 15.0)


@pytest.mark.parametrize("temp", [-40.0, 15.0, 55.0])
@pytest.mark.parametrize("config", ["single", "double"])
def test_static_stroke_follows_the_law(runner, params, config, temp):
    """The FMU's static stroke at the charge of temperature T, against the closed form of §4
    with p_i0(T) = p_i0(T_s) T / T_s written out here."""
    charge = dict(configurations.CONFIGS[config])
    at_t = temperature.charge_at(charge, temp, 15.0)
    calc = runner.start(at_t)
    r = (temp + 273.15) / 288.15
    n, aa = params["gas.polytropic_exponent"], params["strut.area_pneumatic"]
    p_s = params["ambient_pressure"] + params["upper.mass"] * params["gravity"] / aa
    v10, p10 = charge["gas.primary.volume"], charge["gas.primary.pressure"] * r
    v20 = charge["gas.secondary.volume"]
    p20 = charge.get("gas.secondary.pressure", params["gas.secondary.pressure"]) * r
    if v20 > 0 and p_s > p20:
        v_s = (v10 * p10 ** (1 / n) + v20 * p20 ** (1 / n)) / p_s ** (1 / n)
        s_s = (v10 + v20 - v_s) / aa
    else:
        s_s = (v10 - v10 * (p10 / p_s) ** (1 / n)) / aa
    assert calc["strut.static_stroke"] == pytest.approx(s_s, rel=1e-10, abs=1e-12)
    assert math.isfinite(calc["strut.static_stiffness"])
