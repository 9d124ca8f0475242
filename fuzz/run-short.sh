#!/usr/bin/env bash
# A short libFuzzer run of the input parser (docs/fuzzing.md): builds fuzz/'s parse_input with
# nightly Rust and sanitizer coverage (no cargo-fuzz needed) and fuzzes for SECONDS (default
# 60) from a copy of fuzz/corpus/parse_input. Exits non-zero on a crash, which libFuzzer
# saves as crash-* in fuzz/artifacts/.
set -euo pipefail

seconds="${1:-60}"
here="$(cd -P -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)"
cd -- "$here"
target="$(rustc +nightly -vV | sed -n 's/^host: //p')"

RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing" \
    cargo +nightly build --release --target "$target" --bin parse_input

corpus="$(mktemp -d)"
trap 'rm -rf -- "$corpus"' EXIT
cp corpus/parse_input/* "$corpus"/
mkdir -p artifacts
"./target/$target/release/parse_input" "$corpus" -max_len=4096 \
    -max_total_time="$seconds" -artifact_prefix=artifacts/
