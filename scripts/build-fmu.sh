#!/usr/bin/env bash
# Builds the OleoStrut cdylib for three platforms and packages them as target/fmu/OleoStrut.fmu;
# prints the FMU's path:
#   binaries/linux64/OleoStrut.so      scripts/portable.sh (glibc 2.17, manylinux2014)
#   binaries/win64/OleoStrut.dll       scripts/cross.sh win64 (x86_64-pc-windows-gnu, system DLLs only)
#   binaries/darwin64/OleoStrut.dylib  scripts/cross.sh darwin64 (universal: x86_64 10.12+, arm64 11.0+)
# Each is stripped (llvm-strip; the .fmi_xml section the packager reads is kept). A platform whose
# rustup target cannot be had is left out, and the build says so. The native build stays in
# target/release for the Rust C-API tests.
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

binaries=()
stage="$ROOT/target/fmu/stage"
mkdir -p "$stage"
strip_tool="$(command -v llvm-strip || ls /usr/bin/llvm-strip-* 2>/dev/null | sort -V | tail -n 1)"
[ -n "$strip_tool" ] || die "no llvm-strip (Debian package llvm): scripts/setup.sh installs it"
# Copies $2 to the stage as $1's binary, stripped (ELF and PE: all symbols but the dynamic ones
# and debug information; Mach-O: debug information and local symbols, both slices).
stage_binary() {
    local platform="$1" lib="$2" out
    out="$stage/$platform/$(basename "$lib")"
    mkdir -p "$stage/$platform"
    case "$platform" in
    darwin64) "$strip_tool" -S -x "$lib" -o "$out" ;;
    *) "$strip_tool" --strip-all "$lib" -o "$out" ;;
    esac
    binaries+=(--binary "$platform=$out")
}
stage_binary linux64 "$(bash scripts/portable.sh)"
for platform in win64 darwin64; do
    rc=0
    lib="$(bash scripts/cross.sh "$platform")" || rc=$?
    if [ "$rc" -eq 0 ]; then
        stage_binary "$platform" "$lib"
    elif [ "$rc" -eq 3 ]; then
        echo "warning: $FMU will have no binaries/$platform (its rustup target is not available)" >&2
    else
        die "the $platform build failed"
    fi
done

# The packager reads modelDescription.xml from the library (link section .fmi_xml) and renders
# documentation/index.html from the specification.
DOC=docs/oleostrut.md # relative: the page names its source
[ -f "$DOC" ] || die "missing $ROOT/$DOC (the specification the FMU's documentation is rendered from)"
say "packaging $FMU"
cargo run --release -q -p oleostrut-fmu -- "${binaries[@]}" --documentation "$DOC" \
    --output "$FMU" >/dev/null
[ -f "$FMU" ] || die "the packager did not produce $FMU"
echo "$FMU"
