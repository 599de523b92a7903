"""The built FMU reproduces the committed reference results (tests/reference, written by
``oleostrut reference --write``): the default experiment (the §8.2 landing, docs/oleostrut.md §8.2)
and the semi-prepared bump (§8.3), ten key outputs at 1 ms.

The bound, reference.BOUND = 2e-4 of each variable's peak, rests on the FMU's own error at the
reference settings (communication step h = 1 ms, relative tolerance 1e-6), measured with
``oleostrut reference --measure`` against the same runs at h = 0.1 ms and at tolerance 1e-10
(and both): the largest deviation is 6.0e-5 of the peak for the landing (strut.stroke_rate; the
strut force 2.8e-5, the stroke 6.4e-6) and 1.05e-5 for the bump (tire.force). Tolerance 1e-10 and
1e-8 give the same numbers, so they measure the error of the 1e-6 run, not of the comparison.
Any correct build of the model at the default settings (another compiler, platform or a
refactored integrator) lies within its integration error of the exact trajectory, so two of
them differ by at most about twice that, 1.2e-4; 2e-4 leaves a margin of 1.7 on that, and a
change of the model or the integrator that moves a peak by more than 0.02 % fails.
"""

from __future__ import annotations

import io
import os

import pytest

from oleostrut import reference
from oleostrut.paths import REFERENCE_DIR


@pytest.mark.parametrize("ref", reference.REFERENCES, ids=[r.name for r in reference.REFERENCES])
def test_fmu_reproduces_the_reference(model, ref):
    expected = reference.read(os.path.join(REFERENCE_DIR, ref.name))
    assert expected.dtype.names == ("time",) + tuple(reference.VARIABLES)
    run = reference.simulate(model, ref)
    dev = reference.deviation(run, expected)
    worst = max(dev, key=dev.get)
    assert dev[worst] <= reference.BOUND, f"{worst}: {dev[worst]:.2e} of its peak; all: {dev}"


def test_reference_covers_the_default_experiment(model):
    """The landing reference is the model description's default experiment, at 1 ms."""
    exp = model.default_experiment
    ref = reference.read(os.path.join(REFERENCE_DIR, "OleoStrut_ref.csv"))
    assert ref["time"][0] == exp["start"] and ref["time"][-1] == pytest.approx(exp["stop"])
    assert ref.size == round((exp["stop"] - exp["start"]) / exp["step"]) + 1
    assert exp["tolerance"] == 1e-6 and exp["step"] == 1e-3


@pytest.mark.no_memcheck
def test_the_bound_is_a_small_factor_above_the_measured_error(model):
    """The justification above, re-measured on this build: the error of the reference settings
    (against h = 0.1 ms and tolerance 1e-10) stays below the bound by a factor of 2 at least, so
    the bound is neither looser than it claims nor tighter than the FMU can hold."""
    measured = reference.measure(model, stream=io.StringIO())
    worst = max(max(v.values()) for v in measured.values())
    assert worst < reference.BOUND / 2, measured
    assert worst > reference.BOUND / 20, measured  # a bound far above the error would be loose
