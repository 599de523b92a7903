#!/usr/bin/env bash
# Coverage-guided fuzzing of the FMU's C API with libFuzzer (cargo-fuzz; AddressSanitizer on, so
# an out-of-bounds access or a use after free is a crash too). Needs the nightly toolchain
# (`rustup toolchain install nightly`); installs cargo-fuzz from crates.io if it is missing.
#
# Targets (fuzz/fuzz_targets): api_sequence (random call sequences with the oracle of
# tests/fuzz_driver) and state_blob (FMU-state blobs, raw and patched + re-checksummed).
# The corpus is kept in fuzz/corpus/<target>, so repeated runs go deeper; a crash, a hang
# (-timeout) or a leak is saved in fuzz/artifacts/<target> and fails the script.
#
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 300)] [TARGET...]
# The seeded, deterministic short run of the same driver is part of the test command
# (cargo test --test fuzz_api); this script is for long runs.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT/fuzz"

seconds="${1:-300}"
shift || true
targets=("$@")
[ "${#targets[@]}" -gt 0 ] || targets=(api_sequence state_blob)

cargo +nightly --version >/dev/null 2>&1 || die "the nightly toolchain is needed: rustup toolchain install nightly"
if ! cargo fuzz --version >/dev/null 2>&1; then
    say "installing cargo-fuzz (crates.io)"
    cargo install --locked cargo-fuzz
fi
[ -n "$(missing_libclang)" ] && bash "$ROOT/scripts/setup.sh" --system

say "cargo +nightly fuzz build"
cargo +nightly fuzz build >&2

status=0
for target in "${targets[@]}"; do
    mkdir -p "corpus/$target" "artifacts/$target"
    log="artifacts/$target/last-run.log"
    say "fuzzing $target for $seconds s (corpus fuzz/corpus/$target)"
    # -max_len/-len_control=0: long call sequences from the start; -timeout: one input running
    # longer is a hang.
    if ! cargo +nightly fuzz run "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -max_len=4096 -len_control=0 -timeout=30 -rss_limit_mb=4096 \
        -print_final_stats=1 >"$log" 2>&1; then
        status=1
        say "$target FAILED: see fuzz/$log and fuzz/artifacts/$target"
        grep -E "panicked|ERROR|SUMMARY|FMI contract" "$log" | head -n 20 >&2 || true
    fi
    runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")"
    rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")"
    last="$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)"
    cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")"
    ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")"
    corpus="$(find "corpus/$target" -type f | wc -l)"
    crashes="$(find "artifacts/$target" -type f ! -name '*.log' | wc -l)"
    echo "fuzz $target: ${runs:-?} executions (${rate:-?}/s) in $seconds s, coverage ${cov:-?} edges, ${ft:-?} features, corpus $corpus inputs, $crashes crash/hang/leak artifacts"
done
exit "$status"
