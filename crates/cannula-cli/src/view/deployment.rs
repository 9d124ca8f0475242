//! The page of a deployment: every shape on a time slider with a play button, the tip's path,
//! the current shape coloured by its deviation d_k(s) from the earlier shapes
//! ([`cannula::ftl::deviation_along`], eq. 14 along s), the worst pair of eq. 14 marked, E
//! with the exact-FTL verdict in the title, and beside it each tube's extension and rotation
//! against t ([`super::joints`]).
//!
//! The other deployment pages (a design, an optimised deployment, a deployment under loads)
//! are this page with [`Extras`]: more traces, animated or not, title lines and data.

use cannula::ftl::{deviation_along, FtlReport};
use cannula::geometry::sample_arc_length;
use cannula::mechanics::Equilibrium;
use cannula::{Deployment, Robot};
use nalgebra::Vector3;
use plotly::Plot;
use serde_json::{json, Map, Value};

use super::scene::{self, columns, draw_mm, draw_small_mm, frame_mm, raw, Bounds, HOVER_POINT};
use super::{joints, Page, Player};
use crate::error::CliError;
use crate::output::{ensure_finite, fixed, reading_length};

/// Most points drawn per shape of a deployment: every frame carries its shape, so they are
/// decimated for drawing to this many evenly spaced arc lengths (the numbers the page states
/// are not).
pub const FRAME_POINTS: usize = 101;

/// Ghost shapes drawn in grey behind the current one (evenly spread over the steps).
const GHOSTS: usize = 20;

/// The smallest top of the colour scale (m): a deployment that follows the leader to the
/// solver's accuracy (d ~ 1e-10 m) is drawn uniformly at the bottom of the scale.
const COLOUR_FLOOR: f64 = 1e-6;

/// An animated trace: the trace (plotly.js JSON) and its update at every step (see
/// [`Player`]).
pub type Animated = (Value, Vec<Value>);

/// What a kind of deployment page adds to the plain one.
#[derive(Default)]
pub struct Extras {
    /// The page's kind, `data.kind` (default `"deployment"`).
    pub kind: Option<&'static str>,
    /// Lines added to the title (plotly label text, escaped).
    pub title: Vec<String>,
    /// Traces drawn under the animated ones (plotly.js JSON).
    pub traces: Vec<Value>,
    /// Animated traces: the trace and its update at every step (see [`Player`]).
    pub animated: Vec<Animated>,
    /// Points the scene must hold (m).
    pub points: Vec<Vector3<f64>>,
    /// Keys added to the page's data.
    pub data: Map<String, Value>,
}

/// A shape as drawn: its arc lengths and positions at the drawn points.
pub struct Drawn {
    /// Arc lengths (m).
    pub s: Vec<f64>,
    /// Positions (m).
    pub position: Vec<Vector3<f64>>,
}

/// Shape `shape` at `points` evenly spaced arc lengths (the samples of eq. 14's sampler).
pub fn drawn<S: Equilibrium>(shape: &S, points: usize) -> Drawn {
    let mut position = Vec::with_capacity(points);
    shape.sample_positions(points, &mut position);
    let l = shape.length();
    Drawn {
        s: (0..points)
            .map(|m| sample_arc_length(l, m, points))
            .collect(),
        position,
    }
}

/// Points drawn per shape of a deployment of `samples` samples.
pub fn frame_points(samples: usize) -> usize {
    samples.clamp(2, FRAME_POINTS)
}

/// The frame update of a line: its coordinates (mm, to 1 µm) and its length (for the arc
/// lengths of the hover read-out).
pub fn line_frame(d: &Drawn) -> Value {
    let col = |a: usize| -> Vec<f64> { d.position.iter().map(|p| frame_mm(p[a])).collect() };
    let l = d.s.last().copied().unwrap_or(0.0);
    json!({"x": col(0), "y": col(1), "z": col(2), "L": frame_mm(l)})
}

fn verdict<S>(report: &FtlReport<S>) -> &'static str {
    if report.exact.possible {
        "yes"
    } else {
        "no"
    }
}

/// The title: E, where it is reached and the exact-FTL verdict with its reason.
fn title<S>(label: &str, report: &FtlReport<S>, extra: &[String]) -> String {
    let e = &report.error;
    let worst = match e.worst {
        Some(w) => format!(
            ", between t1 = {} and t2 = {} at s = {} mm",
            fixed(w.t1, 4),
            fixed(w.t2, 4),
            fixed(w.s * 1e3, 2)
        ),
        None => String::new(),
    };
    let mut t = format!(
        "{} — follow-the-leader error E = {} (eq. 14){worst}<br>exact follow-the-leader \
         (Sec. IV–V): {}",
        super::escape_plotly(label),
        reading_length(e.value),
        verdict(report),
    );
    for line in extra {
        t.push_str("<br>");
        t.push_str(line);
    }
    t.push_str(&format!(
        "<br><span style=\"font-size: 12px\"><i>{}</i></span>",
        super::escape_plotly(&report.exact.reason)
    ));
    t
}

/// The current shape: a line coloured by d(s), with its colour bar; its points come with
/// the frames.
fn current_shape(top: f64) -> Value {
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": "current shape",
        "x": [], "y": [], "z": [],
        "line": {
            "width": 8,
            "color": [],
            "colorscale": "Viridis",
            "cmin": 0.0,
            "cmax": draw_small_mm(top),
            "showscale": true,
            "colorbar": {
                "title": {"text": "d(s) from earlier shapes (mm)", "side": "right"},
                "x": 1.0, "xanchor": "left", "len": 0.6, "y": 0.5, "thickness": 14,
            },
        },
        "hovertemplate": "t = %{meta:.4f}<br>s = %{customdata[0]:.2f} mm<br>x = %{x:.3f} mm<br>\
                          y = %{y:.3f} mm<br>z = %{z:.3f} mm<br>d = %{customdata[1]:.4g} mm\
                          <extra></extra>",
    })
}

fn current_frame(d: &Drawn, deviation: &[f64], t: f64, dk: f64) -> Value {
    let mut f = line_frame(d);
    f["c"] = json!(deviation
        .iter()
        .map(|&v| draw_small_mm(v))
        .collect::<Vec<_>>());
    f["name"] = json!(format!(
        "shape at t = {}, d(t) = {}",
        fixed(t, 4),
        reading_length(dk)
    ));
    f["meta"] = json!(t);
    f
}

fn tip_marker() -> Value {
    json!({
        "type": "scatter3d",
        "mode": "markers",
        "name": "tip",
        "x": [], "y": [], "z": [],
        "marker": {"size": 6, "color": "black"},
        "hovertemplate": "tip at t = %{meta:.4f}<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>\
                          z = %{z:.3f} mm<extra></extra>",
    })
}

fn tip_frame(tip: &Vector3<f64>, t: f64) -> Value {
    json!({
        "x": [frame_mm(tip.x)], "y": [frame_mm(tip.y)], "z": [frame_mm(tip.z)],
        "name": format!("tip at t = {}", fixed(t, 4)),
        "meta": t,
    })
}

/// The path of the tips of `shapes`, dotted.
pub fn tip_path<S: Equilibrium>(shapes: &[S], times: &[f64], name: &str, colour: &str) -> Value {
    let tips: Vec<Vector3<f64>> = shapes.iter().map(|s| s.position(s.length())).collect();
    let (x, y, z) = columns(&tips);
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": name,
        "x": x, "y": y, "z": z,
        "line": {"width": 4, "color": colour, "dash": "dot"},
        "customdata": times,
        "hovertemplate": format!("{name}<br>t = %{{customdata:.4f}}<br>x = %{{x:.3f}} mm<br>\
                                  y = %{{y:.3f}} mm<br>z = %{{z:.3f}} mm<extra></extra>"),
    })
}

/// Grey shapes at about [`GHOSTS`] times, the last one included, as one trace.
fn ghosts(shapes: &[Drawn], times: &[f64]) -> Value {
    let n = times.len();
    let every = n.div_ceil(GHOSTS).max(1);
    let mut picks: Vec<usize> = (0..n).rev().step_by(every).collect();
    picks.reverse();
    let lines: Vec<Vec<Vector3<f64>>> = picks.iter().map(|&k| shapes[k].position.clone()).collect();
    let [x, y, z] = scene::gapped(&lines);
    let mut custom: Vec<Value> = Vec::new();
    for (i, &k) in picks.iter().enumerate() {
        if i > 0 {
            custom.push(Value::Null);
        }
        custom.extend(shapes[k].s.iter().map(|&s| json!([frame_mm(s), times[k]])));
    }
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": format!("shapes every {every} steps"),
        "x": x, "y": y, "z": z,
        "connectgaps": false,
        "line": {"width": 2, "color": "rgb(185, 185, 185)"},
        "customdata": custom,
        "hovertemplate": "shape at t = %{customdata[1]:.4f}<br>s = %{customdata[0]:.2f} mm<br>\
                          x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>z = %{z:.3f} mm<extra></extra>",
    })
}

fn shape_line(d: &Drawn, name: String, colour: &str, dash: &str, t: f64) -> Value {
    let (x, y, z) = columns(&d.position);
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": name,
        "legendgroup": "worst",
        "x": x, "y": y, "z": z,
        "line": {"width": 3, "color": colour, "dash": dash},
        "customdata": d.s.iter().map(|&s| draw_mm(s)).collect::<Vec<_>>(),
        "hovertemplate": format!("shape at t = {}<br>{HOVER_POINT}<extra></extra>", fixed(t, 4)),
    })
}

/// The worst pair: its two shapes, dashed, and the segment of length E between them.
fn worst_pair<S: Equilibrium>(report: &FtlReport<S>, shapes: &[Drawn]) -> Vec<Value> {
    let Some(w) = report.error.worst else {
        return Vec::new();
    };
    let sols = &report.run.solutions;
    let mut out = Vec::new();
    for (k, t, name, colour) in [
        (w.k1, w.t1, "t1", "rgb(255, 127, 14)"),
        (w.k2, w.t2, "t2", "rgb(214, 39, 40)"),
    ] {
        out.push(shape_line(
            &shapes[k],
            format!("worst pair: shape at {name} = {}", fixed(t, 4)),
            colour,
            "dash",
            t,
        ));
    }
    let ends = [sols[w.k1].position(w.s), sols[w.k2].position(w.s)];
    let (x, y, z) = columns(&ends);
    let s = draw_mm(w.s);
    out.push(json!({
        "type": "scatter3d",
        "mode": "lines+markers",
        "name": format!("E = {} at s = {} mm", reading_length(report.error.value), fixed(w.s * 1e3, 2)),
        "legendgroup": "worst",
        "x": x, "y": y, "z": z,
        "line": {"width": 6, "color": "rgb(214, 39, 40)"},
        "marker": {"size": 5, "symbol": "diamond", "color": "rgb(214, 39, 40)"},
        "customdata": [s, s],
        "hovertemplate": format!(
            "worst pair of eq. 14: E = {}<br>{HOVER_POINT}<extra></extra>",
            reading_length(report.error.value)
        ),
    }));
    out
}

/// The data the page states, unrounded (SI units): the keys of `cannula ftl --json` and the
/// last frame as drawn.
fn data<S>(
    label: &str,
    deployment: &Deployment,
    report: &FtlReport<S>,
    last: &Drawn,
    deviation: &[f64],
    kind: &str,
) -> Value {
    let e = &report.error;
    let worst = e
        .worst
        .map(|w| json!({"t1": w.t1, "t2": w.t2, "s": w.s, "step1": w.k1 + 1, "step2": w.k2 + 1}));
    json!({
        "kind": kind,
        "file": label,
        "ftl_error": e.value,
        "worst": worst,
        "exact": {"possible": report.exact.possible, "reason": report.exact.reason},
        "bifurcation_parameter": report.exact.bifurcation_parameter,
        "steps": deployment.steps,
        "samples": deployment.samples,
        "frames": report.run.times.len(),
        "drawn_points": last.s.len(),
        "profile": {"t": report.run.times, "d": e.profile},
        "last_frame": {
            "t": report.run.times.last(),
            "s": last.s,
            "position": last.position.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "deviation": deviation,
        },
    })
}

/// The animation of the traces `animated` of the 3-D figure (each added with `add`, which
/// returns its index) and of the panels' `panel_animated`, at `times`.
fn player(
    times: &[f64],
    animated: Vec<Animated>,
    panel_animated: Vec<joints::PanelAnimated>,
    mut add: impl FnMut(Value) -> usize,
) -> Player {
    let mut player = Player {
        times: times.to_vec(),
        frames: vec![Vec::new(); times.len()],
        panel_frames: vec![Vec::new(); times.len()],
        ..Default::default()
    };
    for (trace, frames) in animated {
        player.traces.push(add(trace));
        for (k, f) in frames.into_iter().enumerate() {
            player.frames[k].push(f);
        }
    }
    for (at, frames) in panel_animated {
        player.panel_traces.push(at);
        for (k, f) in frames.into_iter().enumerate() {
            player.panel_frames[k].push(f);
        }
    }
    player
}

/// The page of a solved and analysed deployment of `robot`, with `extras`. `label` names the
/// file.
pub fn page<S: Equilibrium>(
    label: &str,
    robot: &Robot,
    deployment: &Deployment,
    report: &FtlReport<S>,
    extras: Extras,
) -> Result<Page, CliError> {
    let times = &report.run.times;
    let sols = &report.run.solutions;
    let what = format!("{label}: the follow-the-leader error");
    ensure_finite(
        &what,
        std::iter::once(&report.error.value).chain(&report.error.profile),
    )?;
    if times.is_empty() {
        return Err(CliError::new(format!(
            "{label}: the deployment has no step"
        )));
    }
    let points = frame_points(deployment.samples);
    let shapes: Vec<Drawn> = sols.iter().map(|s| drawn(s, points)).collect();
    let deviation = deviation_along(sols, points);
    let shape_what = format!("{label}: a shape of the deployment");
    for (b, d) in shapes.iter().zip(&deviation) {
        ensure_finite(
            &shape_what,
            b.s.iter().chain(b.position.iter().flatten()).chain(d),
        )?;
    }
    let top = deviation
        .iter()
        .flatten()
        .fold(COLOUR_FLOOR, |m, &d| m.max(d));
    let last = times.len() - 1;
    let tip = sols[last].position(sols[last].length());

    let mut plot = Plot::new();
    let mut count = 0;
    let mut add = |plot: &mut Plot, t: Value| {
        plot.add_trace(raw(t));
        count += 1;
        count - 1
    };
    add(
        &mut plot,
        tip_path(sols, times, "path of the tip", "rgb(20, 20, 20)"),
    );
    add(&mut plot, ghosts(&shapes, times));
    for t in worst_pair(report, &shapes) {
        add(&mut plot, t);
    }
    for t in extras.traces {
        add(&mut plot, t);
    }
    let joints = joints::Joints::new(robot, &report.run.configurations, times, deployment);
    let mut animated: Vec<Animated> = vec![
        (
            current_shape(top),
            (0..times.len())
                .map(|k| {
                    current_frame(&shapes[k], &deviation[k], times[k], report.error.profile[k])
                })
                .collect(),
        ),
        (
            tip_marker(),
            (0..times.len())
                .map(|k| tip_frame(&sols[k].position(sols[k].length()), times[k]))
                .collect(),
        ),
    ];
    animated.extend(extras.animated);
    let (panels, panel_animated) = joints.panels();
    let player = player(times, animated, panel_animated, |t| add(&mut plot, t));

    let mut bounds = Bounds::new();
    for b in &shapes {
        bounds.extend(&b.position);
    }
    bounds.extend(&extras.points);
    plot.set_layout(scene::layout(&bounds, &tip));
    plot.set_configuration(
        plotly::Configuration::new()
            .display_logo(false)
            .responsive(true),
    );
    let layout = json!({"uirevision": "cannula"});
    let kind = extras.kind.unwrap_or("deployment");
    let mut data = data(
        label,
        deployment,
        report,
        &shapes[last],
        &deviation[last],
        kind,
    );
    data["joints"] = joints.data();
    for (k, v) in extras.data {
        data[k] = v;
    }
    Ok(Page {
        title: format!("{label}: {kind} — cannula view"),
        heading: title(label, report, &extras.title),
        plot,
        layout,
        panels: Some(panels),
        data,
        player: Some(player),
    })
}
