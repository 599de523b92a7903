#!/usr/bin/env bash
# The workbench's `oleostrut certify` (python/oleostrut/workbench/certify.py) on the built FMU, on a local
# Dask cluster (or --scheduler ADDRESS). Extra arguments go to the command, e.g.
#   bash scripts/certify.sh --quick
#   bash scripts/certify.sh --scheduler tcp://10.0.0.5:8786
# Writes out/certify/ (tables, report). See python/README.md.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
run_oleostrut certify "$@"
