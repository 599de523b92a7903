#!/usr/bin/env bash
# The paper's studies on the built FMU (docs/oleostrut.md §8): landing, bumps and stepped-sine
# transmissibility for the single- and the double-stage strut, plus the checks against closed forms.
# Writes the report folder out/report/ (summary.md, summary.html, PNGs, CSV tables, metrics.json,
# time series) and the FMI cross-check artefacts of the default experiment in target/fmu/crosscheck/.
# Extra arguments go to `oleostrut report` (python/oleostrut/studies/cli.py), e.g.
#   bash scripts/report.sh --quick
#   bash scripts/report.sh --studies landing,bump --configs double --set gas.primary.pressure=4e6
#   bash scripts/report.sh --out /tmp/report --fmu path/to/OleoStrut.fmu
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
run_oleostrut report "$@"
