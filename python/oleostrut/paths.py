"""Where things are: the repository root (the package is installed in editable mode from
``python/``, so the repository is two folders up) and the build outputs the commands read."""

from __future__ import annotations

import argparse
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FMU_DIR = os.path.join(ROOT, "target", "fmu")
DEFAULT_FMU = os.path.join(FMU_DIR, "OleoStrut.fmu")
SSP_DIR = os.path.join(ROOT, "target", "ssp")
OUT = os.path.join(ROOT, "out")
REFERENCE_DIR = os.path.join(ROOT, "tests", "reference")


def command_parser(name: str, doc: str, fmu: bool = True) -> argparse.ArgumentParser:
    """The argument parser of ``oleostrut NAME``: the module docstring as its help, and (with
    ``fmu``) the --fmu option every simulating command has."""
    ap = argparse.ArgumentParser(
        prog=f"oleostrut {name}",
        description=doc,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    if fmu:
        ap.add_argument(
            "--fmu", default=DEFAULT_FMU, help="the FMU (default: target/fmu/OleoStrut.fmu)"
        )
    return ap


def fmu_path(build: bool = True) -> str:
    """target/fmu/OleoStrut.fmu ($OLEOSTRUT_FMU overrides), built by scripts/build-fmu.sh if it
    is missing and ``build``."""
    path = os.environ.get("OLEOSTRUT_FMU") or DEFAULT_FMU
    if build and not os.path.isfile(path):
        subprocess.run(
            ["bash", os.path.join(ROOT, "scripts", "build-fmu.sh")],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path} not found; build it with: bash scripts/build-fmu.sh")
    return path
