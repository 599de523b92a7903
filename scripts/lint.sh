#!/usr/bin/env bash
# The style gates of the test command: rustfmt and clippy (warnings are errors) over every Rust
# workspace, ruff (lint and format) over the Python. Prints each failing gate; exits non-zero if any failed.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

failed=()
# The main workspace and the fuzz workspace (its own, for cargo-fuzz). Clippy only checks, so the
# fuzz targets need no nightly; they are compiled as cargo-fuzz compiles them (`--cfg fuzzing`).
lint_workspace() {
    local manifest="$1"
    say "cargo fmt --check ($manifest)"
    cargo fmt --manifest-path "$manifest" --all -- --check || failed+=("rustfmt $manifest")
    say "cargo clippy -D warnings ($manifest)"
    cargo clippy --manifest-path "$manifest" --workspace --all-targets --release -q -- -D warnings ||
        failed+=("clippy $manifest")
}
lint_workspace Cargo.toml
RUSTFLAGS="--cfg fuzzing" lint_workspace fuzz/Cargo.toml

say "ruff check; ruff format --check"
"$VENV/bin/ruff" check . || failed+=("ruff check")
"$VENV/bin/ruff" format --check . || failed+=("ruff format")

if [ "${#failed[@]}" -ne 0 ]; then
    printf 'lint FAILED: %s\n' "${failed[*]}" >&2
    exit 1
fi
say "lint: clean"
