#!/usr/bin/env bash
# The linker of the darwin64 slices (scripts/cross.sh sets it, with -C linker-flavor=ld64.lld):
# rustc hands it ld64 arguments, and it runs ld64.lld (the rust-lld of the Rust toolchain,
# $OLEOSTRUT_RUST_LLD) on them. zig's Mach-O linker, which cargo-zigbuild would use, ignores
# export lists; ld64.lld honours them (docs/oleostrut.md §19). Changes to rustc's arguments:
#   - the export list: only the model's own (fmi2-export/src/symbols.rs, passed by build.rs in the
#     C-driver form -Wl,-exported_symbols_list,FILE, unwrapped here). rustc passes a list of its own
#     (ld64 form), with every #[no_mangle] function of every crate (fmi-sys's callback_log too),
#     which is dropped: ld64 would export the union of the lists;
#   - -syslibroot $OLEOSTRUT_DARWIN_SDK: the libSystem stubs (.tbd) made by cross.sh from zig's.
#     (SDKROOT would do the same through rustc, but zig cc, which still compiles fmi-sys's C file,
#     reads it too);
#   - the SDK version of -platform_version: the SDK's (SDKSettings.json), where rustc repeats the
#     deployment target, and the dylib's current and compatibility version 1.0.0, as zig wrote them.
set -euo pipefail

die() { printf 'darwin-ld.sh: %s\n' "$*" >&2; exit 1; }
lld="${OLEOSTRUT_RUST_LLD:?darwin-ld.sh is run by scripts/cross.sh (OLEOSTRUT_RUST_LLD not set)}"
sdk="${OLEOSTRUT_DARWIN_SDK:?darwin-ld.sh is run by scripts/cross.sh (OLEOSTRUT_DARWIN_SDK not set)}"
sdk_version="$(sed -n 's/.*"Version" *: *"\([0-9.]*\)".*/\1/p' "$sdk/SDKSettings.json")"
[ -n "$sdk_version" ] || die "no Version in $sdk/SDKSettings.json"

[ "${1:-}" = -flavor ] && shift 2
args=() lists=() rustc_list=
while [ $# -gt 0 ]; do
    case "$1" in
    -exported_symbols_list)
        rustc_list="$2"
        shift 2
        ;;
    -Wl,-exported_symbols_list,*)
        lists+=("${1#-Wl,-exported_symbols_list,}")
        shift
        ;;
    -platform_version)
        args+=("$1" "$2" "$3" "$sdk_version")
        shift 4
        ;;
    -Wl,* | -dynamiclib | -nodefaultlibs)
        die "got C-compiler-driver arguments ($1): rustc needs -C linker-flavor=ld64.lld (set by scripts/cross.sh; a RUSTFLAGS in the environment replaces it)"
        ;;
    *)
        args+=("$1")
        shift
        ;;
    esac
done
[ "${#lists[@]}" -le 1 ] || die "more than one export list besides rustc's: ${lists[*]}"
# A link without a list from its build script keeps rustc's.
[ "${#lists[@]}" -eq 1 ] || { [ -z "$rustc_list" ] || lists=("$rustc_list"); }
for list in "${lists[@]}"; do
    args+=(-exported_symbols_list "$list")
done
exec "$lld" -flavor darwin "${args[@]}" -syslibroot "$sdk" \
    -current_version 1.0.0 -compatibility_version 1.0.0
