#!/usr/bin/env bash
# The workbench's `oleostrut optimise` (python/oleostrut/workbench/optimise.py) on the built FMU, on a local
# Dask cluster (or --scheduler ADDRESS). Extra arguments go to the command, e.g.
#   bash scripts/optimise.sh --quick
#   bash scripts/optimise.sh --scheduler tcp://10.0.0.5:8786
# Writes out/optimise/ (tables, report). See python/README.md.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
run_oleostrut optimise "$@"
