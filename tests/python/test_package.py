"""The Python package as a user gets it from scripts/setup.sh: the `oleostrut` command in the
venv with its sub-commands, and imports that need no edit of the module search path."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from oleostrut import cli
from oleostrut.paths import ROOT

COMMAND = os.path.join(os.path.dirname(sys.executable), "oleostrut")


@pytest.mark.no_memcheck
def test_the_console_command_is_installed():
    assert os.access(COMMAND, os.X_OK), f"{COMMAND}: run scripts/setup.sh"
    out = subprocess.run([COMMAND, "--help"], capture_output=True, text=True, check=True).stdout
    for name in cli.COMMANDS:
        assert re.search(rf"^\s+{name}\s", out, re.M), name


@pytest.mark.no_memcheck
@pytest.mark.parametrize("name", sorted(cli.COMMANDS))
def test_every_command_has_help(name, capsys):
    with pytest.raises(SystemExit) as info:  # argparse exits after --help
        cli.main([name, "--help"])
    assert info.value.code == 0
    assert f"oleostrut {name}" in capsys.readouterr().out


def test_an_unknown_command_is_refused(capsys):
    assert cli.main(["no-such-command"]) == 2
    assert "unknown command" in capsys.readouterr().err


def test_no_tracked_python_edits_the_module_search_path():
    files = subprocess.run(
        ["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    assert files, "not a git checkout"
    offenders = []
    for name in files:
        with open(os.path.join(ROOT, name), encoding="utf-8") as f:
            if re.search(r"sys\.path\s*(\[|\.|\+?=)", f.read()):
                offenders.append(name)
    assert offenders == []
