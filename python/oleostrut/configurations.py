"""The strut configurations (docs/oleostrut.md §9) as FMU start values, and the parameter values of
a run. The one place that spells the charges: the studies, the tests, the landing command and the
SSP packages read them from here.

The FMU's defaults are the double-stage strut; the single-stage strut of the same size and static
stiffness is the same FMU with another charge (one gas volume at the static pressure's polytropic
equivalent, no secondary chamber).
"""

from __future__ import annotations

SINGLE_STAGE = {
    "gas.primary.volume": 1.6084954386379742e-3,
    "gas.primary.pressure": 1927750.997056718,
    "gas.secondary.volume": 0.0,
}
DOUBLE_STAGE = {
    "gas.primary.volume": 8.545132017764238e-4,
    "gas.primary.pressure": 3865646.1642102827,
    "gas.secondary.volume": 7.539822368615503e-4,
    "gas.secondary.pressure": 8295403.319028711,
}
CONFIGS = {"single": SINGLE_STAGE, "double": DOUBLE_STAGE}
CONFIG_LABELS = {"single": "single-stage", "double": "double-stage"}

# Enumeration values of `initial.condition` and `coupling` (docs/oleostrut.md §12).
TOUCHDOWN, STATIC = 1, 2
STANDALONE, ATTACHMENT = 1, 2

# Relative tolerance of the FMU's integrator (the default experiment's).
TOLERANCE = 1e-6


def parameters(model_description, start_values: dict | None = None) -> dict[str, float]:
    """Numeric parameter values of a run: the model description's start values, overridden by
    ``start_values`` (as passed to the FMU). Boolean and non-numeric parameters are left out."""
    values = {}
    for v in model_description.modelVariables:
        if v.causality == "parameter" and v.start is not None and v.type != "Boolean":
            try:
                values[v.name] = float(v.start)
            except ValueError:
                pass
    values.update({k: float(x) for k, x in (start_values or {}).items()})
    return values


def configuration_values(name: str, overrides: dict | None = None) -> dict:
    """Start values of a configuration with the user's overrides applied."""
    values = dict(CONFIGS[name])
    values.update(overrides or {})
    return values


def add_set_option(parser, *, dest: str, type, metavar: str, help: str) -> None:
    """Declares the repeatable ``--set`` start-value option of a command on ``parser``; ``type``
    parses one value (the commands take different syntaxes, given by ``metavar``)."""
    parser.add_argument(
        "--set", dest=dest, type=type, action="append", default=[], metavar=metavar, help=help
    )
