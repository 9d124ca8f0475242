//! The loads of a file's `[loads]` table drawn on a shape (docs/loads.md): the tip force and
//! moment at the tip, each point force at its arc length (where s ≤ L), the distributed
//! force and gravity as a few arrows along the shaft; and the unloaded shape, faint, for
//! comparison.
//!
//! Arrows are drawn to a scale of their own per kind of load (the legend gives each load's
//! value and units): the tip force, the tip moment and the largest point force are 20 % of
//! the robot's length long, the distributed force and gravity 10 %. A force's arrow ends at
//! the point where it acts; the moment's starts at the tip and has two heads.

use cannula::ftl::FtlReport;
use cannula::geometry::DenseCurve;
use cannula::mechanics::Equilibrium;
use cannula::model::Loads;
use nalgebra::Vector3;
use serde_json::{json, Map, Value};

use super::configuration;
use super::deployment::{self, Drawn};
use super::scene::{arrow, columns, draw_mm, gapped, MAX_DRAWN_POINTS};
use crate::output::{fixed, reading_length};

/// Arrows drawn along the shaft for the distributed force and for gravity.
pub const ALONG: usize = 5;

/// One kind of load: its legend name, colour and arrows on a shape.
struct Kind {
    name: String,
    colour: &'static str,
}

fn vector_text(v: &Vector3<f64>) -> String {
    let c = |x: f64| crate::commands::ftl::reading_number(x);
    format!("[{}, {}, {}]", c(v.x), c(v.y), c(v.z))
}

/// The kinds of load of `loads` that are not zero, in drawing order.
fn kinds(loads: &Loads) -> Vec<(usize, Kind)> {
    let mut out = Vec::new();
    let named = |what: &str, v: &Vector3<f64>, unit: &str| {
        format!(
            "{what} {} {unit} (|·| = {})",
            vector_text(v),
            crate::commands::ftl::reading_number(v.norm())
        )
    };
    if loads.tip_force != Vector3::zeros() {
        out.push((
            0,
            Kind {
                name: named("tip force", &loads.tip_force, "N"),
                colour: "rgb(214, 39, 40)",
            },
        ));
    }
    if loads.tip_moment != Vector3::zeros() {
        out.push((
            1,
            Kind {
                name: named("tip moment", &loads.tip_moment, "N·m"),
                colour: "rgb(148, 103, 189)",
            },
        ));
    }
    if loads
        .point_forces
        .iter()
        .any(|p| p.force != Vector3::zeros())
    {
        let list: Vec<String> = loads
            .point_forces
            .iter()
            .map(|p| {
                format!(
                    "{} N at s = {} mm",
                    vector_text(&p.force),
                    fixed(p.s * 1e3, 2)
                )
            })
            .collect();
        out.push((
            2,
            Kind {
                name: format!("point forces {}", list.join("; ")),
                colour: "rgb(255, 127, 14)",
            },
        ));
    }
    if loads.distributed_force != Vector3::zeros() {
        out.push((
            3,
            Kind {
                name: named("distributed force", &loads.distributed_force, "N/m"),
                colour: "rgb(23, 190, 207)",
            },
        ));
    }
    if loads.gravity != Vector3::zeros() {
        out.push((
            4,
            Kind {
                name: named("gravity", &loads.gravity, "m/s²"),
                colour: "rgb(140, 86, 75)",
            },
        ));
    }
    out
}

/// The arrows of load kind `kind` on `shape`, for a robot of length `reference` (m).
fn arrows<S: DenseCurve>(
    loads: &Loads,
    kind: usize,
    shape: &S,
    reference: f64,
) -> Vec<Vec<Vector3<f64>>> {
    let l = shape.length();
    let tip = shape.position(l);
    let ending_at = |at: Vector3<f64>, v: Vector3<f64>| arrow(&(at - v), &v, 1);
    let scaled = |v: &Vector3<f64>, len: f64| v.normalize() * len;
    match kind {
        0 => ending_at(tip, scaled(&loads.tip_force, 0.2 * reference)),
        1 => arrow(&tip, &scaled(&loads.tip_moment, 0.2 * reference), 2),
        2 => {
            let largest = loads
                .point_forces
                .iter()
                .map(|p| p.force.norm())
                .fold(0.0, f64::max);
            loads
                .point_forces
                .iter()
                .filter(|p| p.s <= l && p.force != Vector3::zeros())
                .flat_map(|p| ending_at(shape.position(p.s), p.force * (0.2 * reference / largest)))
                .collect()
        }
        _ => {
            let v = if kind == 3 {
                loads.distributed_force
            } else {
                loads.gravity
            };
            if l <= 0.0 {
                return Vec::new();
            }
            (0..ALONG)
                .flat_map(|j| {
                    let s = l * (j as f64 + 0.5) / ALONG as f64;
                    ending_at(shape.position(s), scaled(&v, 0.1 * reference))
                })
                .collect()
        }
    }
}

fn arrow_trace(kind: &Kind, lines: &[Vec<Vector3<f64>>]) -> Value {
    let [x, y, z] = gapped(lines);
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": kind.name,
        "legendgroup": "loads",
        "x": x, "y": y, "z": z,
        "connectgaps": false,
        "line": {"width": 5, "color": kind.colour},
        "hovertemplate": format!("{}<extra></extra>", kind.name),
    })
}

/// The load arrows on one shape, as static traces, and the points they reach (m).
pub fn static_arrows<S: DenseCurve>(
    loads: &Loads,
    shape: &S,
    reference: f64,
) -> (Vec<Value>, Vec<Vector3<f64>>) {
    let mut traces = Vec::new();
    let mut points = Vec::new();
    for (k, kind) in kinds(loads) {
        let lines = arrows(loads, k, shape, reference);
        points.extend(lines.iter().flatten().copied());
        traces.push(arrow_trace(&kind, &lines));
    }
    (traces, points)
}

/// The load arrows on every shape of a deployment, as animated traces, and the points they
/// reach (m).
pub fn animated_arrows<S: DenseCurve>(
    loads: &Loads,
    shapes: &[S],
    reference: f64,
) -> (Vec<deployment::Animated>, Vec<Vector3<f64>>) {
    let mut out = Vec::new();
    let mut points = Vec::new();
    for (k, kind) in kinds(loads) {
        let frames: Vec<Value> = shapes
            .iter()
            .map(|shape| {
                let lines = arrows(loads, k, shape, reference);
                points.extend(lines.iter().flatten().copied());
                let [x, y, z] = gapped(&lines);
                json!({"x": x, "y": y, "z": z})
            })
            .collect();
        let mut trace = arrow_trace(&kind, &[]);
        trace["x"] = json!([]);
        out.push((trace, frames));
    }
    (out, points)
}

/// The loads, unrounded (SI units), for the page's data.
pub fn data(loads: &Loads) -> Value {
    let v = |x: &Vector3<f64>| [x.x, x.y, x.z];
    json!({
        "tip_force": v(&loads.tip_force),
        "tip_moment": v(&loads.tip_moment),
        "distributed_force": v(&loads.distributed_force),
        "gravity": v(&loads.gravity),
        "point_forces": loads.point_forces.iter().map(|p| json!({"s": p.s, "force": v(&p.force)})).collect::<Vec<_>>(),
    })
}

/// A faint line for the unloaded shape (its points from the frames, or given).
pub fn unloaded_line(x: Value, y: Value, z: Value) -> Value {
    json!({
        "type": "scatter3d",
        "mode": "lines",
        "name": "unloaded shape (torsion model)",
        "x": x, "y": y, "z": z,
        "opacity": 0.55,
        "line": {"width": 4, "color": "rgb(120, 150, 200)", "dash": "dash"},
        "hovertemplate": "unloaded shape<br>s = %{customdata:.2f} mm<br>x = %{x:.3f} mm<br>\
                          y = %{y:.3f} mm<br>z = %{z:.3f} mm<extra></extra>",
    })
}

/// What a deployment under loads adds to its page: the unloaded shape of each step (faint,
/// animated) and its tip's path, the loads' arrows on each loaded shape, the loads and the
/// unloaded last shape in the data. `report` is the loaded analysis (`cannula ftl`'s), and
/// `unloaded` the torsion model's of the same deployment.
pub fn deployment_extras<S: Equilibrium>(
    loads: &Loads,
    report: &FtlReport<S>,
    unloaded: &FtlReport,
    points: usize,
) -> deployment::Extras {
    let sols = &report.run.solutions;
    let reference = sols.iter().map(|s| s.length()).fold(0.0, f64::max);
    let mut extras = deployment::Extras {
        kind: Some("loaded deployment"),
        ..Default::default()
    };
    let shapes: Vec<Drawn> = unloaded
        .run
        .solutions
        .iter()
        .map(|s| deployment::drawn(s, points))
        .collect();
    extras.points = shapes.iter().flat_map(|d| d.position.clone()).collect();
    extras.traces.push(deployment::tip_path(
        &unloaded.run.solutions,
        &unloaded.run.times,
        "path of the unloaded tip",
        "rgb(120, 150, 200)",
    ));
    let frames: Vec<Value> = shapes.iter().map(deployment::line_frame).collect();
    extras
        .animated
        .push((unloaded_line(json!([]), json!([]), json!([])), frames));
    let (arrows, reach) = animated_arrows(loads, sols, reference);
    extras.animated.extend(arrows);
    extras.points.extend(reach);
    let u = report.unloaded_error().map_or(f64::NAN, |u| u.value);
    extras.title.push(format!(
        "under [loads] (Cosserat rods, the shapes drawn); without the loads E = {} (the faint \
         dashed shapes)",
        reading_length(u)
    ));
    extras.data.insert("loads".into(), data(loads));
    let last = shapes.last().expect("a step");
    extras.data.insert(
        "unloaded_last_frame".into(),
        json!({
            "s": last.s,
            "position": last.position.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
        }),
    );
    extras
}

/// What a configuration under loads adds to its page: the loads' arrows on the loaded shape,
/// the unloaded shape (faint) and the base reaction; `loaded` is `cannula solve`'s loaded
/// solution, `unloaded` the torsion model's of the same configuration.
pub fn configuration_extras<S: Equilibrium>(
    loads: &Loads,
    loaded: &S,
    unloaded: &S,
) -> configuration::Extras {
    let reference = loaded.length();
    let (mut traces, mut points) = static_arrows(loads, loaded, reference);
    let u = deployment::drawn(unloaded, MAX_DRAWN_POINTS);
    let (x, y, z) = columns(&u.position);
    let mut line = unloaded_line(json!(x), json!(y), json!(z));
    line["customdata"] = json!(u.s.iter().map(|&s| draw_mm(s)).collect::<Vec<_>>());
    traces.push(line);
    points.extend(u.position.iter().copied());
    let shift = loaded.tip_position() - unloaded.tip_position();
    let (nb, mb) = (loaded.base_force(), loaded.base_moment());
    let v = |x: &Vector3<f64>| [x.x, x.y, x.z];
    let mut data = Map::new();
    data.insert("loads".into(), self::data(loads));
    data.insert("base_force".into(), json!(v(&nb)));
    data.insert("base_moment".into(), json!(v(&mb)));
    data.insert(
        "unloaded".into(),
        json!({
            "tip_position": v(&unloaded.tip_position()),
            "backbone": {"s": u.s, "position": u.position.iter().map(v).collect::<Vec<_>>()},
        }),
    );
    configuration::Extras {
        traces,
        points,
        title: vec![format!(
            "under [loads] (Cosserat rods): tip moved {} mm from the unloaded shape (faint, \
             dashed); base force {} N, base moment {} N·m",
            fixed(shift.norm() * 1e3, 3),
            vector_text(&nb),
            vector_text(&mb)
        )],
        data,
    }
}
