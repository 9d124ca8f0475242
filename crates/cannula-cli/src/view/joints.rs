//! Beside a deployment's 3-D scene: each tube's extension e_i(t) and rotation (the file's
//! `rotation` ψ_i(0) or `actuator_rotation` α_i) against t, at every step t_k of the run,
//! with the waypoints marked and the current step's values animated.

use cannula::{Configuration, Deployment, Robot};
use serde_json::{json, Value};

use super::scene::colour;
use super::tube_name;
use crate::output::fixed;

/// Left edge of the panels (fraction of the page's width); the 3-D scene ends before it.
const PANEL_LEFT: f64 = 0.73;
/// Left edge of the 3-D scene (the legend is left of it).
const SCENE_LEFT: f64 = 0.16;
/// Right edge of the 3-D scene beside the panels (fraction of the page's width).
pub const SCENE_RIGHT: f64 = PANEL_LEFT - 0.11;

/// The joint values of a deployment's steps.
pub struct Joints {
    names: Vec<String>,
    times: Vec<f64>,
    /// e_i(t_k), per tube (m).
    extension: Vec<Vec<f64>>,
    /// The rotation input at t_k, per tube (rad).
    rotation: Vec<Vec<f64>>,
    /// `rotation` or `actuator_rotation`.
    key: &'static str,
    /// The waypoints: t, extensions, rotations.
    waypoints: Vec<(f64, Vec<f64>, Vec<f64>)>,
}

impl Joints {
    /// The joint values of `configurations` (one per step, at `times`) and the waypoints of
    /// `deployment`.
    pub fn new(
        robot: &Robot,
        configurations: &[Configuration],
        times: &[f64],
        deployment: &Deployment,
    ) -> Joints {
        let n = robot.len();
        let column = |f: &dyn Fn(&Configuration) -> &[f64], i: usize| -> Vec<f64> {
            configurations.iter().map(|c| f(c)[i]).collect()
        };
        let key = configurations
            .first()
            .map_or("rotation", |c| c.rotation.key());
        Joints {
            names: (0..n).map(|i| tube_name(robot, i)).collect(),
            times: times.to_vec(),
            extension: (0..n)
                .map(|i| column(&|c| c.extension.as_slice(), i))
                .collect(),
            rotation: (0..n)
                .map(|i| column(&|c| c.rotation.values(), i))
                .collect(),
            key,
            waypoints: deployment
                .waypoints
                .iter()
                .map(|w| {
                    (
                        w.t,
                        w.configuration.extension.clone(),
                        w.configuration.rotation.values().to_vec(),
                    )
                })
                .collect(),
        }
    }

    fn rotation_title(&self) -> &'static str {
        if self.key == "actuator_rotation" {
            "actuator rotation α (°)"
        } else {
            "base rotation ψ(0) (°)"
        }
    }

    /// The curves (one per tube and panel) and the waypoints.
    pub fn traces(&self) -> Vec<Value> {
        let mut out = Vec::new();
        for (panel, axes, values, scale, unit) in [
            (0, ("x", "y"), &self.extension, 1e3, "mm"),
            (
                1,
                ("x2", "y2"),
                &self.rotation,
                180.0 / std::f64::consts::PI,
                "°",
            ),
        ] {
            let what = if panel == 0 { "extension" } else { self.key };
            for (i, v) in values.iter().enumerate() {
                out.push(json!({
                    "type": "scatter",
                    "mode": "lines",
                    "xaxis": axes.0, "yaxis": axes.1,
                    "name": format!("{}: {what}", self.names[i]),
                    "showlegend": false,
                    "x": self.times,
                    "y": v.iter().map(|x| round6(x * scale)).collect::<Vec<_>>(),
                    "line": {"width": 2, "color": colour(i)},
                    "hovertemplate": format!(
                        "{}<br>t = %{{x:.4f}}<br>{what} = %{{y:.4f}} {unit}<extra></extra>",
                        self.names[i]
                    ),
                }));
            }
            let (mut x, mut y, mut c) = (Vec::new(), Vec::new(), Vec::new());
            for (t, e, r) in &self.waypoints {
                let vals = if panel == 0 { e } else { r };
                for (i, v) in vals.iter().enumerate() {
                    x.push(*t);
                    y.push(round6(v * scale));
                    c.push(colour(i));
                }
            }
            out.push(json!({
                "type": "scatter",
                "mode": "markers",
                "xaxis": axes.0, "yaxis": axes.1,
                "name": "waypoints",
                "showlegend": false,
                "x": x, "y": y,
                "marker": {"size": 7, "symbol": "square-open", "color": c},
                "hovertemplate": format!("waypoint<br>t = %{{x:.4f}}<br>{what} = %{{y:.4f}} {unit}<extra></extra>"),
            }));
        }
        out
    }

    /// The current step's values: one marker per tube on each panel.
    pub fn animated(&self) -> Vec<super::deployment::Animated> {
        let n = self.names.len();
        let colours: Vec<String> = (0..n).map(colour).collect();
        [
            (("x", "y"), &self.extension, 1e3),
            (("x2", "y2"), &self.rotation, 180.0 / std::f64::consts::PI),
        ]
        .into_iter()
        .map(|(axes, values, scale)| {
            let trace = json!({
                "type": "scatter",
                "mode": "markers",
                "xaxis": axes.0, "yaxis": axes.1,
                "name": "current step",
                "showlegend": false,
                "x": [], "y": [],
                "marker": {"size": 9, "color": colours, "line": {"width": 1, "color": "black"}},
                "hoverinfo": "skip",
            });
            let frames = (0..self.times.len())
                .map(|k| {
                    json!({
                        "x": vec![self.times[k]; n],
                        "y": values.iter().map(|v| round6(v[k] * scale)).collect::<Vec<_>>(),
                    })
                })
                .collect();
            (trace, frames)
        })
        .collect()
    }

    /// The layout of the panels and the 3-D scene's domain beside them.
    pub fn layout(&self) -> Value {
        let axis = |title: &str, domain: [f64; 2], anchor: &str| json!({"title": {"text": title}, "domain": domain, "anchor": anchor, "zeroline": false});
        let legend = self
            .names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("<span style=\"color: {}\">■</span> {n}", colour(i)))
            .collect::<Vec<_>>()
            .join("   ");
        json!({
            "scene": {"domain": {"x": [SCENE_LEFT, SCENE_RIGHT], "y": [0.0, 1.0]}},
            "xaxis": axis("t", [PANEL_LEFT, 0.97], "y"),
            "yaxis": axis("extension (mm)", [0.55, 0.86], "x"),
            "xaxis2": axis("t", [PANEL_LEFT, 0.97], "y2"),
            "yaxis2": axis(self.rotation_title(), [0.08, 0.39], "x2"),
            "annotations": [{
                "text": format!("each tube against t: {legend}"),
                "xref": "paper", "yref": "paper", "x": PANEL_LEFT, "y": 0.93,
                "xanchor": "left", "showarrow": false, "font": {"size": 12},
            }],
        })
    }

    /// The joint values, unrounded (m, rad), for the page's data.
    pub fn data(&self) -> Value {
        json!({
            "t": self.times,
            "extension": self.extension,
            "rotation_key": self.key,
            "rotation": self.rotation,
            "waypoints": self.waypoints.iter().map(|(t, e, r)| json!({"t": t, "extension": e, "rotation": r})).collect::<Vec<_>>(),
        })
    }
}

/// Six decimals (mm or degrees, for drawing).
fn round6(x: f64) -> f64 {
    fixed(x, 6).parse().unwrap_or(0.0)
}
