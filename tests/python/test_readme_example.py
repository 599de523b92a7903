"""The FMPy usage example of README.md runs as written (on the built FMU), and its default landing
is the committed reference result."""

from __future__ import annotations

import os
import re

import numpy as np

from oleostrut import configurations, reference
from oleostrut.paths import REFERENCE_DIR, ROOT


def test_readme_fmpy_example_runs(fmu_path):
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    assert blocks, "README.md has no python example"
    code = blocks[0].replace('"target/fmu/OleoStrut.fmu"', repr(fmu_path))
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    # simulate_fmu's default experiment is the reference run (the driver differs, not the numbers).
    ref = reference.read(os.path.join(REFERENCE_DIR, "OleoStrut_ref.csv"))
    landing = scope["landing"]
    assert np.allclose(landing["time"], ref["time"], rtol=0, atol=1e-9)
    dev = reference.deviation(landing, ref)
    assert max(dev.values()) <= reference.BOUND, dev
    # The README spells the single-stage charge out: it must be configurations.SINGLE_STAGE.
    for name, value in configurations.SINGLE_STAGE.items():
        found = re.search(rf'"{re.escape(name)}": ([-+0-9.eE]+)', code)
        assert found and float(found.group(1)) == value, name
    assert not scope["single"]["gas.secondary_active"].any()
    assert scope["bump"]["tire.force"].max() > scope["bump"]["tire.force"][0]
