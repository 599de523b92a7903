#!/usr/bin/env bash
# Installs what building and testing OleoStrut needs, on a fresh Debian 12 machine or an old one:
#   - libclang for bindgen (apt-get; `apt-get update` only when a package is missing),
#   - .venv with the pinned Python packages of requirements.txt and the `oleostrut` package of
#     pyproject.toml in editable mode (skipped when its stamp matches),
#   - checks that cargo is there (the Rust toolchain is not installed by this script),
#   - with --mutants only: cargo-mutants, pinned, into target/tools (for scripts/mutants.sh).
# Usage: setup.sh [--system | --python | --mutants]   (default: system and python)
# Idempotent and quiet: a second run does no network access and takes well under a second.
set -euo pipefail
# shellcheck source=scripts/lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

mode="${1:-all}"
case "$mode" in all | --system | --python | --mutants) ;; *) die "usage: setup.sh [--system | --python | --mutants]" ;; esac

# cargo-mutants, pinned (docs/mutation.md): built once into target/tools, reinstalled only when the
# version there is not the pinned one.
MUTANTS_VERSION=27.1.0
setup_mutants() {
    local bin="$ROOT/target/tools/bin/cargo-mutants"
    [ -x "$bin" ] && [ "$("$bin" mutants --version 2>/dev/null)" = "cargo-mutants $MUTANTS_VERSION" ] && return 0
    say "installing cargo-mutants $MUTANTS_VERSION into target/tools (cargo install)"
    cargo install -q --locked "cargo-mutants@$MUTANTS_VERSION" --root "$ROOT/target/tools"
}
if [ "$mode" = --mutants ]; then
    setup_mutants
    exit 0
fi

setup_system() {
    command -v cargo >/dev/null 2>&1 ||
        die "cargo not found: install the Rust toolchain (rustup) and put ~/.cargo/bin on PATH"

    local missing
    missing="$(missing_libclang)"
    [ -z "$missing" ] && return 0

    local sudo=()
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null 2>&1 || die "not root and no sudo: install $missing by hand"
        sudo=(sudo)
    fi
    say "installing $missing (apt-get)"
    # CI has no stdin: never let apt or dpkg ask anything.
    export DEBIAN_FRONTEND=noninteractive
    # Quiet unless it fails: apt's chatter (debconf notes) is shown only with an error.
    local log
    log="$("${sudo[@]}" apt-get update -qq 2>&1)" || { echo "$log" >&2; die "apt-get update failed"; }
    # shellcheck disable=SC2086  # $missing is a newline-separated list of package names
    log="$("${sudo[@]}" apt-get install -y -qq --no-install-recommends -o Dpkg::Use-Pty=0 $missing 2>&1)" ||
        { echo "$log" >&2; die "apt-get install failed"; }
    [ -z "$(missing_libclang)" ] || die "apt-get did not install: $(missing_libclang)"
}

setup_python() {
    local python="${PYTHON:-python3}" req="$ROOT/requirements.txt" stamp="$VENV/.requirements.stamp"
    local project="$ROOT/pyproject.toml"
    local version='import sys; print(sys.version.split()[0])' want
    command -v "$python" >/dev/null 2>&1 || die "$python not found (Python 3.11 is expected)"
    # The stamp ties the venv to the pins, the package's pyproject.toml, the checkout the editable
    # install points at, and the interpreter (last: read back below).
    want="$(sha256sum "$req" | cut -d' ' -f1) $(sha256sum "$project" | cut -d' ' -f1) $ROOT $("$python" -c "$version")"
    [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && "$VENV/bin/python" -c '' 2>/dev/null && return 0

    # A venv of another interpreter (or a broken one) is rebuilt rather than patched.
    if [ -d "$VENV" ] && [ "$("$VENV/bin/python" -c "$version" 2>/dev/null)" != "${want##* }" ]; then
        rm -rf "$VENV"
    fi
    [ -x "$VENV/bin/python" ] || { say "creating $VENV"; "$python" -m venv "$VENV"; }
    say "installing Python packages from requirements.txt into .venv"
    PIP_NO_INPUT=1 "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    # The package in editable mode: python/oleostrut is imported from the worktree, and the
    # `oleostrut` command is put in .venv/bin. --no-deps: the environment is requirements.txt's;
    # --no-build-isolation: setuptools comes from the pins, nothing is downloaded for the build.
    say "installing the oleostrut package (editable) into .venv"
    PIP_NO_INPUT=1 "$VENV/bin/python" -m pip install -q --disable-pip-version-check \
        --no-deps --no-build-isolation -e "$ROOT"
    echo "$want" >"$stamp"
}

[ "$mode" = --python ] || setup_system
[ "$mode" = --system ] || setup_python
