"""What a 64-bit little-endian ELF shared library needs from the system, read with the standard
library only (no readelf/objdump): its DT_NEEDED libraries and the symbol versions it requires
from each (.gnu.version_r). Used by test_portability.py and scripts/portable.sh.

usage: python elf_deps.py LIBRARY.so [--max-glibc 2.17]   (prints the report; exit 1 if it fails)
"""

from __future__ import annotations

import re
import struct
import sys

# Libraries an FMU binary may need on any Linux with glibc (issue 5): libc, libm, libdl,
# libpthread, libgcc_s, and the dynamic loader (which glibc's libc itself needs).
ALLOWED_NEEDED = {
    "libc.so.6",
    "libm.so.6",
    "libdl.so.2",
    "libpthread.so.0",
    "libgcc_s.so.1",
    "ld-linux-x86-64.so.2",
    "ld-linux-aarch64.so.1",  # the aarch64-linux binary of the FMI 3.0 archive
}

DT_NEEDED, DT_STRTAB, DT_STRSZ, DT_VERNEED, DT_VERNEEDNUM = 1, 5, 10, 0x6FFFFFFE, 0x6FFFFFFF
PT_LOAD, PT_DYNAMIC = 1, 2
EM_X86_64 = 62
EM_AARCH64 = 183


class ElfError(ValueError):
    pass


def _address_to_offset(loads, address):
    for vaddr, offset, filesz in loads:
        if vaddr <= address < vaddr + filesz:
            return address - vaddr + offset
    raise ElfError(f"address {address:#x} is in no loaded segment")


def dependencies(path: str) -> dict:
    """{'machine': e_machine, 'needed': [...], 'versions': {library: [version, ...]}}."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x7fELF":
        raise ElfError(f"{path} is not an ELF file")
    if data[4] != 2 or data[5] != 1:
        raise ElfError(f"{path} is not a 64-bit little-endian ELF file")
    (e_type, e_machine, _, _, e_phoff, _, _, _, e_phentsize, e_phnum) = struct.unpack_from(
        "<HHIQQQIHHH", data, 16
    )
    loads, dynamic = [], None
    for i in range(e_phnum):
        p_type, _, p_offset, p_vaddr, _, p_filesz, _, _ = struct.unpack_from(
            "<IIQQQQQQ", data, e_phoff + i * e_phentsize
        )
        if p_type == PT_LOAD:
            loads.append((p_vaddr, p_offset, p_filesz))
        elif p_type == PT_DYNAMIC:
            dynamic = (p_offset, p_filesz)
    if dynamic is None:
        raise ElfError(f"{path} has no dynamic section (a static executable?)")
    entries = {}
    needed_offsets = []
    offset, size = dynamic
    for k in range(size // 16):
        tag, value = struct.unpack_from("<qQ", data, offset + 16 * k)
        if tag == 0:
            break
        if tag == DT_NEEDED:
            needed_offsets.append(value)
        else:
            entries[tag] = value
    strtab = _address_to_offset(loads, entries[DT_STRTAB])

    def string(at):
        end = data.index(b"\0", strtab + at)
        return data[strtab + at : end].decode()

    versions: dict[str, list[str]] = {}
    if DT_VERNEED in entries:
        at = _address_to_offset(loads, entries[DT_VERNEED])
        for _ in range(entries.get(DT_VERNEEDNUM, 0)):
            _, vn_cnt, vn_file, vn_aux, vn_next = struct.unpack_from("<HHIII", data, at)
            names = []
            aux = at + vn_aux
            for _ in range(vn_cnt):
                _, _, _, vna_name, vna_next = struct.unpack_from("<IHHII", data, aux)
                names.append(string(vna_name))
                aux += vna_next
            versions[string(vn_file)] = names
            if vn_next == 0:
                break
            at += vn_next
    return {
        "machine": e_machine,
        "needed": [string(o) for o in needed_offsets],
        "versions": versions,
    }


def glibc_versions(deps: dict) -> list[tuple[int, ...]]:
    found = set()
    for names in deps["versions"].values():
        for name in names:
            m = re.fullmatch(r"GLIBC_(\d+(?:\.\d+)*)", name)
            if m:
                found.add(tuple(int(x) for x in m.group(1).split(".")))
    return sorted(found)


def check(path: str, max_glibc=(2, 17)) -> list[str]:
    """Problems that keep the library from loading on a glibc-max_glibc Linux (empty if none)."""
    deps = dependencies(path)
    problems = []
    if deps["machine"] not in (EM_X86_64, EM_AARCH64):
        problems.append(f"not an x86-64 or aarch64 binary (e_machine {deps['machine']})")
    extra = [n for n in deps["needed"] if n not in ALLOWED_NEEDED]
    if extra:
        problems.append(f"needs libraries beyond libc, libm, libdl, libpthread, libgcc_s: {extra}")
    for library in deps["versions"]:
        if library not in ALLOWED_NEEDED:
            problems.append(f"needs symbol versions from {library}")
    too_new = [v for v in glibc_versions(deps) if v > tuple(max_glibc)]
    if too_new:
        shown = ", ".join("GLIBC_" + ".".join(map(str, v)) for v in too_new)
        problems.append(f"needs {shown}, newer than glibc {'.'.join(map(str, max_glibc))}")
    return problems


def report(path: str) -> str:
    deps = dependencies(path)
    versions = glibc_versions(deps)
    floor = "GLIBC_" + ".".join(map(str, versions[-1])) if versions else "no GLIBC version"
    lines = [
        f"{path}:",
        f"  highest symbol version needed: {floor}",
        f"  NEEDED: {', '.join(deps['needed'])}",
    ]
    for library, names in deps["versions"].items():
        lines.append(f"  from {library}: {', '.join(sorted(set(names)))}")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    if not argv:
        print(__doc__)
        return 2
    path = argv[0]
    max_glibc = (2, 17)
    if "--max-glibc" in argv:
        max_glibc = tuple(int(x) for x in argv[argv.index("--max-glibc") + 1].split("."))
    print(report(path))
    problems = check(path, max_glibc)
    for p in problems:
        print(f"  FAIL: {p}")
    if not problems:
        print(f"  OK: loads on glibc {'.'.join(map(str, max_glibc))} and newer")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
