#!/usr/bin/env bash
# Installs Debian's `chromium` for the headless-browser test of `cannula view`
# (crates/cannula-cli/tests/cli_view.rs, `headless_chromium_draws_the_pages`), which is skipped,
# with a printed reason, when `chromium` is not on PATH. Idempotent: does nothing when chromium
# is already installed. Needs root (CI runs as root) and Debian's package archive.
# Measured: about 35 s on the project's 2-core machine (apt-get update + 115 packages).
set -euo pipefail

if command -v chromium >/dev/null 2>&1; then
    printf '==> chromium: %s\n' "$(chromium --version 2>/dev/null)"
    exit 0
fi
printf '==> installing chromium (for the cannula view test)\n'
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q chromium
printf '==> chromium: %s\n' "$(chromium --version 2>/dev/null)"
