#!/usr/bin/env bash
# The airframe co-simulation: builds OleoStrut.fmu, OleoStrutI.fmu (OleoStrut with Integer-typed
# enumerations, for Ecos) and Airframe.fmu, writes and validates the SSP 1.0 packages of
# python/oleostrut/ssp/system.py into target/ssp (`oleostrut ssp`), then
#   scripts/cosim.sh [--quick] [--scenario NAME]   runs `oleostrut cosim` (Ecos + FMPy, plots in target/cosim)
#   scripts/cosim.sh --test                        runs the co-simulation tests (tests/cosim, pytest)
# Installs what it needs: scripts/setup.sh (libclang, .venv with ecospy), Debian's libtbb12.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
cd "$ROOT"

bash scripts/setup.sh

# Ecos's engine binaries (inside the ecospy wheel) link libtbb.so.12.
if ! dpkg-query -W -f='${Status}\n' libtbb12 2>/dev/null | grep -q '^install ok installed$'; then
    apt_install libtbb12
fi

say "cargo build --release -p oleostrut -p airframe -p oleostrut-fmu"
cargo build --release -q -p oleostrut -p airframe -p oleostrut-fmu
# The feature changes the model description, so OleoStrutI gets a target folder of its own.
say "cargo build --release -p oleostrut --features integer-enums (OleoStrutI)"
cargo build --release -q -p oleostrut --features integer-enums --target-dir "$ROOT/target/ecos"
bash scripts/build-fmu.sh >/dev/null # OleoStrut.fmu, with the portable binary it ships with
# Each FMU is named after the modelIdentifier its library carries: target/fmu/<id>.fmu.
./target/release/package-fmu --binary linux64="$ROOT/target/release/libairframe.so" \
    --documentation docs/airframe.md >/dev/null
./target/release/package-fmu --binary linux64="$ROOT/target/ecos/release/liboleostrut.so" \
    --documentation docs/oleostrut.md >/dev/null
say "writing and validating the SSP packages (target/ssp)"
"$VENV/bin/oleostrut" ssp

if [ "${1:-}" = --test ]; then
    shift
    say "pytest tests/cosim"
    exec "$VENV/bin/python" -m pytest tests/cosim -q "$@"
fi
say "running the example (Ecos and FMPy)"
exec "$VENV/bin/oleostrut" cosim "$@"
