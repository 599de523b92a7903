#!/usr/bin/env bash
# Every test: the style gates (scripts/lint.sh), the Rust unit and C-API tests (cargo test), the
# FMPy, studies, documentation and co-simulation tests (pytest), portability and memory checks.
# Runs every stage even after a failure, so each runner's summary is printed; exits non-zero if any failed.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

bash scripts/setup.sh
failed=()

say "lint: rustfmt, clippy -D warnings, ruff"
bash scripts/lint.sh || failed+=("lint")

# The FMU first: the C-API integration tests load the built cdylib, and pytest needs the FMU.
# --release everywhere: one build of the dependencies serves the FMU and the tests, and the
# physics tests (energy balance at tolerance 1e-10) run many times faster than in debug.
built=yes
bash scripts/build-fmu.sh || { built=no; failed+=("build-fmu"); }
# The FMI 3.0 archive (docs/oleostrut.md §20), for tests/python/test_fmi3.py and scripts/aarch64.sh.
bash scripts/build-fmu3.sh || { built=no; failed+=("build-fmu3"); }

say "cargo test --workspace --release"
cargo test --workspace --release || failed+=("cargo test")
say "cargo test: the FMI 3.0 C API in process (feature fmi3, target/fmi3 of build-fmu3.sh)"
cargo test --release -p oleostrut --no-default-features --features fmi3 --target-dir target/fmi3 \
    --test fmi3_api || failed+=("cargo test fmi3_api")
say "mutants --in-diff: the lines changed since HEAD~1 mutated, a missed mutant fails (docs/mutation.md)"
bash scripts/mutants.sh --in-diff || failed+=("mutants --in-diff")

if [ "$built" = yes ]; then
    # fmi-sim for tests/python/test_importers.py (built once per pinned version: scripts/setup.sh).
    bash scripts/setup.sh --importers || failed+=("setup importers")
    say "pytest tests/python"
    "$VENV/bin/python" -m pytest tests/python -q || failed+=("pytest")
    say "pytest tests/studies"
    "$VENV/bin/python" -m pytest tests/studies -q || failed+=("pytest studies")
    say "portability: the packaged binary needs glibc <= 2.17 and only basic system libraries"
    bash scripts/portable.sh --check "$FMU" || failed+=("portability")
    say "windows: the win64 binary under Wine (C-API tests; landing and bump equal to linux64)"
    rc=0
    bash scripts/windows.sh || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 77 ] || failed+=("windows")
    say "aarch64: the FMI 3.0 aarch64-linux binary under qemu-user (landing, bump, state equal to x86_64)"
    rc=0
    bash scripts/aarch64.sh || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 77 ] || failed+=("aarch64")
    say "memory: the FMPy tests and a fuzz run under valgrind"
    bash scripts/memcheck.sh || failed+=("memcheck")
    say "co-simulation: scripts/cosim.sh --test"
    bash scripts/cosim.sh --test || failed+=("cosim")
    # After cosim.sh, which packages Airframe.fmu: its interface table is checked against docs/.
    say "pytest tests/docs (citations resolve inside docs/, interface tables match the FMUs)"
    "$VENV/bin/python" -m pytest tests/docs -q || failed+=("pytest docs")
    # After cosim.sh: the airframe cases need target/ssp.
    say "pytest tests/workbench"
    "$VENV/bin/python" -m pytest tests/workbench -q || failed+=("pytest workbench")
else
    say "pytest skipped: the FMU did not build"
fi

if [ "${#failed[@]}" -ne 0 ]; then
    printf 'FAILED: %s\n' "${failed[*]}" >&2
    exit 1
fi
say "all tests passed"
