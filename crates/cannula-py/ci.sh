#!/usr/bin/env bash
# The Python package's checks, run against the wheel a user would be handed:
#
#  1. builds the CLI (`cargo build --release -p cannula-cli`: the tests compare with its
#     --json output);
#  2. builds the abi3 wheel, once, with maturin from a build venv (`maturin build --release`);
#  3. makes a second, fresh venv and, with a PATH that has no Rust on it (the venv's bin,
#     /usr/bin and /bin only), installs the wheel, pytest and Ray into it from binary wheels
#     only (numpy comes as the wheel's dependency);
#  4. runs the pytest suite there, with that PATH: a test checks that `cargo` and `rustc`
#     are not found, another that `cannula` is the installed wheel, and the Ray test of the
#     Fig. 4 study runs on a local two-worker cluster (on 127.0.0.1, no dashboard, no usage
#     statistics) and must pass: a skipped Ray test fails this script.
#
# Runs from the repository root whatever the current directory. Needs Python >= 3.9 with
# venv, the Rust toolchain, and access to PyPI and crates.io. Exits non-zero on any failure,
# including a pytest run that collected no test (exit status 5).
#
#   CANNULA_VENV        folder for the two venvs and the wheel (default: a new temporary
#                       folder, removed at exit)
#   PYTHON              the interpreter that makes them (default: python3)
#   CANNULA_SKIP_RAY=1  do not install Ray (a quicker local run; the Ray test is then
#                       skipped, saying so). .ci/run clears it.
#   CANNULA_BUILT_JSON  cargo --message-format=json outputs of earlier builds (.ci/run sets
#                       it): building the CLI and the wheel must compile none of their
#                       packages again (.ci/build-checks.py)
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
    elapsed() {
        printf '==> %s: %d s\n' "$1" "$((SECONDS - $2))"
    }

    python="${PYTHON:-python3}"
    if [[ -n "${CANNULA_VENV:-}" ]]; then
        work="$CANNULA_VENV"
        rm -rf -- "$work"
        mkdir -p -- "$work"
    else
        work="$(mktemp -d -t cannula-py-ci.XXXXXX)"
        trap 'rm -rf -- "$work"' EXIT
    fi
    checks="$root/.ci/build-checks.py"

    # 1. The CLI.
    start=$SECONDS
    printf '\n==> cargo build --release -p cannula-cli\n'
    cargo build --release -p cannula-cli --message-format=json-render-diagnostics \
        >"$work/cli.json"
    if [[ -n "${CANNULA_BUILT_JSON:-}" ]]; then
        # shellcheck disable=SC2086  # a list of files
        "$python" "$checks" rebuilds --built ${CANNULA_BUILT_JSON} --then "$work/cli.json"
    fi
    target="${CARGO_TARGET_DIR:-$root/target}"
    export CANNULA_BIN="${CANNULA_BIN:-$target/release/cannula}"
    elapsed "CLI" "$start"

    # 2. The wheel.
    start=$SECONDS
    step "$python" -m venv "$work/build"
    step "$work/build/bin/python" -m pip install --quiet 'maturin>=1.7,<2'
    printf '\n==> maturin build --release -m crates/cannula-py/Cargo.toml --out %s\n' \
        "$work/dist"
    # Cargo's verbose output (every rustc command) goes to the log, which the check reads.
    CARGO_TERM_VERBOSE=true "$work/build/bin/maturin" build --release \
        -m crates/cannula-py/Cargo.toml --interpreter "$work/build/bin/python" \
        --out "$work/dist" 2>&1 | tee "$work/maturin.log" |
        { grep -v -E '^ +(Running|Fresh) ' || true; }
    if [[ -n "${CANNULA_BUILT_JSON:-}" ]]; then
        # shellcheck disable=SC2086  # a list of files
        "$python" "$checks" rebuilds --built ${CANNULA_BUILT_JSON} "$work/cli.json" \
            --then-log "$work/maturin.log"
    fi
    shopt -s nullglob
    wheels=("$work"/dist/*.whl)
    shopt -u nullglob
    if [[ ${#wheels[@]} -ne 1 || "${wheels[0]}" != *-cp39-abi3-*.whl ]]; then
        echo "error: expected one cp39-abi3 wheel in $work/dist, got: ${wheels[*]:-none}" >&2
        exit 1
    fi
    wheel="${wheels[0]}"
    printf '==> wheel: %s (%s bytes)\n' "$(basename -- "$wheel")" "$(stat -c %s -- "$wheel")"
    elapsed "wheel" "$start"

    # 3. A fresh venv without Rust.
    start=$SECONDS
    step "$python" -m venv "$work/test"
    norust=(env -u PYTHONPATH -u VIRTUAL_ENV PATH="$work/test/bin:/usr/bin:/bin")
    if "${norust[@]}" sh -c 'command -v cargo || command -v rustc' >/dev/null; then
        echo "error: cargo or rustc is on $work/test/bin:/usr/bin:/bin" >&2
        exit 1
    fi
    packages=("$wheel" pytest)
    if [[ "${CANNULA_SKIP_RAY:-}" != 1 ]]; then
        packages+=('ray>=2.40,<3')
    fi
    step "${norust[@]}" "$work/test/bin/python" -m pip install --quiet --only-binary :all: \
        "${packages[@]}"
    elapsed "install into the venv without Rust" "$start"

    # 4. The tests, against the installed wheel.
    start=$SECONDS
    export CANNULA_EXPECT_NO_RUST=1 RAY_USAGE_STATS_ENABLED=0 RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0
    if [[ "${CANNULA_SKIP_RAY:-}" != 1 ]]; then
        export CANNULA_REQUIRE_RAY=1
    fi
    printf '\n==> pytest crates/cannula-py/tests (PATH=%s)\n' "$work/test/bin:/usr/bin:/bin"
    status=0
    "${norust[@]}" "$work/test/bin/python" -m pytest crates/cannula-py/tests -rs \
        -p no:cacheprovider --junitxml "$work/junit.xml" || status=$?
    if [[ $status -eq 5 ]]; then
        echo "error: pytest collected no test" >&2
        exit 1
    fi
    if [[ $status -ne 0 ]]; then
        exit "$status"
    fi
    required=(test_no_rust_on_the_path test_cannula_is_the_installed_wheel)
    if [[ "${CANNULA_SKIP_RAY:-}" != 1 ]]; then
        required+=(test_ray_sweep)
    fi
    "$python" - "$work/junit.xml" "${required[@]}" <<'EOF'
import sys
import xml.etree.ElementTree as ET

cases = {c.get("name"): c for c in ET.parse(sys.argv[1]).iter("testcase")}
bad = []
for name in sys.argv[2:]:
    case = cases.get(name)
    if case is None:
        bad.append(f"{name}: did not run")
    else:
        for outcome in case:
            if outcome.tag in ("skipped", "failure", "error"):
                bad.append(f"{name}: {outcome.tag}: {outcome.get('message', '')}")
if bad:
    sys.exit("error: tests this script requires did not pass:\n  " + "\n  ".join(bad))
print(f"==> passed, as required: {', '.join(sys.argv[2:])}")
EOF
    elapsed "pytest" "$start"
    printf '\n==> Python package: all checks passed\n'
}

main "$@"
exit
