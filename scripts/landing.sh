#!/usr/bin/env bash
# The main job: build and package OleoStrut.fmu, validate it with FMPy, simulate the default landing
# (docs/oleostrut.md 8.2) through FMPy, print its figures and write out/landing.png and out/landing.csv.
# Extra arguments go to `oleostrut landing` (python/oleostrut/landing.py; e.g. --set lift_fraction=1).
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

bash scripts/setup.sh
bash scripts/build-fmu.sh

say "fmpy validate $FMU"
# fmpy exits with the number of problems, which wraps at 256: read its report instead.
report="$("$VENV/bin/fmpy" validate "$FMU" 2>&1)" || true
echo "$report"
[ "$report" = "No problems found." ] || die "fmpy validate reported problems"

say "simulating the default landing"
"$VENV/bin/oleostrut" landing --fmu "$FMU" --out "$ROOT/out" "$@"
