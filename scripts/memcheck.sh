#!/usr/bin/env bash
# Memory safety under a real master (issue 5): runs the FMPy tests (tests/python, every test but
# those marked no_memcheck, which run no FMU code the others do not, and the fresh-process child
# they start) once under valgrind memcheck, then a short run of the seeded
# C-API fuzzer (tests/fuzz_api.rs: bad blobs, refused calls, discards) under memcheck too, and
# prints a summary. Fails if valgrind reports any error, or any "definitely lost" block, whose
# stack lies in our library (OleoStrut.so / liboleostrut.so); Python's own noise (interned objects
# never freed at exit, optimised string routines in ld.so) is listed but not judged.
#
# Usage: scripts/memcheck.sh            (uses target/fmu/OleoStrut.fmu, built if missing)
#        OLEOSTRUT_FMU=path.fmu scripts/memcheck.sh
# About 2 minutes on 2 cores. Installs valgrind with apt-get if it is missing.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

if ! command -v valgrind >/dev/null 2>&1; then
    apt_install valgrind
fi
bash scripts/setup.sh --python

fmu="${OLEOSTRUT_FMU:-$FMU}"
if [ ! -f "$fmu" ]; then
    bash scripts/build-fmu.sh >/dev/null
fi
[ -f "$fmu" ] || die "no FMU at $fmu"

out="$ROOT/target/memcheck"
rm -rf "$out"
mkdir -p "$out/fmpy" "$out/fuzz"

# --child-silent-after-fork: a child between fork and exec would write into its parent's report.
# The tools that Python's subprocess and ctypes start (sh, ldconfig, gcc, uname) and the
# binutils that test_portability.py runs are not traced.
memcheck() {
    local dir="$1"
    shift
    valgrind -v --tool=memcheck --error-exitcode=0 \
        --trace-children=yes --child-silent-after-fork=yes \
        --trace-children-skip='*/sh,*/bash,*/uname,*/ldconfig,*/gcc,*/cc,*/ld,*/readelf,*/objdump' \
        --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
        --num-callers=40 --xml=yes --xml-file="$dir/vg.%p.xml" --log-file="$dir/vg.%p.log" \
        "$@"
}

status=0
start=$SECONDS
say "valgrind: pytest tests/python with $fmu"
# PYTHONMALLOC=malloc: every Python allocation goes through malloc, where memcheck sees it.
if ! OLEOSTRUT_FMU="$fmu" PYTHONMALLOC=malloc memcheck "$out/fmpy" \
    "$VENV/bin/python" -m pytest tests/python -q -p no:cacheprovider -m "not no_memcheck" >"$out/fmpy/pytest.log" 2>&1; then
    tail -n 30 "$out/fmpy/pytest.log" >&2
    say "pytest failed under valgrind"
    status=1
fi
tail -n 1 "$out/fmpy/pytest.log"
"$VENV/bin/python" scripts/memcheck_summary.py "$out/fmpy" || status=1
say "FMPy tests under memcheck: $((SECONDS - start)) s"

start=$SECONDS
say "valgrind: seeded C-API fuzz run (tests/fuzz_api.rs, 80 sequences)"
# --workspace: the same feature set as the test command's `cargo test --workspace --release`,
# so nothing is rebuilt; that build also made the cdylib the test binary loads
# (target/release/liboleostrut.so, next to it).
exe="$(cargo test --workspace --release --test fuzz_api --no-run --message-format=json 2>/dev/null |
    "$VENV/bin/python" -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "fuzz_api" and m.get("executable"):
        print(m["executable"])')"
[ -x "$exe" ] || die "could not build the fuzz_api test"
if ! FUZZ_API_RUNS=80 memcheck "$out/fuzz" "$exe" --test-threads=1 >"$out/fuzz/test.log" 2>&1; then
    tail -n 30 "$out/fuzz/test.log" >&2
    say "the fuzz test failed under valgrind"
    status=1
fi
grep -E '^test result' "$out/fuzz/test.log" || true
"$VENV/bin/python" scripts/memcheck_summary.py "$out/fuzz" || status=1
say "fuzz run under memcheck: $((SECONDS - start)) s"

[ "$status" -eq 0 ] && say "memcheck passed (reports in $out)" || say "memcheck FAILED (reports in $out)"
exit "$status"
