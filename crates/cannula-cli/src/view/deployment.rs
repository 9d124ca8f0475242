//! The page of a deployment: every shape on a time slider with a play button, the tip's path,
//! the current shape coloured by its deviation d_k(s) from the earlier shapes
//! ([`cannula::ftl::deviation_along`], eq. 14 along s), the worst pair of eq. 14 marked, and E
//! with the exact-FTL verdict in the title.

use cannula::ftl::{deviation_along, FtlReport};
use cannula::{Backbone, Deployment};
use nalgebra::Vector3;
use plotly::common::{
    ColorBar, ColorScale, ColorScalePalette, DashType, Line, Marker, MarkerSymbol, Mode, Title,
};
use plotly::layout::update_menu::{ButtonBuilder, UpdateMenu, UpdateMenuDirection, UpdateMenuType};
use plotly::layout::{
    Animation, AnimationMode, AnimationOptions, Frame, FrameSettings, Slider, SliderCurrentValue,
    SliderMethod, SliderStep, TransitionSettings,
};
use plotly::{Plot, Scatter3D, Trace, Traces};
use serde_json::{json, Value};

use super::scene::{
    self, columns, draw_mm, draw_small_mm, drawn_points, Bounds, Values, HOVER_POINT,
};
use super::Page;
use crate::error::CliError;
use crate::output::{ensure_finite, fixed, reading_length};

/// Most points drawn per shape of a deployment (fewer than for one shape: every frame
/// carries its shape).
const FRAME_POINTS: usize = 151;

/// Ghost shapes drawn in grey behind the current one (evenly spread over the steps).
const GHOSTS: usize = 20;

/// The smallest top of the colour scale (m): a deployment that follows the leader to the
/// solver's accuracy (d ~ 1e-10 m) is drawn uniformly at the bottom of the scale.
const COLOUR_FLOOR: f64 = 1e-6;

/// The shapes as drawn: samples and deviations of each step.
struct Drawn {
    shapes: Vec<Backbone>,
    deviation: Vec<Vec<f64>>,
    top: f64,
}

fn drawn(report: &FtlReport, points: usize, label: &str) -> Result<Drawn, CliError> {
    let sols = &report.run.solutions;
    let shapes: Vec<Backbone> = sols.iter().map(|s| s.sample(points)).collect();
    let deviation = deviation_along(sols, points);
    let what = format!("{label}: a shape of the deployment");
    for (b, d) in shapes.iter().zip(&deviation) {
        ensure_finite(
            &what,
            b.s.iter().chain(b.position.iter().flatten()).chain(d),
        )?;
    }
    let top = deviation
        .iter()
        .flatten()
        .fold(COLOUR_FLOOR, |m, &d| m.max(d));
    Ok(Drawn {
        shapes,
        deviation,
        top,
    })
}

fn s_mm(b: &Backbone) -> Vec<f64> {
    b.s.iter().map(|&s| draw_mm(s)).collect()
}

fn verdict(report: &FtlReport) -> &'static str {
    if report.exact.possible {
        "yes"
    } else {
        "no"
    }
}

/// The title: E, where it is reached and the exact-FTL verdict with its reason.
fn title(label: &str, report: &FtlReport) -> String {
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
    format!(
        "{} — follow-the-leader error E = {} (eq. 14){worst}<br>exact follow-the-leader \
         (Sec. IV–V): {}<br><span style=\"font-size: 12px\"><i>{}</i></span>",
        super::escape_plotly(label),
        reading_length(e.value),
        verdict(report),
        super::escape_plotly(&report.exact.reason)
    )
}

/// The current shape k, coloured by d_k(s).
fn current_shape(d: &Drawn, k: usize, t: f64, dk: f64) -> Box<dyn Trace> {
    let b = &d.shapes[k];
    let (x, y, z) = columns(&b.position);
    let colours: Vec<f64> = d.deviation[k].iter().map(|&v| draw_small_mm(v)).collect();
    let (top, scale) = (
        draw_small_mm(d.top),
        ColorScale::Palette(ColorScalePalette::Viridis),
    );
    Scatter3D::new(x, y, z)
        .name(format!(
            "shape at t = {}, d(t) = {}",
            fixed(t, 4),
            reading_length(dk)
        ))
        .mode(Mode::LinesMarkers)
        .custom_data(s_mm(b))
        .hover_template(format!(
            "t = {}<br>{HOVER_POINT}<br>d = %{{marker.color:.4g}} mm<extra></extra>",
            fixed(t, 4)
        ))
        .line(
            Line::new()
                .width(8.0)
                .color(Values(colours.clone()))
                .color_scale(scale.clone())
                .cmin(0.0)
                .cmax(top),
        )
        .marker(
            Marker::new()
                .size(3)
                .color_array(colours)
                .color_scale(scale)
                .cmin(0.0)
                .cmax(top)
                .show_scale(true)
                .color_bar(
                    ColorBar::new()
                        .title(Title::with_text("d(s) from earlier shapes (mm)"))
                        .x(1.0),
                ),
        )
}

fn tip_marker(tip: &Vector3<f64>, t: f64) -> Box<dyn Trace> {
    Scatter3D::new(
        vec![draw_mm(tip.x)],
        vec![draw_mm(tip.y)],
        vec![draw_mm(tip.z)],
    )
    .name(format!("tip at t = {}", fixed(t, 4)))
    .mode(Mode::Markers)
    .marker(Marker::new().size(6).color("black"))
    .hover_template("tip<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>z = %{z:.3f} mm")
}

fn tip_path(report: &FtlReport) -> Box<dyn Trace> {
    let tips: Vec<Vector3<f64>> = report
        .run
        .solutions
        .iter()
        .map(|s| s.tip_position())
        .collect();
    let (x, y, z) = columns(&tips);
    Scatter3D::new(x, y, z)
        .name("path of the tip")
        .mode(Mode::Lines)
        .line(
            Line::new()
                .width(4.0)
                .color("rgb(20, 20, 20)")
                .dash(DashType::Dot),
        )
        .custom_data(report.run.times.clone())
        .hover_template(
            "tip at t = %{customdata:.4f}<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>\
             z = %{z:.3f} mm<extra></extra>",
        )
}

fn shape_line(
    b: &Backbone,
    name: String,
    colour: &str,
    width: f64,
    t: f64,
) -> Box<Scatter3D<f64, f64, f64>> {
    let (x, y, z) = columns(&b.position);
    Scatter3D::new(x, y, z)
        .name(name)
        .mode(Mode::Lines)
        .line(Line::new().width(width).color(colour.to_owned()))
        .custom_data(s_mm(b))
        .hover_template(format!(
            "shape at t = {}<br>{HOVER_POINT}<extra></extra>",
            fixed(t, 4)
        ))
}

/// Grey shapes at about [`GHOSTS`] times, the last one included.
fn ghosts(d: &Drawn, times: &[f64], plot: &mut Plot) {
    let n = times.len();
    let every = n.div_ceil(GHOSTS).max(1);
    let picks: Vec<usize> = (0..n).rev().step_by(every).collect();
    for (j, &k) in picks.iter().rev().enumerate() {
        let trace = shape_line(
            &d.shapes[k],
            format!("shapes every {every} steps"),
            "rgb(185, 185, 185)",
            2.0,
            times[k],
        )
        .legend_group("ghosts")
        .show_legend(j == 0);
        plot.add_trace(trace);
    }
}

/// The worst pair: its two shapes, dashed, and the segment of length E between them.
fn worst_pair(report: &FtlReport, d: &Drawn, plot: &mut Plot) {
    let Some(w) = report.error.worst else { return };
    let sols = &report.run.solutions;
    for (k, t, name, colour) in [
        (w.k1, w.t1, "t1", "rgb(255, 127, 14)"),
        (w.k2, w.t2, "t2", "rgb(214, 39, 40)"),
    ] {
        let trace = shape_line(
            &d.shapes[k],
            format!("worst pair: shape at {name} = {}", fixed(t, 4)),
            colour,
            3.0,
            t,
        )
        .line(Line::new().width(3.0).color(colour).dash(DashType::Dash))
        .legend_group("worst");
        plot.add_trace(trace);
    }
    let ends = [sols[w.k1].position(w.s), sols[w.k2].position(w.s)];
    let (x, y, z) = columns(&ends);
    let s = draw_mm(w.s);
    plot.add_trace(
        Scatter3D::new(x, y, z)
            .name(format!(
                "E = {} at s = {} mm",
                reading_length(report.error.value),
                fixed(w.s * 1e3, 2)
            ))
            .legend_group("worst")
            .mode(Mode::LinesMarkers)
            .line(Line::new().width(6.0).color("rgb(214, 39, 40)"))
            .marker(
                Marker::new()
                    .size(5)
                    .symbol(MarkerSymbol::Diamond)
                    .color("rgb(214, 39, 40)"),
            )
            .custom_data(vec![s, s])
            .hover_template(format!(
                "worst pair of eq. 14: E = {}<br>{HOVER_POINT}<extra></extra>",
                reading_length(report.error.value)
            )),
    );
}

/// Play and pause buttons.
fn buttons() -> UpdateMenu {
    let play = Animation::all_frames().options(
        AnimationOptions::new()
            .mode(AnimationMode::Immediate)
            .frame(FrameSettings::new().duration(40).redraw(true))
            .transition(TransitionSettings::new().duration(0)),
    );
    let button = |label: &str, animation: Animation| {
        ButtonBuilder::new()
            .label(label)
            .animation(animation)
            .build()
            .expect("an animation button")
    };
    UpdateMenu::new()
        .ty(UpdateMenuType::Buttons)
        .direction(UpdateMenuDirection::Left)
        .show_active(false)
        .x(0.0)
        .y(0.0)
        .buttons(vec![
            button("▶ play", play),
            button("❚❚ pause", Animation::pause()),
        ])
}

/// The time slider: one step per frame.
fn slider(times: &[f64]) -> Slider {
    let steps = times
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            SliderStep::new()
                .label(fixed(t, 3))
                .method(SliderMethod::Animate)
                .args(json!([[k.to_string()], {
                    "mode": "immediate",
                    "frame": {"duration": 0, "redraw": true},
                    "transition": {"duration": 0}
                }]))
        })
        .collect();
    Slider::new()
        .active(times.len() as i32 - 1)
        .steps(steps)
        .x(0.12)
        .length(0.86)
        .y(0.0)
        .current_value(SliderCurrentValue::new().prefix("t = "))
}

/// The data the page states, unrounded (SI units): the keys of `cannula ftl --json` and the
/// last frame as drawn.
fn data(label: &str, deployment: &Deployment, report: &FtlReport, d: &Drawn) -> Value {
    let e = &report.error;
    let worst = e
        .worst
        .map(|w| json!({"t1": w.t1, "t2": w.t2, "s": w.s, "step1": w.k1 + 1, "step2": w.k2 + 1}));
    let last = d.shapes.len() - 1;
    let b = &d.shapes[last];
    json!({
        "kind": "deployment",
        "file": label,
        "ftl_error": e.value,
        "worst": worst,
        "exact": {"possible": report.exact.possible, "reason": report.exact.reason},
        "bifurcation_parameter": report.exact.bifurcation_parameter,
        "steps": deployment.steps,
        "samples": deployment.samples,
        "frames": d.shapes.len(),
        "drawn_points": b.s.len(),
        "profile": {"t": report.run.times, "d": e.profile},
        "last_frame": {
            "t": report.run.times[last],
            "s": b.s,
            "position": b.position.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
            "deviation": d.deviation[last],
        },
    })
}

/// The page of a solved and analysed deployment. `label` names the file.
pub fn page(label: &str, deployment: &Deployment, report: &FtlReport) -> Result<Page, CliError> {
    let times = &report.run.times;
    let what = format!("{label}: the follow-the-leader error");
    ensure_finite(
        &what,
        std::iter::once(&report.error.value).chain(&report.error.profile),
    )?;
    let d = drawn(
        report,
        drawn_points(deployment.samples).min(FRAME_POINTS),
        label,
    )?;
    let last = times.len() - 1;
    let tip = report.run.solutions[last].tip_position();
    let mut plot = Plot::new();
    plot.add_trace(tip_path(report));
    ghosts(&d, times, &mut plot);
    worst_pair(report, &d, &mut plot);
    let first_animated = plot.data().len();
    let frame_traces = |k: usize| {
        let mut traces = Traces::new();
        traces.push(current_shape(&d, k, times[k], report.error.profile[k]));
        traces.push(tip_marker(
            &report.run.solutions[k].tip_position(),
            times[k],
        ));
        traces
    };
    for trace in frame_traces(last).iter() {
        plot.add_trace(trace.clone());
    }
    // One at a time: `Plot::add_frames` of plotly 0.14.1 adds the first batch twice.
    for k in 0..times.len() {
        plot.add_frame(
            Frame::new()
                .name(k.to_string())
                .traces(vec![first_animated, first_animated + 1])
                .data(frame_traces(k)),
        );
    }
    let mut bounds = Bounds::new();
    for b in &d.shapes {
        bounds.extend(&b.position);
    }
    plot.set_layout(
        scene::layout(&title(label, report), &bounds, &tip)
            .update_menus(vec![buttons()])
            .sliders(vec![slider(times)]),
    );
    plot.set_configuration(
        plotly::Configuration::new()
            .display_logo(false)
            .responsive(true),
    );
    Ok(Page {
        title: format!("{label}: deployment — cannula view"),
        plot,
        data: data(label, deployment, report, &d),
    })
}
