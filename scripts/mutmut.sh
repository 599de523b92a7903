#!/usr/bin/env bash
# The Python mutation run (issue 13 item 2; docs/mutation.md "Python (mutmut)"): mutmut 3 on
# python/oleostrut/metrics.py and roads.py against their pure-Python tests
# (tests/python/test_metrics.py, test_roads.py: no FMU). Configured in pyproject.toml [tool.mutmut].
#   scripts/mutmut.sh            runs the campaign and prints the summary (and the survivors)
#   scripts/mutmut.sh --show M   shows the diff of one mutant
# mutmut imports the package from the folder it runs in, and the editable install of the package
# would shadow its mutants, so the run happens in a copy: target/mutmut/{oleostrut,tests,
# pyproject.toml}; mutmut then writes target/mutmut/mutants/ (ignored by git either way).
# Fails if the score (killed / all mutants, equivalents included) falls below 80 %.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"
bash scripts/setup.sh --python

work="$ROOT/target/mutmut"
if [ "${1:-}" = --show ]; then
    cd "$work"
    exec "$VENV/bin/mutmut" show "$2"
fi
rm -rf "$work"
mkdir -p "$work/tests"
cp -r python/oleostrut "$work/oleostrut"
find "$work/oleostrut" -name __pycache__ -prune -exec rm -rf {} +
cp tests/python/test_metrics.py tests/python/test_roads.py "$work/tests/"
cp pyproject.toml "$work/"
cd "$work"
say "mutmut run (python/oleostrut/metrics.py, roads.py)"
# mutmut's progress display is one long line of carriage returns: keep only its end.
"$VENV/bin/mutmut" run --max-children "$(nproc)" >mutmut-run.log 2>&1 ||
    { tail -c 3000 mutmut-run.log >&2; die "mutmut run failed"; }
"$VENV/bin/mutmut" results --all true >results.txt 2>&1 || true
"$VENV/bin/python" - results.txt <<'PY'
import collections, sys
counts = collections.Counter()
survivors = []
for line in open(sys.argv[1]):
    if ":" not in line:
        continue
    name, status = (x.strip() for x in line.rsplit(":", 1))
    if not name.startswith("oleostrut."):
        continue  # mutmut's own warnings
    counts[status] += 1
    if status != "killed":
        survivors.append(f"{name}: {status}")
total = sum(counts.values())
killed = counts["killed"]
print(f"mutmut: {total} mutants, " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
print(f"score: {killed}/{total} = {100 * killed / max(total, 1):.1f} % killed (bound 80 %)")
for s in survivors:
    print("  " + s)
sys.exit(0 if total and killed >= 0.8 * total else 1)
PY
