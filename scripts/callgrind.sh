#!/usr/bin/env bash
# Instruction count of the default landing (docs/oleostrut.md §8.2: 1.5 s, 1 ms communication
# steps) under valgrind's callgrind, a figure that does not move with machine load (issue 11,
# docs/oleostrut.md §14.8). Counts only the code inside `counted_landing` of the CVODE benchmark
# (benches/cvode): one landing of the FMU through its C API (fmi2Instantiate .. fmi2FreeInstance,
# fmi2GetReal after every step), and the same landing in CVODE with tstop at every point and
# integrating past the points. Prints each count and the ratios to the FMU's.
#
# Usage: scripts/callgrind.sh [fmu|tstop|past ...]   (default: all three). About a minute.
# OLEOSTRUT_CALLGRIND_BENCH=rosenbrock counts the landings of benches/rosenbrock instead (the
# sides are then <run>:<tolerance>, e.g. dopri5:1e-6 ros-past:1e-4; docs/oleostrut.md §14.9).
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

command -v valgrind >/dev/null 2>&1 || apt_install valgrind
bash scripts/setup.sh --system

bench="${OLEOSTRUT_CALLGRIND_BENCH:-cvode}"
sides=("$@")
[ ${#sides[@]} -gt 0 ] || sides=(fmu tstop past)

# The bench executable (and next to it the fresh liboleostrut.so it loads).
exe="$(nice -n 10 cargo bench --bench "$bench" --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "$bench")"
[ -x "$exe" ] || die "cargo bench --bench $bench --no-run built no executable"

out="$ROOT/target/callgrind"
mkdir -p "$out"
declare -A count
for side in "${sides[@]}"; do
    file="$out/callgrind.${side//:/-}.out"
    OLEOSTRUT_CALLGRIND="$side" valgrind --tool=callgrind --callgrind-out-file="$file" \
        --toggle-collect='*counted_landing*' "$exe" >"$out/${side//:/-}.log" 2>&1 ||
        { cat "$out/${side//:/-}.log" >&2; die "valgrind failed for $side"; }
    count[$side]="$(awk '/^(summary|totals):/ {print $2; exit}' "$file")"
    [ -n "${count[$side]}" ] || die "no instruction total in $file"
    printf '%-16s landing: %15s instructions\n' "$side" "${count[$side]}"
done
if [ -n "${count[fmu]:-}" ]; then
    for side in tstop past; do
        [ -n "${count[$side]:-}" ] || continue
        awk -v a="${count[$side]}" -v b="${count[fmu]}" -v s="$side" \
            'BEGIN { printf "CVODE %s / FMU: %.2f (instructions)\n", s, a / b }'
    done
fi
