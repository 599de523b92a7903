#!/usr/bin/env bash
# Builds the OleoStrut cdylib and packages it as target/fmu/OleoStrut.fmu; prints the FMU's path.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

# Only the system part of the set-up matters here (bindgen's libclang); skip it when all is there.
if ! command -v cargo >/dev/null 2>&1 || [ -n "$(missing_libclang)" ]; then
    bash "$ROOT/scripts/setup.sh" --system
fi

say "cargo build --release -p oleostrut"
cargo build --release -p oleostrut
[ -f "$LIBRARY" ] || die "cargo did not produce $LIBRARY"

say "packaging $FMU"
cargo run --release -q -p oleostrut-fmu -- --library "$LIBRARY" --output "$FMU"
[ -f "$FMU" ] || die "the packager did not produce $FMU"
echo "$FMU"
