//! The page of one solved configuration: the backbone, each part of it drawn in the colour of
//! the outermost tube there (as a tube of its real outer diameter when the file gives
//! diameters, else as a line, thicker for outer tubes), and the tube ends marked.

use cannula::io::InputFile;
use cannula::{Backbone, Solution};
use nalgebra::Vector3;
use plotly::common::{HoverInfo, Line, Marker, MarkerSymbol, Mode};
use plotly::{Mesh3D, Plot, Scatter3D};
use serde_json::{json, Value};

use super::scene::{self, colour, columns, draw_mm, Bounds, HOVER_POINT, MAX_DRAWN_POINTS};
use super::Page;
use crate::commands::tube_label;
use crate::error::CliError;
use crate::output::{ensure_finite, fixed};

/// Vertices around each ring of a tube's surface.
const AROUND: usize = 16;

/// A part of the backbone, from `from` to `to` (m), where tube `tube` (0-based) is the
/// outermost one present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Part {
    /// The tube (0-based, innermost first).
    pub tube: usize,
    /// Start arc length (m).
    pub from: f64,
    /// End arc length (m).
    pub to: f64,
}

/// The parts of [0, L] by outermost tube present: tube i is present on 0 ≤ s ≤ e_i, so the
/// backbone splits at the extensions, and on each piece the tube of highest index that
/// reaches its end is outermost. Neighbouring pieces of the same tube are merged.
pub fn parts(extensions: &[f64], length: f64) -> Vec<Part> {
    let mut cuts: Vec<f64> = extensions
        .iter()
        .copied()
        .filter(|&e| e > 0.0 && e < length)
        .collect();
    cuts.push(length);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    let mut out: Vec<Part> = Vec::new();
    let mut from = 0.0;
    for &to in &cuts {
        let Some(tube) = (0..extensions.len()).rev().find(|&i| extensions[i] >= to) else {
            continue;
        };
        match out.last_mut() {
            Some(p) if p.tube == tube => p.to = to,
            _ => out.push(Part { tube, from, to }),
        }
        from = to;
    }
    out
}

/// `n` evenly spaced arc lengths from `a` to `b`, ends included.
fn spaced(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            if i + 1 == n {
                b
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// The surface of a tube of outer diameter `od` around the backbone at arc lengths `s`:
/// rings in the backbone's frame (x, y axes of R(s)), joined by triangles.
fn tube_mesh(solution: &Solution, s: &[f64], od: f64) -> Box<Mesh3D<f64, f64, f64>> {
    let r = od / 2.0;
    let mut vertices = Vec::with_capacity(s.len() * AROUND);
    for &si in s {
        let (p, frame) = solution.pose(si);
        let (ex, ey) = (frame.column(0).into_owned(), frame.column(1).into_owned());
        for a in 0..AROUND {
            let phi = std::f64::consts::TAU * a as f64 / AROUND as f64;
            vertices.push(p + (ex * phi.cos() + ey * phi.sin()) * r);
        }
    }
    let (mut i, mut j, mut k) = (Vec::new(), Vec::new(), Vec::new());
    for ring in 0..s.len().saturating_sub(1) {
        for a in 0..AROUND {
            let (v0, v1) = (ring * AROUND + a, ring * AROUND + (a + 1) % AROUND);
            let (w0, w1) = (v0 + AROUND, v1 + AROUND);
            i.extend([v0, v1]);
            j.extend([v1, w1]);
            k.extend([w0, w0]);
        }
    }
    let (x, y, z) = columns(&vertices);
    Mesh3D::new(x, y, z, Some(i), Some(j), Some(k))
}

/// The traces of one part: its centreline (hover: s and position) and, with a diameter, the
/// tube's surface.
fn part_traces(file: &InputFile, solution: &Solution, part: &Part, first: bool, plot: &mut Plot) {
    let tube = &file.robot.tubes()[part.tube];
    let label = tube_label(file, part.tube);
    let n = ((MAX_DRAWN_POINTS as f64 * (part.to - part.from) / solution.length()).ceil() as usize)
        .max(2);
    let s = spaced(part.from, part.to, n);
    let points: Vec<Vector3<f64>> = s.iter().map(|&si| solution.position(si)).collect();
    let (x, y, z) = columns(&points);
    let od = tube.outer_diameter.filter(|d| *d > 0.0);
    let name = match od {
        Some(d) => format!("{label}, outer diameter {} mm", fixed(d * 1e3, 3)),
        None => label.clone(),
    };
    let width = match od {
        Some(_) => 3.0,
        None => 5.0 + 4.0 * part.tube as f64,
    };
    let group = format!("tube{}", part.tube);
    plot.add_trace(
        Scatter3D::new(x, y, z)
            .name(name.clone())
            .legend_group(group.clone())
            .show_legend(first)
            .mode(Mode::Lines)
            .line(Line::new().width(width).color(colour(part.tube)))
            .custom_data(s.iter().map(|&v| draw_mm(v)).collect::<Vec<_>>())
            .hover_template(format!("{label}<br>{HOVER_POINT}<extra></extra>")),
    );
    if let Some(d) = od {
        plot.add_trace(
            tube_mesh(solution, &s, d)
                .name(name)
                .legend_group(group)
                .show_legend(false)
                .color(colour(part.tube))
                .opacity(0.45)
                .hover_info(HoverInfo::Skip),
        );
    }
}

/// Markers at the base and at every tube's end (s = e_i, tubes present only).
fn ends(file: &InputFile, solution: &Solution, plot: &mut Plot) {
    let mut points = vec![Vector3::zeros()];
    let mut s = vec![0.0];
    let mut text = vec!["base (s = 0)".to_owned()];
    for (i, &e) in solution.extensions().iter().enumerate() {
        if e > 0.0 {
            points.push(solution.position(e));
            s.push(draw_mm(e));
            text.push(format!("end of {}", tube_label(file, i)));
        }
    }
    let (x, y, z) = columns(&points);
    plot.add_trace(
        Scatter3D::new(x, y, z)
            .name("base and tube ends")
            .mode(Mode::Markers)
            .marker(
                Marker::new()
                    .size(5)
                    .symbol(MarkerSymbol::Diamond)
                    .color("black"),
            )
            .custom_data(s)
            .hover_text_array(text)
            .hover_template(format!("%{{hovertext}}<br>{HOVER_POINT}<extra></extra>")),
    );
}

/// The data the page states, unrounded (SI units): the keys of `cannula solve --json` (the
/// backbone at the drawn points) and the parts.
fn data(label: &str, file: &InputFile, solution: &Solution, b: &Backbone, parts: &[Part]) -> Value {
    let tip = solution.tip_position();
    let tubes: Vec<Value> = solution
        .extensions()
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            let end = (e > 0.0).then(|| {
                let p = solution.position(e);
                [p.x, p.y, p.z]
            });
            json!({
                "name": file.robot.tubes()[i].name,
                "extension": e,
                "end": end,
                "outer_diameter": file.robot.tubes()[i].outer_diameter,
            })
        })
        .collect();
    json!({
        "kind": "configuration",
        "file": label,
        "length": solution.length(),
        "tip_position": [tip.x, tip.y, tip.z],
        "backbone": {
            "s": b.s,
            "position": b.position.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        },
        "tubes": tubes,
        "parts": parts.iter().map(|p| json!({"tube": p.tube + 1, "from": p.from, "to": p.to}))
            .collect::<Vec<_>>(),
    })
}

/// The page of a solved configuration of `file`. `label` names the file.
pub fn page(label: &str, file: &InputFile, solution: &Solution) -> Result<Page, CliError> {
    let b = solution.sample(MAX_DRAWN_POINTS);
    let tip = solution.tip_position();
    ensure_finite(
        &format!("{label}: the solution"),
        b.s.iter()
            .chain(b.position.iter().flatten())
            .chain(tip.iter()),
    )?;
    let parts = parts(&solution.extensions(), solution.length());
    let mut plot = Plot::new();
    let mut seen = vec![false; file.robot.len()];
    for part in &parts {
        part_traces(file, solution, part, !seen[part.tube], &mut plot);
        seen[part.tube] = true;
    }
    ends(file, solution, &mut plot);
    let title = format!(
        "{} — solved shape, robot length {} mm, tip at ({}, {}, {}) mm",
        super::escape_plotly(label),
        fixed(solution.length() * 1e3, 2),
        fixed(tip.x * 1e3, 3),
        fixed(tip.y * 1e3, 3),
        fixed(tip.z * 1e3, 3)
    );
    let mut bounds = Bounds::new();
    bounds.extend(&b.position);
    plot.set_layout(scene::layout(&title, &bounds, &tip));
    plot.set_configuration(
        plotly::Configuration::new()
            .display_logo(false)
            .responsive(true),
    );
    Ok(Page {
        title: format!("{label}: configuration — cannula view"),
        plot,
        data: data(label, file, solution, &b, &parts),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_follow_the_outermost_tube() {
        let p = |tube, from, to| Part { tube, from, to };
        // Telescoping: outer tubes stop first.
        assert_eq!(
            parts(&[0.15, 0.10, 0.05], 0.15),
            vec![p(2, 0.0, 0.05), p(1, 0.05, 0.10), p(0, 0.10, 0.15)]
        );
        // Equal extensions: the outer tube covers everything.
        assert_eq!(parts(&[0.1, 0.1], 0.1), vec![p(1, 0.0, 0.1)]);
        // An inner tube retracted inside the outer one is hidden; one not present is skipped.
        assert_eq!(parts(&[0.05, 0.12, -0.01], 0.12), vec![p(1, 0.0, 0.12)]);
        // The outer tube longer than the middle one, which is longer than the inner one.
        assert_eq!(
            parts(&[0.02, 0.06, 0.04], 0.06),
            vec![p(2, 0.0, 0.04), p(1, 0.04, 0.06)]
        );
    }
}
