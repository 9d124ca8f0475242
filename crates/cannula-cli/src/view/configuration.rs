//! The page of one solved configuration: the backbone, each part of it drawn in the colour of
//! the outermost tube there (as a tube of its real outer diameter when the file gives
//! diameters, else as a line, thicker for outer tubes), and the tube ends marked. Under
//! `[loads]` the shape is the loaded model's, with the loads as arrows and the unloaded shape
//! faint ([`super::loads`]).

use cannula::mechanics::Equilibrium;
use cannula::Robot;
use nalgebra::Vector3;
use plotly::Plot;
use serde_json::{json, Map, Value};

use super::scene::{self, colour, columns, draw_mm, raw, Bounds, HOVER_POINT, MAX_DRAWN_POINTS};
use super::{tube_name, Page};
use crate::error::CliError;
use crate::output::{ensure_finite, fixed};

/// What a loaded configuration's page adds: traces, the points they reach (m), title lines
/// and data keys.
#[derive(Default)]
pub struct Extras {
    /// Traces drawn after the shape (plotly.js JSON).
    pub traces: Vec<Value>,
    /// Points the scene must hold (m).
    pub points: Vec<Vector3<f64>>,
    /// Lines added to the title.
    pub title: Vec<String>,
    /// Keys added to the page's data.
    pub data: Map<String, Value>,
}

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
pub fn tube_mesh<S: Equilibrium>(solution: &S, s: &[f64], od: f64, attributes: Value) -> Value {
    let rings: Vec<_> = s
        .iter()
        .map(|&si| {
            let frame = solution.frame(si);
            (
                solution.position(si),
                frame.column(0).into_owned(),
                frame.column(1).into_owned(),
            )
        })
        .collect();
    scene::tube_surface(&rings, od / 2.0, attributes)
}

/// The traces of one part: its centreline (hover: s and position) and, with a diameter, the
/// tube's surface.
fn part_traces<S: Equilibrium>(
    robot: &Robot,
    solution: &S,
    part: &Part,
    first: bool,
    plot: &mut Plot,
) {
    let tube = &robot.tubes()[part.tube];
    let label = tube_name(robot, part.tube);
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
    plot.add_trace(raw(json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": name,
        "legendgroup": group,
        "showlegend": first,
        "x": x, "y": y, "z": z,
        "line": {"width": width, "color": colour(part.tube)},
        "customdata": s.iter().map(|&v| draw_mm(v)).collect::<Vec<_>>(),
        "hovertemplate": format!("{label}<br>{HOVER_POINT}<extra></extra>"),
    })));
    if let Some(d) = od {
        plot.add_trace(raw(tube_mesh(
            solution,
            &s,
            d,
            json!({
                "name": name,
                "legendgroup": group,
                "showlegend": false,
                "color": colour(part.tube),
                "opacity": 0.45,
            }),
        )));
    }
}

/// Markers at the base and at every tube's end (s = e_i, tubes present only).
fn ends<S: Equilibrium>(robot: &Robot, extensions: &[f64], solution: &S, plot: &mut Plot) {
    let mut points = vec![Vector3::zeros()];
    let mut s = vec![0.0];
    let mut text = vec!["base (s = 0)".to_owned()];
    for (i, &e) in extensions.iter().enumerate() {
        if e > 0.0 {
            points.push(solution.position(e));
            s.push(draw_mm(e));
            text.push(format!("end of {}", tube_name(robot, i)));
        }
    }
    let (x, y, z) = columns(&points);
    plot.add_trace(raw(json!({
        "type": "scatter3d",
        "mode": "markers",
        "name": "base and tube ends",
        "x": x, "y": y, "z": z,
        "marker": {"size": 5, "symbol": "diamond", "color": "black"},
        "customdata": s,
        "hovertext": text,
        "hovertemplate": format!("%{{hovertext}}<br>{HOVER_POINT}<extra></extra>"),
    })));
}

/// The data the page states, unrounded (SI units): the keys of `cannula solve --json` (the
/// backbone at the drawn points) and the parts.
fn data<S: Equilibrium>(
    label: &str,
    robot: &Robot,
    extensions: &[f64],
    solution: &S,
    positions: &[Vector3<f64>],
    s: &[f64],
    parts: &[Part],
) -> Value {
    let tip = solution.position(solution.length());
    let tubes: Vec<Value> = extensions
        .iter()
        .enumerate()
        .map(|(i, &e)| {
            let end = (e > 0.0).then(|| {
                let p = solution.position(e);
                [p.x, p.y, p.z]
            });
            json!({
                "name": robot.tubes()[i].name,
                "extension": e,
                "end": end,
                "outer_diameter": robot.tubes()[i].outer_diameter,
            })
        })
        .collect();
    json!({
        "kind": "configuration",
        "file": label,
        "length": solution.length(),
        "tip_position": [tip.x, tip.y, tip.z],
        "backbone": {
            "s": s,
            "position": positions.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        },
        "tubes": tubes,
        "parts": parts.iter().map(|p| json!({"tube": p.tube + 1, "from": p.from, "to": p.to}))
            .collect::<Vec<_>>(),
    })
}

/// The page of a solved configuration of `robot` with tube extensions `extensions` (the
/// solution's; a tube with e ≤ 0 is not present), with `extras`. `label` names the file.
pub fn page<S: Equilibrium>(
    label: &str,
    robot: &Robot,
    extensions: &[f64],
    solution: &S,
    extras: Extras,
) -> Result<Page, CliError> {
    let count = MAX_DRAWN_POINTS;
    let mut positions = Vec::with_capacity(count);
    solution.sample_positions(count, &mut positions);
    let l = solution.length();
    let s: Vec<f64> = (0..count)
        .map(|m| cannula::geometry::sample_arc_length(l, m, count))
        .collect();
    let tip = solution.position(l);
    ensure_finite(
        &format!("{label}: the solution"),
        s.iter().chain(positions.iter().flatten()).chain(tip.iter()),
    )?;
    let parts = parts(extensions, l);
    let mut plot = Plot::new();
    let mut seen = vec![false; robot.len()];
    for part in &parts {
        part_traces(robot, solution, part, !seen[part.tube], &mut plot);
        seen[part.tube] = true;
    }
    ends(robot, extensions, solution, &mut plot);
    for t in extras.traces {
        plot.add_trace(raw(t));
    }
    let mut title = format!(
        "{} — solved shape, robot length {} mm, tip at ({}, {}, {}) mm",
        super::escape_plotly(label),
        fixed(l * 1e3, 2),
        fixed(tip.x * 1e3, 3),
        fixed(tip.y * 1e3, 3),
        fixed(tip.z * 1e3, 3)
    );
    for line in &extras.title {
        title.push_str("<br>");
        title.push_str(line);
    }
    let mut bounds = Bounds::new();
    bounds.extend(&positions);
    bounds.extend(&extras.points);
    plot.set_layout(scene::layout(&bounds, &tip));
    plot.set_configuration(
        plotly::Configuration::new()
            .display_logo(false)
            .responsive(true),
    );
    let mut data = data(label, robot, extensions, solution, &positions, &s, &parts);
    for (k, v) in extras.data {
        data[k] = v;
    }
    Ok(Page {
        title: format!("{label}: configuration — cannula view"),
        heading: title,
        plot,
        layout: Value::Null,
        panels: None,
        data,
        player: None,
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
