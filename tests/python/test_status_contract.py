"""The status contract of docs/oleostrut.md §16.3 as FMPy sees it: the default experiment run by
simulate_fmu, with a logger and debug logging on, logs no message above fmi2OK and every
fmi2DoStep returns fmi2OK, while the physical events (touchdown, top-out, break-over) are logged
under logEvents with fmi2OK."""

from __future__ import annotations

import zipfile

import fmpy

STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


def test_default_experiment_logs_nothing_above_ok(unzipdir):
    messages = []
    calls = []

    def logger(component, instance, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    result = fmpy.simulate_fmu(
        unzipdir,
        output_interval=1e-3,
        debug_logging=True,
        logger=logger,
        fmi_call_logger=calls.append,
    )
    assert result["time"][-1] == 1.5, result["time"][-1]
    above = [(STATUS[s], c, m) for s, c, m in messages if s != 0]
    assert above == [], above
    steps = [c for c in calls if c.startswith("fmi2DoStep(")]
    assert len(steps) == 1500, len(steps)
    not_ok = [c for c in steps if not c.endswith("-> OK")]
    assert not_ok == [], not_ok[:5]
    events = [m for s, c, m in messages if c == "logEvents" and s == 0]
    for what in ("tyre touchdown", "break-over", "strut reaches the top-out stop"):
        assert any(what in m for m in events), (what, events[:20])


def test_fmu_documentation_states_the_contract(fmu_path):
    """The FMU's documentation (rendered from docs/oleostrut.md) carries §16.3 with its limits of
    validity and the stop-time rule of §16.2."""
    with zipfile.ZipFile(fmu_path) as z:
        html = z.read("documentation/index.html").decode()
    for text in (
        "Statuses returned, and when",
        "Limits of validity",
        "gas volume close to zero",
        "passes a defined stopTime",
        "fmi2DoStep only",
    ):
        assert text in html, text
