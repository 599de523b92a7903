"""The gas charge against temperature (docs/oleostrut.md §17).

A strut is serviced (charged) at a servicing temperature T_s to the pre-charge pressures p_10 and
p_20 at full extension. The charge is then sealed: each chamber holds a fixed mass of nitrogen in
a fixed volume at full extension (V_10, V_20), so between servicing and the operating temperature
T the ideal-gas law at constant volume gives p_i0(T) = p_i0(T_s) T / T_s, with absolute pressures
and absolute temperatures. The polytropic compression of §4 then starts from that pre-charge. The
oil's viscosity is left at its default: at the default orifices the flow is turbulent (§5.1) and
the damping does not depend on it.
"""

from __future__ import annotations

KELVIN = 273.15
#: Temperatures are in degrees Celsius in case files and tables.
PRESSURES = ("gas.primary.pressure", "gas.secondary.pressure")


def ratio(temperature_c: float, servicing_c: float) -> float:
    """T / T_s in kelvin."""
    t, ts = temperature_c + KELVIN, servicing_c + KELVIN
    if t <= 0 or ts <= 0:
        raise ValueError(f"temperatures below absolute zero: {temperature_c}, {servicing_c} degC")
    return t / ts


def charge_at(charge: dict, temperature_c: float, servicing_c: float) -> dict:
    """The pre-charge pressures (absolute, Pa) at ``temperature_c`` of a strut charged to
    ``charge`` (FMU names -> values, at least both pressures) at ``servicing_c``. Other entries
    are returned unchanged."""
    r = ratio(temperature_c, servicing_c)
    return {k: (v * r if k in PRESSURES else v) for k, v in charge.items()}
