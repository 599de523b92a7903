"""The ``oleostrut`` command: one entry point, one sub-command per job.

    oleostrut landing    [options]   the default landing: figures, plot, CSV (landing.py)
    oleostrut report     [options]   the paper's studies and their report (studies/cli.py)
    oleostrut reference  [--write]   check or rewrite tests/reference (reference.py)
    oleostrut ssp        [options]   write and validate the SSP packages (ssp/build.py)
    oleostrut cosim      [options]   run the SSPs on Ecos and the FMPy master (cosim/example.py)
    oleostrut certify    [options]   the 29.725/29.727 drop-test envelope (workbench/certify.py)
    oleostrut optimise   [options]   charge and orifice design (workbench/optimise.py)

``oleostrut COMMAND --help`` lists each command's options.
"""

from __future__ import annotations

import importlib
import sys

# command -> (module, one-line help); imported only when run, so that `oleostrut landing` does not
# load matplotlib's report machinery or ecospy.
COMMANDS = {
    "landing": ("oleostrut.landing", "simulate the default landing, print its figures, plot it"),
    "report": ("oleostrut.studies.cli", "run the paper's studies and write out/report"),
    "reference": ("oleostrut.reference", "check or rewrite the committed reference results"),
    "ssp": ("oleostrut.ssp.build", "write and validate the SSP packages (target/ssp)"),
    "cosim": ("oleostrut.cosim.example", "run the SSPs on Ecos and the FMPy master"),
    "certify": ("oleostrut.workbench.certify", "29.725/29.727 drop-test envelope (out/certify)"),
    "optimise": ("oleostrut.workbench.optimise", "charge and orifice optimiser (out/optimise)"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = ["usage: oleostrut COMMAND [options]", "", "commands:"]
    lines += [f"  {name:<{width}}  {text}" for name, (_, text) in COMMANDS.items()]
    lines += ["", "oleostrut COMMAND --help: the options of a command"]
    return "\n".join(lines)


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f"oleostrut: unknown command {name!r}\n\n{usage()}", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    return int(module.main(rest) or 0)


if __name__ == "__main__":
    sys.exit(main())
