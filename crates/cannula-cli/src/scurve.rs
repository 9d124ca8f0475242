//! The S-curve of `cannula branches --plot`: tube K's rotation input against its tip angle
//! relative to the other tube's, stable parts solid, unstable parts dashed, folds marked.

use std::f64::consts::TAU;

use cannula::analysis::stability::Branches;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{draw_series_legend, Figure, PALETTE};

/// One stretch of the curve of one stability.
struct Run {
    stable: bool,
    points: Vec<(f64, f64)>,
}

/// The S-curve figure.
pub struct SCurve {
    title: String,
    x_label: String,
    y_label: String,
    runs: Vec<Run>,
    folds: Vec<(f64, f64)>,
}

/// Tube K's tip angle relative to the other present tube's (rad).
fn relative_tip(tips: &[Option<f64>], k: usize) -> f64 {
    let other = tips
        .iter()
        .enumerate()
        .find(|&(i, t)| i != k && t.is_some())
        .and_then(|(_, t)| *t)
        .unwrap_or(0.0);
    tips[k].unwrap_or(0.0) - other
}

/// `x` moved by whole turns to within half a turn of `near`.
fn near(x: f64, near: f64) -> f64 {
    x - TAU * ((x - near) / TAU).round()
}

impl SCurve {
    /// The same figure under another title.
    pub fn with_title(mut self, title: String) -> Self {
        self.title = title;
        self
    }

    /// The figure of `curve`; `tube` names tube K, `key` the input kind.
    pub fn new(curve: &Branches, tube: &str, key: &str) -> Self {
        let k = curve.tube;
        let mut runs: Vec<Run> = Vec::new();
        let mut last_x: Option<f64> = None;
        for p in &curve.points {
            let raw = relative_tip(&p.tip_angles, k);
            let x = last_x.map_or(raw, |l| near(raw, l));
            last_x = Some(x);
            let pt = (x, p.rotation);
            match runs.last_mut() {
                Some(r) if r.stable == p.stable => r.points.push(pt),
                Some(r) => {
                    // Join the stretches so that the curve has no gap.
                    let joint = *r.points.last().unwrap_or(&pt);
                    runs.push(Run {
                        stable: p.stable,
                        points: vec![joint, pt],
                    });
                }
                None => runs.push(Run {
                    stable: p.stable,
                    points: vec![pt],
                }),
            }
        }
        let first_x = curve
            .points
            .first()
            .map(|p| relative_tip(&p.tip_angles, k))
            .unwrap_or(0.0);
        let lo = first_x;
        let folds = curve
            .folds
            .iter()
            .map(|f| {
                // Folds lie within the period that starts at the first point.
                let x = relative_tip(&f.tip_angles, k);
                let x = lo + (x - lo).rem_euclid(TAU);
                let y = nearest_rotation(curve, x, f.rotation);
                (x, y)
            })
            .collect();
        SCurve {
            title: format!("Equilibria as {tube} turns ({key})"),
            x_label: format!("{tube}: tip angle relative to the other tube (rad)"),
            y_label: format!("{tube}: {key} (rad)"),
            runs,
            folds,
        }
    }
}

/// The fold's input moved by whole turns next to the curve's input at the nearest point.
fn nearest_rotation(curve: &Branches, x: f64, rotation: f64) -> f64 {
    let k = curve.tube;
    let mut best = (f64::INFINITY, rotation);
    let mut last: Option<f64> = None;
    for p in &curve.points {
        let raw = relative_tip(&p.tip_angles, k);
        let px = last.map_or(raw, |l| near(raw, l));
        last = Some(px);
        if (px - x).abs() < best.0 {
            best = ((px - x).abs(), near(rotation, p.rotation));
        }
    }
    best.1
}

impl Figure for SCurve {
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let all = self.runs.iter().flat_map(|r| r.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in all.chain(self.folds.iter()) {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 >= x1 || x0.is_nan() || x1.is_nan() {
            (x0, x1) = (x0 - 1.0, x0 + 1.0);
        }
        if y0 >= y1 || y0.is_nan() || y1.is_nan() {
            (y0, y1) = (y0 - 1.0, y0 + 1.0);
        }
        let (px, py) = (0.04 * (x1 - x0), 0.05 * (y1 - y0));
        let area = root
            .titled(&self.title, ("sans-serif", 22).into_font().color(&BLACK))
            .map_err(err)?;
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0 - px..x1 + px, y0 - py..y1 + py)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let (stable, unstable) = (PALETTE[0], PALETTE[3]);
        let mut labelled = [false, false];
        for r in &self.runs {
            let anno = if r.stable {
                chart
                    .draw_series(LineSeries::new(
                        r.points.iter().copied(),
                        stable.stroke_width(3),
                    ))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(DashedLineSeries::new(
                        r.points.iter().copied(),
                        8,
                        6,
                        unstable.stroke_width(3),
                    ))
                    .map_err(err)?
            };
            let slot = usize::from(!r.stable);
            if !labelled[slot] {
                labelled[slot] = true;
                let (name, color) = if r.stable {
                    ("stable", stable)
                } else {
                    ("UNSTABLE (dashed)", unstable)
                };
                anno.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
            }
        }
        if !self.folds.is_empty() {
            chart
                .draw_series(
                    self.folds
                        .iter()
                        .map(|&p| Cross::new(p, 7, BLACK.stroke_width(3))),
                )
                .map_err(err)?
                .label("fold (snap)")
                .legend(|(x, y)| Cross::new((x + 12, y), 6, BLACK.stroke_width(2)));
        }
        draw_series_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}
