#!/usr/bin/env bash
# The Python package's checks: in a fresh virtual environment, install maturin, numpy and
# pytest, build and install the package (`pip install ./crates/cannula-py`), build the CLI
# (the tests compare with its --json output) and run the pytest suite.
#
# Runs from the repository root whatever the current directory. Needs Python >= 3.9 with
# venv, the Rust toolchain, and access to PyPI and crates.io. Exits non-zero on any failure,
# including a pytest run that collected no test (exit status 5).
#
#   CANNULA_VENV  where to make the venv (default: a new temporary folder, removed at exit)
#   PYTHON        the interpreter that makes it (default: python3)
#   CANNULA_EXTRAS  extra packages for optional tests, e.g. "ray" (default: none; the Ray
#                 test is skipped, saying so, without it)
set -euo pipefail

# Everything is in main, so that bash has read the whole script before it runs any of it
# (editing the file during a run cannot change what the run does).
main() {
    root="$(cd -P -- "$(dirname -- "${BASH_SOURCE[0]}")/../.." && pwd)"
    cd -- "$root"

    step() {
        printf '\n==> %s\n' "$*"
        "$@"
    }

    python="${PYTHON:-python3}"
    if [[ -n "${CANNULA_VENV:-}" ]]; then
        venv="$CANNULA_VENV"
        rm -rf -- "$venv"
    else
        venv="$(mktemp -d -t cannula-venv.XXXXXX)"
        trap 'rm -rf -- "$venv"' EXIT
    fi

    step "$python" -m venv "$venv"
    py="$venv/bin/python"
    step "$py" -m pip install --quiet --upgrade pip
    step "$py" -m pip install --quiet maturin numpy pytest
    if [[ -n "${CANNULA_EXTRAS:-}" ]]; then
        # shellcheck disable=SC2086  # a list of package names
        step "$py" -m pip install --quiet ${CANNULA_EXTRAS}
    fi
    step "$py" -m pip install ./crates/cannula-py
    step cargo build --release -p cannula-cli

    target="${CARGO_TARGET_DIR:-$root/target}"
    export CANNULA_BIN="${CANNULA_BIN:-$target/release/cannula}"

    printf '\n==> pytest crates/cannula-py/tests\n'
    status=0
    "$py" -m pytest crates/cannula-py/tests -rs -p no:cacheprovider || status=$?
    if [[ $status -eq 5 ]]; then
        echo "error: pytest collected no test" >&2
        exit 1
    fi
    if [[ $status -ne 0 ]]; then
        exit "$status"
    fi
    printf '\n==> Python package: all checks passed\n'
}

main "$@"
exit
