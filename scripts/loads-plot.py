#!/usr/bin/env python3
"""docs/loads.svg: the follow-the-leader error E of eq. 14 against a tissue-like tip force and
against gravity, for the paper's pair (160°) and exact-FTL deployments.

Every number comes from `cannula sweep --json` (the loaded model, each deployment's steps
warm-started, E by the exact branch and bound); this script only writes the input files and
draws the lines. Standard library only.

    cargo build --release -p cannula-cli
    python3 scripts/loads-plot.py [path/to/cannula]    # writes docs/loads.svg and docs/loads.csv
"""
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CANNULA = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "cannula")

# The paper's tubes with a nitinol cross-section of EI = 1 N·m² and nitinol's density.
TUBE = """[[tubes]]
name = "{name}"
length = 0.30
curvature = {kappa}
torsion = {tau}
bending_stiffness = 1.0
torsional_stiffness = 0.7692307692307692
outer_diameter = {od}
inner_diameter = {id}
density = 6450.0
"""


def pair(kappa_in, kappa_out, tau, angle, waypoints):
    text = TUBE.format(name="inner", kappa=kappa_in, tau=tau, od=0.00512, id=0.00410)
    text += "\n" + TUBE.format(name="outer", kappa=kappa_out, tau=tau, od=0.00582, id=0.00520)
    text += "\n[deployment]\nsteps = 200\nsamples = 1000\n"
    for t, e1, e2 in waypoints:
        text += (
            f"\n[[deployment.waypoints]]\nt = {t}\nextension = [{e1}, {e2}]\n"
            f"rotation = [0.0, {angle}]\n"
        )
    return text


TOGETHER = [(0.0, 0.0, 0.0), (1.0, 0.1, 0.1)]
CASES = [
    ("paper pair, 160° (not exact)", pair(12.0, 12.0, 0.0, 2.792526803190927, TOGETHER)),
    ("paper pair aligned, 0° (exact)", pair(12.0, 12.0, 0.0, 0.0, TOGETHER)),
    (
        "helical pair, Sec. V.E sequence (exact)",
        pair(10.0, 8.0, 5.0, 0.0, [(0.0, 0.0, 0.0), (0.5, 0.06, 0.06), (1.0, 0.12, 0.06)]),
    ),
]
SWEEPS = [
    ("loads.tip_force[2]", 0.0, 0.5, "lateral tip force F_y (N)"),
    ("loads.gravity[2]", 0.0, -9.81, "gravity g_y (m/s²)"),
]
COUNT = 11
COLORS = ["#1f77b4", "#d62728", "#2ca02c"]


def sweep(path, param, lo, hi, out):
    r = subprocess.run(
        [CANNULA, "sweep", path, "--param", param, "--from", str(lo), "--to", str(hi),
         "--count", str(COUNT), "--out", out, "--json"],
        capture_output=True, text=True, check=True,
    )
    v = json.loads(r.stdout)
    return v["values"], v["ftl_error"]


def main():
    data = {}
    with tempfile.TemporaryDirectory() as tmp:
        for c, (name, text) in enumerate(CASES):
            path = os.path.join(tmp, f"case{c}.toml")
            with open(path, "w") as f:
                f.write(text)
            for s, (param, lo, hi, _) in enumerate(SWEEPS):
                data[(c, s)] = sweep(path, param, lo, hi, os.path.join(tmp, f"out{c}{s}"))
    with open(os.path.join(ROOT, "docs", "loads.csv"), "w") as f:
        f.write("case,parameter,value,ftl_error\n")
        for (c, s), (xs, es) in sorted(data.items()):
            for x, e in zip(xs, es):
                f.write(f"\"{CASES[c][0]}\",{SWEEPS[s][0]},{x!r},{e!r}\n")
    write_svg(data, os.path.join(ROOT, "docs", "loads.svg"))


def write_svg(data, out):
    w, h, panel_w = 1000, 480, 420
    lo_exp, hi_exp = -10, -1
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
        f'font-family="DejaVu Sans, sans-serif" font-size="12">',
        f'<rect width="{w}" height="{h}" fill="white"/>',
        f'<text x="{w / 2}" y="22" text-anchor="middle" font-size="15">Follow-the-leader '
        f"error E (eq. 14) under load, 200 steps × 1000 samples</text>",
    ]
    for s, (param, lo, hi, label) in enumerate(SWEEPS):
        x0, y0, pw, ph = 70 + s * (panel_w + 80), 50, panel_w, 300

        def px(x):
            return x0 + pw * (x - lo) / (hi - lo)

        def py(e):
            e = max(e, 10.0**lo_exp)
            return y0 + ph * (hi_exp - math.log10(e)) / (hi_exp - lo_exp)

        parts.append(f'<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        for k in range(lo_exp, hi_exp + 1):
            y = py(10.0**k)
            parts.append(f'<line x1="{x0}" x2="{x0 + pw}" y1="{y}" y2="{y}" stroke="#ddd"/>')
            parts.append(f'<text x="{x0 - 6}" y="{y + 4}" text-anchor="end">1e{k}</text>')
        for i in range(6):
            x = lo + (hi - lo) * i / 5
            parts.append(f'<text x="{px(x)}" y="{y0 + ph + 16}" text-anchor="middle">{x:g}</text>')
        parts.append(f'<text x="{x0 + pw / 2}" y="{y0 + ph + 36}" text-anchor="middle">{label}</text>')
        parts.append(
            f'<text x="{x0 - 50}" y="{y0 + ph / 2}" text-anchor="middle" '
            f'transform="rotate(-90 {x0 - 50} {y0 + ph / 2})">E (m), log scale; ≤ 1e{lo_exp} drawn at 1e{lo_exp}</text>'
        )
        for c in range(len(CASES)):
            xs, es = data[(c, s)]
            pts = " ".join(f"{px(x):.1f},{py(e):.1f}" for x, e in zip(xs, es))
            parts.append(f'<polyline points="{pts}" fill="none" stroke="{COLORS[c]}" stroke-width="2"/>')
            for x, e in zip(xs, es):
                parts.append(f'<circle cx="{px(x):.1f}" cy="{py(e):.1f}" r="3" fill="{COLORS[c]}"/>')
    for c, (name, _) in enumerate(CASES):
        y = h - 20 - 16 * (len(CASES) - 1 - c)
        x = 90
        parts.append(f'<line x1="{x}" x2="{x + 24}" y1="{y - 4}" y2="{y - 4}" stroke="{COLORS[c]}" stroke-width="2"/>')
        parts.append(f'<text x="{x + 30}" y="{y}">{name}</text>')
    parts.append("</svg>")
    with open(out, "w") as f:
        f.write("\n".join(parts) + "\n")


if __name__ == "__main__":
    main()
