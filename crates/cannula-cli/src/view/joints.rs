//! Beside a deployment's 3-D scene: each tube's extension e_i(t) and rotation (the file's
//! `rotation` ψ_i(0) or `actuator_rotation` α_i) against t, at every step t_k of the run,
//! with the waypoints marked and the current step's values animated: two panels, each its
//! own figure, under one legend of the tubes.
//!
//! Tubes often share a value (all tubes advance together, or hold the same angle), and their
//! curves then lie on each other. So that none hides another, tube i's curve has a line
//! style of its own, narrower than the curves of the tubes before it and drawn over them
//! ([`style`]): tube 1 solid and widest, tube 2 dashed, tube 3 dotted, tube 4 dash-dotted;
//! where curves coincide, the wider one shows on both sides of the narrower and through its
//! gaps. The markers of the waypoints and of the current step are sized the same way, so
//! that coinciding ones are drawn as concentric rings.

use cannula::{Configuration, Deployment, Robot};
use serde_json::{json, Value};

use super::scene::colour;
use super::{escape_html, tube_name, Panels};
use crate::output::fixed;

/// The dash patterns of the tubes' curves, tube 1 first (plotly.js names), repeating.
const DASHES: [&str; 4] = ["solid", "dash", "dot", "dashdot"];

/// Tube i's curve: its width (px) and dash pattern — each tube narrower than the one before,
/// so that coinciding curves show each other.
pub fn style(i: usize) -> (f64, &'static str) {
    ((5.5 - 1.5 * i as f64).max(1.5), DASHES[i % DASHES.len()])
}

/// The size (px) of tube i's marker where `largest` is tube 1's: each tube's smaller.
fn marker_size(i: usize, largest: f64) -> f64 {
    (largest - 3.5 * i as f64).max(4.0)
}

/// The SVG `stroke-dasharray` of a plotly.js dash pattern on a line `width` wide (plotly.js'
/// own rule: the pattern scales with max(width, 3)).
fn dasharray(dash: &str, width: f64) -> String {
    let d = width.max(3.0);
    match dash {
        "dash" => format!("{},{}", 3.0 * d, 3.0 * d),
        "dot" => format!("{d},{d}"),
        "dashdot" => format!("{},{d},{d},{d}", 3.0 * d),
        _ => "none".to_owned(),
    }
}

/// The ids of the panels' elements, extension first.
pub const PANEL_IDS: [&str; 2] = ["cannula-extension", "cannula-rotation"];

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

    /// The panels (extension, rotation), each a figure of the tubes' curves, the waypoints
    /// and the current step's markers, with the legend of the tubes; and the animation of
    /// those markers: ((panel, trace), its update at every step).
    pub fn panels(&self) -> (Panels, Vec<PanelAnimated>) {
        let mut figures = Vec::new();
        let mut animated = Vec::new();
        for (panel, id) in PANEL_IDS.iter().enumerate() {
            let (values, scale, unit) = if panel == 0 {
                (&self.extension, 1e3, "mm")
            } else {
                (&self.rotation, 180.0 / std::f64::consts::PI, "°")
            };
            let what = if panel == 0 { "extension" } else { self.key };
            let mut data = self.curves(values, scale, what, unit);
            data.push(self.waypoints(panel, scale, what, unit));
            let (marker, frames) = self.current(values, scale);
            animated.push(((panel, data.len()), frames));
            data.push(marker);
            let title = if panel == 0 {
                "extension (mm)"
            } else {
                self.rotation_title()
            };
            figures.push((
                id.to_string(),
                json!({"data": data, "layout": panel_layout(title), "config": panel_config()}),
            ));
        }
        let panels = Panels {
            legend: self.legend(),
            figures,
        };
        (panels, animated)
    }

    /// One curve per tube of `values` (× `scale`), in its colour and [`style`].
    fn curves(&self, values: &[Vec<f64>], scale: f64, what: &str, unit: &str) -> Vec<Value> {
        values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let (width, dash) = style(i);
                json!({
                    "type": "scatter",
                    "mode": "lines",
                    "name": format!("{}: {what}", self.names[i]),
                    "showlegend": false,
                    "x": self.times,
                    "y": v.iter().map(|x| round6(x * scale)).collect::<Vec<_>>(),
                    "line": {"width": width, "color": colour(i), "dash": dash},
                    "hovertemplate": format!(
                        "{}<br>t = %{{x:.4f}}<br>{what} = %{{y:.4f}} {unit}<extra></extra>",
                        self.names[i]
                    ),
                })
            })
            .collect()
    }

    /// The waypoints on panel `panel` as open squares, one per tube and waypoint.
    fn waypoints(&self, panel: usize, scale: f64, what: &str, unit: &str) -> Value {
        let (mut x, mut y, mut c, mut size) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (t, e, r) in &self.waypoints {
            let vals = if panel == 0 { e } else { r };
            for (i, v) in vals.iter().enumerate() {
                x.push(*t);
                y.push(round6(v * scale));
                c.push(colour(i));
                size.push(marker_size(i, 12.0));
            }
        }
        json!({
            "type": "scatter",
            "mode": "markers",
            "name": "waypoints",
            "showlegend": false,
            "x": x, "y": y,
            "marker": {"size": size, "symbol": "square-open", "color": c, "line": {"width": 2}},
            "hovertemplate": format!(
                "waypoint<br>t = %{{x:.4f}}<br>{what} = %{{y:.4f}} {unit}<extra></extra>"
            ),
        })
    }

    /// The current step's values: one marker per tube, and its update at every step.
    fn current(&self, values: &[Vec<f64>], scale: f64) -> (Value, Vec<Value>) {
        let n = self.names.len();
        let trace = json!({
            "type": "scatter",
            "mode": "markers",
            "name": "current step",
            "showlegend": false,
            "x": [], "y": [],
            "marker": {
                "size": (0..n).map(|i| marker_size(i, 14.0)).collect::<Vec<_>>(),
                "color": (0..n).map(colour).collect::<Vec<_>>(),
                "line": {"width": 1, "color": "black"},
            },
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
    }

    /// The legend of the tubes above the panels (HTML): each tube's line style and name.
    fn legend(&self) -> String {
        let mut out = String::from("each tube against t: ");
        for (i, name) in self.names.iter().enumerate() {
            let (width, dash) = style(i);
            out.push_str(&format!(
                "<span class=\"tube\"><svg width=\"34\" height=\"12\" aria-hidden=\"true\">\
                 <line x1=\"0\" y1=\"6\" x2=\"34\" y2=\"6\" stroke=\"{}\" stroke-width=\"{width}\" \
                 stroke-dasharray=\"{}\"/></svg>{}</span>",
                colour(i),
                dasharray(dash, width),
                escape_html(name)
            ));
        }
        out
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

/// An animated trace of a panel: (panel, trace index in its data), its update at every step.
pub type PanelAnimated = ((usize, usize), Vec<Value>);

/// The layout of a panel: its axes, titled, with room for their labels (plotly.js'
/// `automargin`); it fills its element.
fn panel_layout(y_title: &str) -> Value {
    json!({
        "autosize": true,
        "showlegend": false,
        "hovermode": "closest",
        "uirevision": "cannula",
        "margin": {"l": 8, "r": 12, "t": 8, "b": 8},
        "xaxis": {"title": {"text": "t"}, "automargin": true, "zeroline": false},
        "yaxis": {"title": {"text": y_title}, "automargin": true, "zeroline": false},
    })
}

/// The plotly.js options of a panel: it follows its element's size (`responsive`), and has
/// no tool bar over its curves (drag to zoom, double-click to reset).
fn panel_config() -> Value {
    json!({"responsive": true, "displaylogo": false, "displayModeBar": false})
}

/// Six decimals (mm or degrees, for drawing).
fn round6(x: f64) -> f64 {
    fixed(x, 6).parse().unwrap_or(0.0)
}
