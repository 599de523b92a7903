"""The packaged binary loads on Linux distributions with an older glibc (issue 5): the
binaries/linux64/OleoStrut.so inside the FMU needs no GLIBC symbol version newer than 2.17
(manylinux2014) and no library beyond libc, libm, libdl, libpthread, libgcc_s (and the dynamic
loader). scripts/portable.sh builds such a binary with cargo-zigbuild; scripts/build-fmu.sh
packages it."""

from __future__ import annotations

import shutil
import subprocess
import zipfile

import elf_deps
import pytest

MAX_GLIBC = (2, 17)


@pytest.fixture(scope="module")
def binary(fmu_path, tmp_path_factory) -> str:
    out = tmp_path_factory.mktemp("portability")
    with zipfile.ZipFile(fmu_path) as z:
        return z.extract("binaries/linux64/OleoStrut.so", out)


def test_needs_at_most_glibc_2_17(binary):
    versions = elf_deps.glibc_versions(elf_deps.dependencies(binary))
    assert versions, "no GLIBC symbol versions found: not a glibc binary?"
    highest = versions[-1]
    print(f"highest GLIBC symbol version needed: GLIBC_{'.'.join(map(str, highest))}")
    assert highest <= MAX_GLIBC, elf_deps.report(binary)


def test_needs_only_the_base_libraries(binary):
    deps = elf_deps.dependencies(binary)
    assert set(deps["needed"]) <= elf_deps.ALLOWED_NEEDED, elf_deps.report(binary)
    assert set(deps["versions"]) <= elf_deps.ALLOWED_NEEDED, elf_deps.report(binary)
    assert "libc.so.6" in deps["needed"]


def test_no_problems_at_all(binary):
    assert elf_deps.check(binary, MAX_GLIBC) == [], elf_deps.report(binary)


@pytest.mark.skipif(shutil.which("readelf") is None, reason="binutils' readelf is not installed")
def test_readelf_agrees(binary):
    """The pure-Python ELF reader against binutils, where it is installed."""
    dynamic = subprocess.run(
        ["readelf", "-dW", binary], capture_output=True, text=True, check=True
    ).stdout
    needed = [
        line.split("[")[1].split("]")[0] for line in dynamic.splitlines() if "(NEEDED)" in line
    ]
    assert needed == elf_deps.dependencies(binary)["needed"]
    versions = subprocess.run(
        ["readelf", "-VW", binary], capture_output=True, text=True, check=True
    ).stdout
    names = {w for w in versions.split() if w.startswith("GLIBC_")}
    ours = {
        "GLIBC_" + ".".join(map(str, v))
        for v in elf_deps.glibc_versions(elf_deps.dependencies(binary))
    }
    assert ours == names
