"""The interface tables of the specifications (§12 of docs/oleostrut.md and docs/airframe.md)
against the modelDescription.xml of the built FMU: the same variables with the same value
references, causalities, units, display units and start values.

The FMU is read from target/fmu/<Model>.fmu ($OLEOSTRUT_FMU overrides OleoStrut's); a model that
has not been built is skipped. Standard library only.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
N_GEAR = 3  # Airframe's attachment points, the `gear[i]` rows of its tables

CAUSALITY = re.compile(r"causality `(\w+)`")
NAME = re.compile(r"`([^`]+)`")
DEFAULT_START = re.compile(r"\bstart ([-+.\deE]+)\)")
NUMBER = re.compile(r"^[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?$")


def fmu_file(model: str) -> Path:
    env = os.environ.get("OLEOSTRUT_FMU") if model == "OleoStrut" else None
    return Path(env) if env else ROOT / "target" / "fmu" / f"{model}.fmu"


def xml_variables(path: Path) -> dict[str, dict]:
    """name -> {vr, causality, unit, display, start} from the FMU's modelDescription.xml."""
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = {}
    for sv in root.iter("ScalarVariable"):
        kind = next(iter(sv))
        start = kind.get("start")
        out[sv.get("name")] = {
            "vr": int(sv.get("valueReference")),
            "causality": sv.get("causality"),
            "unit": kind.get("unit"),
            "display": kind.get("displayUnit"),
            "start": float(start) if start is not None and kind.tag != "Boolean" else None,
        }
    return out


def section_12(text: str) -> list[str]:
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("## 12."))
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    return lines[start:end]


def cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def number(text: str) -> float | None:
    """A start value as written: `2/3 (0.6666666666666666)`, `1 (standalone)`, `−0.85`."""
    text = text.replace("\u2212", "-")
    inner = re.search(r"\(([^)]*)\)", text)
    if inner and NUMBER.match(inner.group(1).strip()):
        return float(inner.group(1))
    first = text.split()[0] if text.split() else ""
    return float(first) if NUMBER.match(first) else None


def unit_and_display(text: str) -> tuple[str | None, str | None]:
    """`Pa (bar)` -> ("Pa", "bar"); `Integer`, `Boolean`, `Enumeration ...` -> (None, None)."""
    words = text.split()
    if not words or words[0] in ("Integer", "Boolean", "Enumeration", "–", "-"):
        return None, None
    m = re.search(r"\(([^)]*)\)", text)
    return words[0], (m.group(1) if m else None)


def vr_of(expression: str, i: int) -> int:
    """`42`, or `100 + 10 (i − 1)` for attachment point i."""
    e = expression.replace("\u2212", "-").replace(" ", "")
    m = re.fullmatch(r"(\d+)\+(\d+)\(i-1\)", e)
    return int(m.group(1)) + int(m.group(2)) * (i - 1) if m else int(e)


def documented_variables(text: str) -> dict[str, dict]:
    """name -> {vr, causality, unit, display, start} from the tables of §12."""
    out: dict[str, dict] = {}
    causality, header, default_start = None, None, None
    for line in section_12(text):
        m = CAUSALITY.search(line)
        if line.startswith("**") and m:
            causality, header = m.group(1), None
            given = DEFAULT_START.search(line)
            default_start = float(given.group(1)) if given else None
            continue
        if not line.startswith("|") or causality is None:
            continue
        row = cells(line)
        if header is None:
            header = row
            continue
        if set(row[0]) <= set("-: "):
            continue  # the delimiter row
        col = {h.split()[0]: k for k, h in enumerate(header)}
        names = NAME.findall(row[col["name"]])
        vrs = [v.strip() for v in row[col["vr"]].split(",")]
        units = [u.strip() for u in row[col["unit"]].split(", ")]
        starts = [row[col["start"]]] if "start" in col else [""]
        for k, name in enumerate(names):
            per_gear = "[i]" in name
            for i in range(1, N_GEAR + 1) if per_gear else [1]:
                start_cell = starts[0]
                if per_gear and "," in start_cell:
                    start_cell = start_cell.split(",")[i - 1]
                unit, display = unit_and_display(units[k] if len(units) == len(names) else units[0])
                out[name.replace("[i]", f"[{i}]")] = {
                    "vr": vr_of(vrs[k] if len(vrs) == len(names) else vrs[0], i),
                    "causality": causality,
                    "unit": unit,
                    "display": display,
                    "start": number(start_cell) if "start" in col else default_start,
                }
    return out


@pytest.mark.parametrize("model, doc", [("OleoStrut", "oleostrut"), ("Airframe", "airframe")])
def test_the_specification_lists_the_built_interface(model, doc):
    path = fmu_file(model)
    if not path.is_file():
        pytest.skip(f"{path} is not built")
    built = xml_variables(path)
    documented = documented_variables((ROOT / "docs" / f"{doc}.md").read_text(encoding="utf-8"))
    assert sorted(documented) == sorted(built), (
        f"only in docs/{doc}.md: {sorted(set(documented) - set(built))}; "
        f"only in {model}.fmu: {sorted(set(built) - set(documented))}"
    )
    wrong = []
    for name, want in built.items():
        got = documented[name]
        for key in ("vr", "causality", "unit", "display"):
            if got[key] != want[key]:
                wrong.append(f"{name}: {key} {got[key]!r} in docs/{doc}.md, {want[key]!r} built")
        inputs_and_parameters = want["causality"] in ("parameter", "input")
        if inputs_and_parameters and want["start"] is not None and got["start"] != want["start"]:
            wrong.append(
                f"{name}: start {got['start']!r} in docs/{doc}.md, {want['start']!r} built"
            )
    assert not wrong, "\n".join(wrong)


def test_the_table_reader_reads_every_form():
    text = "\n".join(
        [
            "## 12. FMI interface",
            "**Parameters** (causality `parameter`):",
            "",
            "| vr | name | unit (display) | start |",
            "|---|---|---|---|",
            "| 23 | `lift_fraction` | 1 | 2/3 (0.6666666666666666) |",
            "| 32 | `coupling` | Enumeration `CouplingMode`: `a` = 1 | 1 (standalone) |",
            "| 101 + 10 (i \u2212 1) | `gear[i].y` | m | 0, \u22121.35, 1.35 |",
            "**Inputs** (causality `input`, start 0):",
            "",
            "| vr | name | unit (display) |",
            "|---|---|---|",
            "| 40 | `road.height` | m (mm) |",
            "**Outputs** (causality `output`):",
            "",
            "| vr | name | unit (display) |",
            "|---|---|---|",
            "| 50, 51 | `a.b`, `a.c` | m (mm), m/s |",
            "## 13. Next",
            "| 99 | `not.read` | m |",
        ]
    )
    got = documented_variables(text)
    assert got["lift_fraction"]["start"] == 2.0 / 3.0
    assert got["coupling"] == {
        "vr": 32,
        "causality": "parameter",
        "unit": None,
        "display": None,
        "start": 1.0,
    }
    assert [got[f"gear[{i}].y"]["vr"] for i in (1, 2, 3)] == [101, 111, 121]
    assert [got[f"gear[{i}].y"]["start"] for i in (1, 2, 3)] == [0.0, -1.35, 1.35]
    assert got["a.b"]["display"] == "mm" and got["a.c"]["unit"] == "m/s"
    assert got["a.c"]["vr"] == 51 and got["a.c"]["causality"] == "output"
    assert got["road.height"]["start"] == 0.0 and got["a.b"]["start"] is None
    assert "not.read" not in got
