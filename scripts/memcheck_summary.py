"""Summarises valgrind memcheck XML reports (one per process) for scripts/memcheck.sh.

Python, NumPy and lxml are noisy under memcheck (interned objects never freed at exit, optimised
string routines), so an error or a "definitely lost" block counts against us only if a frame of
its stack lies in our library: the FMU binary (OleoStrut.so as FMPy extracts it, or
liboleostrut.so) or our sources. Everything else is listed as background.

usage: python memcheck_summary.py DIR   (the vg.<pid>.xml and vg.<pid>.log files valgrind wrote;
                                        exit status 1 if anything is ours)
"""

from __future__ import annotations

import glob
import os
import sys
import xml.etree.ElementTree as ET
from collections import Counter

OURS_OBJ = ("OleoStrut.so", "liboleostrut.so")
OURS_DIRS = ("/fmi2-export/", "/src/strut/", "/integrator/src/")


def frames(error):
    for stack in error.iter("stack"):
        for frame in stack.iter("frame"):
            yield {child.tag: (child.text or "") for child in frame}


def is_ours(error) -> bool:
    for f in frames(error):
        if f.get("obj", "").endswith(OURS_OBJ):
            return True
        if any(d in f.get("dir", "") + "/" for d in OURS_DIRS):
            return True
    return False


def describe(error) -> str:
    what = error.findtext("what") or error.findtext("xwhat/text") or ""
    top = []
    for f in frames(error):
        name = f.get("fn") or f.get("obj", "?")
        where = f"{f.get('file')}:{f.get('line')}" if f.get("file") else f.get("obj", "")
        top.append(f"      {name}  ({where})")
        if len(top) == 8:
            break
    return f"  {error.findtext('kind')}: {what}\n" + "\n".join(top)


def loaded_our_library(xml_path: str) -> bool:
    """valgrind -v logs "Reading syms from <object>" for every object a process maps."""
    log = xml_path[: -len(".xml")] + ".log"
    try:
        with open(log, errors="replace") as f:
            return any(
                "Reading syms from" in line and line.rstrip().endswith(OURS_OBJ) for line in f
            )
    except OSError:
        return False


def main(directory: str) -> int:
    paths = sorted(glob.glob(os.path.join(directory, "vg.*.xml")))
    processes = 0
    loaded = 0
    kinds = Counter()
    ours: list[str] = []
    lost_bytes = lost_blocks = ours_lost_bytes = 0
    for path in paths:
        with open(path, errors="replace") as f:
            text = f.read()
        # A process that forks before it execs appends the child's report to the same file.
        documents = ["<?xml" + d for d in text.split("<?xml") if d.strip()]
        errors = []
        for document in documents:
            try:
                errors += ET.fromstring(document).iter("error")
            except ET.ParseError as e:  # a process killed mid-write
                print(f"memcheck: cannot read {path}: {e}")
                return 1
        processes += 1
        loaded += loaded_our_library(path)
        for error in errors:
            kind = error.findtext("kind") or "?"
            kinds[kind] += 1
            leak = kind.startswith("Leak_")
            if leak:
                n = int(error.findtext("xwhat/leakedbytes") or 0)
                lost_bytes += n
                lost_blocks += int(error.findtext("xwhat/leakedblocks") or 0)
            if is_ours(error):
                ours.append(describe(error))
                if leak:
                    ours_lost_bytes += int(error.findtext("xwhat/leakedbytes") or 0)
    background = ", ".join(f"{k} {n}" for k, n in sorted(kinds.items())) or "none"
    print(f"memcheck: {processes} process(es) analysed, {loaded} with our library loaded")
    print(
        f"memcheck: all reports (Python and its extensions included): {background}; "
        f"definitely lost {lost_bytes} bytes in {lost_blocks} blocks"
    )
    if loaded == 0:
        print("memcheck: FAILED: no process loaded the FMU binary, so nothing was checked")
        return 1
    if ours:
        print(
            f"memcheck: FAILED: {len(ours)} error(s) or definite leak(s) in our library "
            f"({ours_lost_bytes} bytes definitely lost):"
        )
        print("\n".join(ours))
        return 1
    print("memcheck: OK: 0 errors and 0 bytes definitely lost in our library")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
