"""The FMPy usage example of README.md runs as written (on the built FMU)."""

from __future__ import annotations

import os
import re

from conftest import ROOT


def test_readme_fmpy_example_runs(fmu_path):
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    assert blocks, "README.md has no python example"
    code = blocks[0].replace('"target/fmu/OleoStrut.fmu"', repr(fmu_path))
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert scope["landing"]["strut.force"].max() > 30e3
    assert not scope["single"]["gas.secondary_active"].any()
    assert scope["bump"]["tire.force"].max() > scope["bump"]["tire.force"][0]
