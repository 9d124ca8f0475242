#!/usr/bin/env python3
"""Checks that the workspace builds each dependency once (run by .ci/run).

    build-checks.py duplicates
        fails when `cargo tree -d -e normal --workspace` shows a crate at two versions (one
        crate built for the host and the target at the same version is not a duplicate),
        but for the pairs in ALLOWED_DUPLICATES, which say why.

    build-checks.py rebuilds --built A.json [B.json ...] (--then C.json | --then-log C.log)
        fails when the later build compiled again a crate that an earlier one had built
        for the same use: for the target (the program's code) or for the host (proc
        macros, build scripts and their dependencies, which release builds compile at
        opt-level 0). A crate compiled again with other features, or unchanged because
        the environment differs, is the same crate built twice; its first build for the
        other use is not. A.json, B.json, C.json: the standard output of cargo with
        `--message-format=json-render-diagnostics` (C.json: a compiler artifact that is not
        `fresh`; test harnesses, examples and benches, which only `cargo test` builds, are
        new, not again). C.log: the verbose output (CARGO_TERM_VERBOSE=true) of a build that
        cannot give JSON (maturin): its `Running `rustc --crate-name ...`` lines.

Exit status 0 when the check holds, 1 (with the offending crates on stderr) when it does not.
"""

import argparse
import json
import re
import subprocess
import sys

# name -> why two major versions of it are in the normal graph.
ALLOWED_DUPLICATES = {
    "rand": "cmaes 0.2.2 (study::optimize; its last release) is on rand 0.8, plotly 0.14 "
    "(`cannula view`) on rand 0.10; plotly 0.12, the last on rand 0.8, would bring more "
    "crates than it removes",
    "rand_core": "with rand",
    "bitflags": "png 0.17 (image 0.24, which plotters-bitmap 0.3 requires) is on bitflags 1, "
    "rustix 1 (cannula-cli's output paths) on bitflags 2",
}

NEW_UNIT_KINDS = {"test", "bench", "example"}


def duplicates():
    out = subprocess.run(
        ["cargo", "tree", "-d", "-e", "normal", "--workspace", "--depth", "0", "--locked"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    versions = {}
    for line in out.splitlines():
        m = re.match(r"(\S+) v(\S+)", line)
        if m:
            versions.setdefault(m.group(1), set()).add(m.group(2))
    bad = {n: v for n, v in versions.items() if len(v) > 1 and n not in ALLOWED_DUPLICATES}
    for name, vs in sorted(versions.items()):
        if len(vs) > 1 and name in ALLOWED_DUPLICATES:
            print(f"allowed: {name} {', '.join(sorted(vs))}: {ALLOWED_DUPLICATES[name]}")
    if bad:
        for name, vs in sorted(bad.items()):
            print(f"error: two versions of {name} in the build: {', '.join(sorted(vs))}",
                  file=sys.stderr)
        print("(`cargo tree -e normal --workspace -i NAME@VERSION` says who needs each)",
              file=sys.stderr)
        return 1
    print("no other crate is in the build at two versions")
    return 0


def package(package_id):
    """(name, version) of a cargo package id, old ("name 1.0 (source)") or new
    ("source#name@1.0", "path+file:///x/name#1.0") format."""
    if " " in package_id:
        name, version = package_id.split(" ")[:2]
        return name, version
    source, _, tail = package_id.rpartition("#")
    if "@" in tail:
        name, version = tail.rsplit("@", 1)
    else:
        name, version = source.rstrip("/").rsplit("/", 1)[-1], tail
    return name, version


def use(opt_level):
    """What a release build compiles a unit for: at opt-level 0 for the host, else for
    the target (Cargo.toml lowers some to 1, none to 0)."""
    return "host" if str(opt_level) == "0" else "target"


def artifacts(path):
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.strip()
            if not line.startswith("{"):
                continue
            msg = json.loads(line)
            if msg.get("reason") == "compiler-artifact":
                yield msg


def is_new_unit(msg):
    return msg["profile"]["test"] or NEW_UNIT_KINDS & set(msg["target"]["kind"])


def unit(msg):
    name, version = package(msg["package_id"])
    return name.replace("-", "_"), version, use(msg["profile"]["opt_level"])


RUSTC = re.compile(r"Running `.*?rustc --crate-name (\S+) (?:--edition=\S+ )?(\S+\.rs)")


def compiled_in_log(path):
    """(crate, version, use) of each rustc run in a verbose cargo log; version "" for
    the workspace's own crates, whose source path has none."""
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            m = RUSTC.search(line)
            if not m:
                continue
            opt = re.search(r"-C opt-level=(\S+)", line)
            src = re.search(r"/([A-Za-z0-9_.-]+?)-(\d+\.\d+\.\d+[^/]*)/", m.group(2))
            if src:
                name, version = src.group(1), src.group(2)
            else:
                name, version = m.group(1), ""
            yield name.replace("-", "_"), version, use(opt.group(1) if opt else 0)


def rebuilds(built, then, then_log):
    before, members = set(), set()
    for path in built:
        for a in artifacts(path):
            if not is_new_unit(a):
                before.add(unit(a))
                if a["package_id"].startswith("path+"):
                    members.add(unit(a)[0])
    if not before:
        print(f"error: no compiler artifact in {', '.join(built)}", file=sys.stderr)
        return 1
    again = set()
    if then:
        for a in artifacts(then):
            if not a["fresh"] and not is_new_unit(a) and unit(a) in before:
                again.add(unit(a) + ("/".join(a["target"]["kind"]) + " " + a["target"]["name"],))
        source = then
    else:
        runs = 0
        for name, version, how in compiled_in_log(then_log):
            runs += 1
            if (name, version, how) in before or (not version and name in members):
                again.add((name, version or "(workspace)", how, "rustc"))
        if not runs and not re.search(r"\bFresh\b", open(then_log, errors="replace").read()):
            print(f"error: {then_log} has no `Running rustc` nor `Fresh` line: not a "
                  "verbose cargo log", file=sys.stderr)
            return 1
        source = then_log
    if again:
        for name, version, how, what in sorted(again):
            print(f"error: {source} compiled {name} {version} ({what}, for the {how}) again",
                  file=sys.stderr)
        print("(features or the environment differ between the builds: see "
              "crates/workspace-hack/Cargo.toml)", file=sys.stderr)
        return 1
    print(f"{source}: nothing of the {len(before)} crates built before was compiled again")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("duplicates")
    r = sub.add_parser("rebuilds")
    r.add_argument("--built", nargs="+", required=True)
    g = r.add_mutually_exclusive_group(required=True)
    g.add_argument("--then")
    g.add_argument("--then-log")
    args = parser.parse_args()
    if args.command == "duplicates":
        return duplicates()
    return rebuilds(args.built, args.then, args.then_log)


if __name__ == "__main__":
    sys.exit(main())
