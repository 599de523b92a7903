#!/usr/bin/env bash
# Builds the OleoStrut cdylib and packages it as target/fmu/OleoStrut.fmu; prints the FMU's path.
# The packaged binary is the portable build of scripts/portable.sh (glibc 2.17, manylinux2014);
# the native build stays in target/release for the Rust C-API tests.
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

portable="$(bash scripts/portable.sh)"

# The packager reads modelDescription.xml from the library (link section .fmi_xml) and renders
# documentation/index.html from the specification.
DOC=docs/oleostrut.md # relative: the page names its source
[ -f "$DOC" ] || die "missing $ROOT/$DOC (the specification the FMU's documentation is rendered from)"
say "packaging $FMU"
cargo run --release -q -p oleostrut-fmu -- --binary linux64="$portable" --documentation "$DOC" \
    --output "$FMU" >/dev/null
[ -f "$FMU" ] || die "the packager did not produce $FMU"
echo "$FMU"
