#!/usr/bin/env bash
# CI for `cannula view`: installs Debian's `chromium` when it is missing, then runs the view
# tests (crates/cannula-cli/tests/cli_view.rs) with the browser required, so that the
# headless-Chromium test runs and cannot skip.
#
#   bash crates/cannula-cli/ci-view.sh            # install if missing, run the view tests
#   bash crates/cannula-cli/ci-view.sh --install  # only install (before `cargo test --workspace`)
#
# Needs root (CI runs as root) and Debian's package archive. Idempotent: the install is
# skipped when `chromium` is already on PATH. Timings on the project's 2-core machine are in
# docs/view.md ("CI").
#
# Outside this script the browser test fails when `chromium` is missing, unless
# CANNULA_SKIP_BROWSER_TESTS=1 says to skip it (it then prints SKIPPED and why); this script
# clears that variable. CANNULA_CHROMIUM names another browser binary (default: chromium).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
browser="${CANNULA_CHROMIUM:-chromium}"

install_chromium() {
    if command -v "$browser" >/dev/null 2>&1; then
        printf '==> %s is installed: %s\n' "$browser" "$("$browser" --version 2>/dev/null)"
        return
    fi
    if [ "$(id -u)" -ne 0 ]; then
        printf 'ci-view.sh: %s is not installed and this is not root: run as root, or\n' \
            "$browser" >&2
        printf '  apt-get update && apt-get install -y chromium\n' >&2
        exit 1
    fi
    printf '==> installing Debian chromium (for the cannula view browser test)\n'
    local start=$SECONDS
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q chromium
    printf '==> chromium installed in %d s: %s\n' "$((SECONDS - start))" \
        "$(chromium --version 2>/dev/null)"
}

install_chromium
if [ "${1:-}" = "--install" ]; then
    exit 0
fi

unset CANNULA_SKIP_BROWSER_TESTS
cd "$root"
start=$SECONDS
cargo test --release -p cannula-cli --test cli_view
printf '==> cannula view tests: %d s\n' "$((SECONDS - start))"
