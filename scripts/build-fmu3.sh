#!/usr/bin/env bash
# Builds the FMI 3.0 Co-Simulation library of OleoStrut (feature `fmi3`, target dir target/fmi3:
# a build of its own, docs/oleostrut.md §20.1) for five platforms and packages them as
# target/fmu/OleoStrut-fmi3.fmu; prints the FMU's path:
#   binaries/x86_64-linux/OleoStrut.so     scripts/cross.sh x86_64-linux (glibc 2.17)
#   binaries/aarch64-linux/OleoStrut.so    scripts/cross.sh aarch64-linux (glibc 2.17)
#   binaries/x86_64-windows/OleoStrut.dll  scripts/cross.sh win64
#   binaries/x86_64-darwin/OleoStrut.dylib, binaries/aarch64-darwin/OleoStrut.dylib
#                                          the two slices of scripts/cross.sh darwin64
# Stripped as scripts/build-fmu.sh does. A platform whose rustup target cannot be had is left out,
# and the build says so. The native build stays in target/fmi3/release for the Rust tests.
# Usage: scripts/build-fmu3.sh [--native]     (--native: x86_64-linux only, for quick checks)
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

fmu="$FMU3"
features=(--no-default-features --features fmi3)
base="${CARGO_TARGET_DIR:-$ROOT/target}"
[[ "$base" = /* ]] || base="$ROOT/$base"
if ! command -v cargo >/dev/null 2>&1 || [ -n "$(missing_libclang)" ]; then
    bash "$ROOT/scripts/setup.sh" --system
fi
export CARGO_TARGET_DIR="$base/fmi3"

say "cargo build --release -p oleostrut ${features[*]} (target dir $CARGO_TARGET_DIR)"
cargo build --release -p oleostrut "${features[@]}"

strip_tool="$(command -v llvm-strip || ls /usr/bin/llvm-strip-* 2>/dev/null | sort -V | tail -n 1)"
[ -n "$strip_tool" ] || die "no llvm-strip (Debian package llvm): scripts/setup.sh installs it"
stage="$CARGO_TARGET_DIR/stage"
binaries=()
stage_binary() {
    local platform="$1" lib="$2" out
    out="$stage/$platform/$(basename "$lib")"
    mkdir -p "$stage/$platform"
    case "$platform" in
    *-darwin) "$strip_tool" -S -x "$lib" -o "$out" ;;
    *) "$strip_tool" --strip-all "$lib" -o "$out" ;;
    esac
    binaries+=(--binary "$platform=$out")
}
platforms=(x86_64-linux aarch64-linux win64 darwin64)
[ "${1:-}" != --native ] || platforms=(x86_64-linux)
for platform in "${platforms[@]}"; do
    rc=0
    lib="$(bash scripts/cross.sh "$platform" -- "${features[@]}")" || rc=$?
    if [ "$rc" -eq 3 ]; then
        echo "warning: $fmu will have no $platform binary (its rustup target is not available)" >&2
        continue
    fi
    [ "$rc" -eq 0 ] || die "the $platform build failed"
    case "$platform" in
    win64) stage_binary x86_64-windows "$lib" ;;
    darwin64)
        stage_binary x86_64-darwin "$CARGO_TARGET_DIR/x86_64-apple-darwin/release/liboleostrut.dylib"
        stage_binary aarch64-darwin "$CARGO_TARGET_DIR/aarch64-apple-darwin/release/liboleostrut.dylib"
        ;;
    *-linux)
        bash scripts/portable.sh --check "$lib" >/dev/null || die "$lib would not load on glibc 2.17"
        stage_binary "$platform" "$lib"
        ;;
    esac
done

DOC=docs/oleostrut.md # relative: the page names its source
say "packaging $fmu"
CARGO_TARGET_DIR="$base" cargo run --release -q -p oleostrut-fmu -- "${binaries[@]}" \
    --documentation "$DOC" --output "$fmu" >/dev/null
[ -f "$fmu" ] || die "the packager did not produce $fmu"
echo "$fmu"
