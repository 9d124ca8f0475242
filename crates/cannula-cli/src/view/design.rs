//! The page of a design task (`cannula design`'s output): the best design's deployment, as
//! the deployment page draws it, inside the task's scene — the obstacles as spheres, the
//! lumen as a tube of its radius around its centreline, the target with its tolerance as a
//! sphere and the wanted direction — and the final shape as the chosen tubes' surfaces, at
//! their real outer diameters. The shapes are those the design's check solved
//! ([`DesignReport::best`]); the numbers those of `cannula design --json`.

use cannula::study::design::{DesignReport, DesignTask, Limit};
use cannula::Robot;
use nalgebra::Vector3;
use serde_json::{json, Value};

use super::configuration::{parts, tube_mesh};
use super::deployment::{self, Extras};
use super::scene::{self, colour, columns};
use super::{tube_name, Page};
use crate::error::CliError;
use crate::output::{fixed, reading_length};

/// Rings of the lumen's surface per segment of its centreline.
const LUMEN_RINGS: usize = 12;

fn obstacles(task: &DesignTask) -> Vec<Value> {
    task.obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            scene::sphere(
                &o.center,
                o.radius,
                json!({
                    "name": "obstacles",
                    "legendgroup": "obstacles",
                    "showlegend": i == 0,
                    "color": "rgb(214, 39, 40)",
                    "opacity": 0.28,
                    "hoverinfo": "text",
                    "hovertext": format!(
                        "obstacle {}: centre ({}, {}, {}) mm, radius {} mm",
                        i + 1,
                        fixed(o.center.x * 1e3, 2),
                        fixed(o.center.y * 1e3, 2),
                        fixed(o.center.z * 1e3, 2),
                        fixed(o.radius * 1e3, 2)
                    ),
                }),
            )
        })
        .collect()
}

/// Rings along a polyline: points every 1/[`LUMEN_RINGS`] of each segment with a frame
/// carried along without twist (each new x axis the previous one made perpendicular to the
/// segment).
fn polyline_rings(line: &[Vector3<f64>]) -> Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)> {
    let mut out = Vec::new();
    let mut ex: Option<Vector3<f64>> = None;
    for w in line.windows(2) {
        let d = w[1] - w[0];
        if d.norm() == 0.0 {
            continue;
        }
        let t = d.normalize();
        let x = match ex {
            Some(x) if (x - t * t.dot(&x)).norm() > 1e-9 => (x - t * t.dot(&x)).normalize(),
            _ => scene::perpendiculars(&t).0,
        };
        let y = t.cross(&x);
        ex = Some(x);
        for j in 0..=LUMEN_RINGS {
            out.push((w[0] + d * (j as f64 / LUMEN_RINGS as f64), x, y));
        }
    }
    out
}

fn lumen(task: &DesignTask) -> Vec<Value> {
    let Some(l) = &task.lumen else {
        return Vec::new();
    };
    let (x, y, z) = columns(&l.centreline);
    let name = format!("lumen, radius {} mm", fixed(l.radius * 1e3, 2));
    vec![
        json!({
            "type": "scatter3d",
            "mode": "lines",
            "name": name,
            "legendgroup": "lumen",
            "x": x, "y": y, "z": z,
            "line": {"width": 2, "color": "rgb(120, 120, 120)", "dash": "dashdot"},
            "hovertemplate": "lumen centreline<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>z = %{z:.3f} mm<extra></extra>",
        }),
        scene::tube_surface(
            &polyline_rings(&l.centreline),
            l.radius,
            json!({
                "name": name,
                "legendgroup": "lumen",
                "showlegend": false,
                "color": "rgb(150, 150, 150)",
                "opacity": 0.12,
            }),
        ),
    ]
}

fn target(task: &DesignTask) -> Vec<Value> {
    let t = &task.target;
    let p = t.point;
    let name = format!(
        "target ({}, {}, {}) mm, tolerance {}",
        fixed(p.x * 1e3, 2),
        fixed(p.y * 1e3, 2),
        fixed(p.z * 1e3, 2),
        reading_length(t.tolerance)
    );
    let mut out = vec![
        json!({
            "type": "scatter3d",
            "mode": "markers",
            "name": name,
            "legendgroup": "target",
            "x": [scene::draw_mm(p.x)], "y": [scene::draw_mm(p.y)], "z": [scene::draw_mm(p.z)],
            "marker": {"size": 6, "symbol": "cross", "color": "rgb(44, 160, 44)"},
            "hovertemplate": "target<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>z = %{z:.3f} mm<extra></extra>",
        }),
        scene::sphere(
            &p,
            t.tolerance,
            json!({
                "name": name, "legendgroup": "target", "showlegend": false,
                "color": "rgb(44, 160, 44)", "opacity": 0.3,
            }),
        ),
    ];
    if let Some(dir) = t.direction {
        let len = 0.15 * p.norm().max(1e-3);
        let lines = scene::arrow(&p, &(dir.normalize() * len), 1);
        let [x, y, z] = scene::gapped(&lines);
        out.push(json!({
            "type": "scatter3d",
            "mode": "lines",
            "name": format!("wanted tip direction (tolerance {}°)", fixed(t.direction_tolerance.to_degrees(), 1)),
            "legendgroup": "target",
            "x": x, "y": y, "z": z,
            "connectgaps": false,
            "line": {"width": 4, "color": "rgb(44, 160, 44)"},
            "hoverinfo": "name",
        }));
    }
    out
}

/// The best design's final shape as its tubes' surfaces (outer diameters), one per part.
fn final_tubes<S: cannula::Equilibrium>(robot: &Robot, extensions: &[f64], last: &S) -> Vec<Value> {
    let mut seen = vec![false; robot.len()];
    let mut out = Vec::new();
    for part in parts(extensions, last.length()) {
        let Some(od) = robot.tubes()[part.tube].outer_diameter.filter(|d| *d > 0.0) else {
            continue;
        };
        let n = ((120.0 * (part.to - part.from) / last.length()).ceil() as usize).max(2);
        let s: Vec<f64> = (0..n)
            .map(|i| part.from + (part.to - part.from) * i as f64 / (n - 1) as f64)
            .collect();
        out.push(tube_mesh(
            last,
            &s,
            od,
            json!({
                "name": format!("final shape: {}, outer diameter {} mm", tube_name(robot, part.tube), fixed(od * 1e3, 3)),
                "legendgroup": format!("final{}", part.tube),
                "showlegend": !seen[part.tube],
                "color": colour(part.tube),
                "opacity": 0.35,
            }),
        ));
        seen[part.tube] = true;
    }
    out
}

fn limit_name(l: Limit) -> String {
    match l {
        Limit::Obstacle(i) => format!("obstacle {}", i + 1),
        Limit::Lumen => "lumen".into(),
    }
}

/// The page of a design task's best design. `label` names the task file; `json` is the
/// report as `cannula design --json` prints it.
pub fn page(
    label: &str,
    task: &DesignTask,
    report: &DesignReport,
    json: Value,
) -> Result<Page, CliError> {
    let best = &report.designs[0];
    let robot = best
        .robot(task)
        .map_err(|source| cannula::io::InputError::Model {
            file: label.to_owned(),
            source,
        })?;
    let deployment = best.deployment(task.design.steps, task.design.samples);
    let last =
        report.best.run.solutions.last().ok_or_else(|| {
            CliError::new(format!("{label}: the design's deployment has no step"))
        })?;
    let mut extras = Extras {
        kind: Some("design"),
        ..Default::default()
    };
    extras.traces.extend(obstacles(task));
    extras.traces.extend(lumen(task));
    extras.traces.extend(target(task));
    extras
        .traces
        .extend(final_tubes(&robot, &best.extension, last));
    for o in &task.obstacles {
        extras.points.push(o.center + Vector3::repeat(o.radius));
        extras.points.push(o.center - Vector3::repeat(o.radius));
    }
    if let Some(l) = &task.lumen {
        for p in &l.centreline {
            extras.points.push(p + Vector3::repeat(l.radius));
            extras.points.push(p - Vector3::repeat(l.radius));
        }
    }
    extras.points.push(task.target.point);
    let ext: Vec<String> = best.extension.iter().map(|e| fixed(e * 1e3, 2)).collect();
    let rot: Vec<String> = best
        .rotation
        .iter()
        .map(|r| format!("{}°", fixed(r.to_degrees(), 1)))
        .collect();
    extras.title.push(format!(
        "design 1 of {}: {} (inner first), stops at [{}] mm, base rotations ψ(0) [{}] (the set \
         turned by {}°); tip {} from the target (tolerance {}){}",
        report.designs.len(),
        super::escape_plotly(&best.names.join(" + ")),
        ext.join(", "),
        rot.join(", "),
        fixed(best.set_rotation.to_degrees(), 1),
        reading_length(best.tip_error),
        reading_length(task.target.tolerance),
        best.clearance.map_or(String::new(), |c| format!(
            ", clearance {} ({})",
            reading_length(c.value),
            limit_name(c.limit)
        ))
    ));
    if let Some(band) = &best.band {
        extras.title.push(format!(
            "under friction ({} N·m/m): its band of reachable shapes keeps {} at every step; the \
             band's tips end {} and {} from the target (this page draws the frictionless shapes)",
            task.friction.torque_per_length,
            band.clearance
                .map_or("clear".into(), |c| reading_length(c.value)),
            reading_length(band.tip_error[0]),
            reading_length(band.tip_error[1])
        ));
    }
    extras.data.insert("design".into(), json);
    deployment::page(label, &robot, &deployment, &report.best, extras)
}
