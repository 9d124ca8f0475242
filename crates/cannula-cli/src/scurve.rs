//! The S-curve of `cannula branches --plot` and `cannula reproduce`: tube K's tip angle
//! relative to the other tube's (y, degrees) against tube K's rotation input (x, degrees), as
//! Fig. 4 of the paper draws angles. Each branch (a stretch of the curve of one stability) is
//! one polyline: stable branches solid, unstable ones dashed; folds marked ×.

use std::f64::consts::TAU;

use cannula::analysis::stability::Branches;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::plot::{draw_series_legend, free_corner, legend_size, thinned, Figure, PALETTE};

/// One branch: a stretch of the curve of one stability, (input, relative tip angle) in
/// degrees, in order along the curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The Jacobi test's verdict on the stretch.
    pub stable: bool,
    /// (input, relative tip angle) in degrees.
    pub points: Vec<(f64, f64)>,
}

/// The S-curve figure.
pub struct SCurve {
    title: String,
    x_label: String,
    y_label: String,
    branches: Vec<Branch>,
    /// The folds, (input, relative tip angle) in degrees.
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

/// The curve's points as (input, relative tip angle) in radians, the tip angle made
/// continuous along the curve (each moved by whole turns next to the previous one).
fn curve_points(curve: &Branches) -> Vec<(f64, f64)> {
    let k = curve.tube;
    let mut last: Option<f64> = None;
    curve
        .points
        .iter()
        .map(|p| {
            let raw = relative_tip(&p.tip_angles, k);
            let y = last.map_or(raw, |l| near(raw, l));
            last = Some(y);
            (p.rotation, y)
        })
        .collect()
}

/// The curve cut into branches of one stability, in degrees; neighbouring branches share
/// their end point, so that the curve has no gap.
pub fn branches(curve: &Branches) -> Vec<Branch> {
    let mut out: Vec<Branch> = Vec::new();
    for (p, (x, y)) in curve.points.iter().zip(curve_points(curve)) {
        let pt = (x.to_degrees(), y.to_degrees());
        match out.last_mut() {
            Some(b) if b.stable == p.stable => b.points.push(pt),
            Some(b) => {
                let joint = *b.points.last().unwrap_or(&pt);
                out.push(Branch {
                    stable: p.stable,
                    points: vec![joint, pt],
                });
            }
            None => out.push(Branch {
                stable: p.stable,
                points: vec![pt],
            }),
        }
    }
    out
}

/// The folds in degrees: each fold's relative tip angle moved by whole turns into the period
/// that starts at the curve's first point, its input moved by whole turns next to the
/// curve's input at the point nearest in tip angle.
fn folds(curve: &Branches) -> Vec<(f64, f64)> {
    let pts = curve_points(curve);
    let lo = pts.first().map_or(0.0, |p| p.1);
    curve
        .folds
        .iter()
        .map(|f| {
            let y = relative_tip(&f.tip_angles, curve.tube);
            let y = lo + (y - lo).rem_euclid(TAU);
            let nearest = pts
                .iter()
                .min_by(|a, b| (a.1 - y).abs().total_cmp(&(b.1 - y).abs()))
                .map_or(f.rotation, |p| p.0);
            (near(f.rotation, nearest).to_degrees(), y.to_degrees())
        })
        .collect()
}

impl SCurve {
    /// The same figure under another title.
    pub fn with_title(mut self, title: String) -> Self {
        self.title = title;
        self
    }

    /// The figure of `curve`; `tube` names tube K, `key` the input kind.
    pub fn new(curve: &Branches, tube: &str, key: &str) -> Self {
        SCurve {
            title: format!("Equilibria as {tube} turns ({key})"),
            x_label: format!("{tube}: {key} (°)"),
            y_label: format!("{tube}: tip angle relative to the other tube (°)"),
            branches: branches(curve),
            folds: folds(curve),
        }
    }

    /// The axis ranges (degrees), every point and fold inside with a little room.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let all = self.branches.iter().flat_map(|b| b.points.iter());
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
        ((x0 - px, x1 + px), (y0 - py, y1 + py))
    }
}

impl Figure for SCurve {
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let ((x0, x1), (y0, y1)) = self.ranges();
        let area = root
            .titled(&self.title, ("sans-serif", 22).into_font().color(&BLACK))
            .map_err(err)?;
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        self.draw_branches(&mut chart)?;
        let at = self.legend_corner(&chart)?;
        draw_series_legend(&mut chart, at)
    }
}

/// A chart of the S-curve: degrees on both axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl SCurve {
    /// The branches, each one polyline (stable solid, unstable dashed), and the folds,
    /// labelled for the legend.
    fn draw_branches<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let (stable, unstable) = (PALETTE[0], PALETTE[3]);
        let mut labelled = [false, false];
        for b in &self.branches {
            // One polyline per branch, its points thinned to the pixels they land on.
            let pts = thinned(&b.points, |p| chart.backend_coord(p));
            let anno = if b.stable {
                chart
                    .draw_series(LineSeries::new(pts, stable.stroke_width(3)))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(DashedLineSeries::new(pts, 10, 7, unstable.stroke_width(3)))
                    .map_err(err)?
            };
            let slot = usize::from(!b.stable);
            if !labelled[slot] {
                labelled[slot] = true;
                let (name, color) = if b.stable {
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
        Ok(())
    }

    /// The corner of the legend: one that no branch and no fold crosses (upper left when
    /// every one is).
    fn legend_corner<DB: DrawingBackend>(
        &self,
        chart: &Chart<'_, DB>,
    ) -> Result<SeriesLabelPosition, String> {
        let mut labels = Vec::new();
        for (stable, name) in [(true, "stable"), (false, "UNSTABLE (dashed)")] {
            if self.branches.iter().any(|b| b.stable == stable) {
                labels.push(name);
            }
        }
        if !self.folds.is_empty() {
            labels.push("fold (snap)");
        }
        let mut lines: Vec<Vec<(i32, i32)>> = self
            .branches
            .iter()
            .map(|b| b.points.iter().map(|p| chart.backend_coord(p)).collect())
            .collect();
        for (x, y) in self.folds.iter().map(|p| chart.backend_coord(p)) {
            // The × of each fold: its two strokes.
            lines.push(vec![(x - 7, y - 7), (x + 7, y + 7)]);
            lines.push(vec![(x - 7, y + 7), (x + 7, y - 7)]);
        }
        let plot = chart.plotting_area().get_pixel_range();
        let at = free_corner(
            &plot,
            legend_size(&labels)?,
            &lines,
            &SeriesLabelPosition::UpperLeft,
        );
        Ok(at.unwrap_or(SeriesLabelPosition::UpperLeft))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cannula::analysis::stability::{BranchPoint, Fold};
    use nalgebra::Vector3;

    fn point(rotation: f64, tip: f64, stable: bool) -> BranchPoint {
        BranchPoint {
            rotation,
            tip_angles: vec![Some(0.25), Some(0.25 + tip)],
            stable,
            energy: 0.0,
            measure: 0.0,
            tip_position: Vector3::zeros(),
        }
    }

    /// A curve over one period: the tip angle relative to the other tube's advancing by 2π
    /// (given wrapped to (−π, π], as the library may), the input with it; points 10 to 14
    /// unstable.
    fn curve() -> Branches {
        let n = 40;
        let points = (0..n)
            .map(|i| {
                let theta = 0.5 + TAU * i as f64 / n as f64;
                let wrapped = theta - TAU * (theta / TAU).round();
                point(
                    2.0 + theta + 0.3 * theta.sin(),
                    wrapped,
                    !(10..15).contains(&i),
                )
            })
            .collect();
        Branches {
            tube: 1,
            points,
            folds: vec![Fold {
                rotation: 2.0 + 2.1 + 0.3 * 2.1f64.sin() - TAU,
                tip_angles: vec![Some(0.25), Some(0.25 + 2.1 + TAU)],
            }],
            snaps: Vec::new(),
        }
    }

    #[test]
    fn branches_are_input_and_continuous_tip_angle_in_degrees() {
        let c = curve();
        let b = branches(&c);
        // Stable, unstable, stable: one line each, neighbours sharing their joint.
        assert_eq!(
            b.iter().map(|b| b.stable).collect::<Vec<_>>(),
            [true, false, true]
        );
        assert_eq!(b[0].points.len(), 10);
        assert_eq!(b[1].points.len(), 6);
        assert_eq!(b[2].points.len(), 26);
        assert_eq!(b[0].points.last(), b[1].points.first());
        assert_eq!(b[1].points.last(), b[2].points.first());
        // x is the input, y the relative tip angle, both in degrees; y continuous (the
        // wrapped angles unwrapped), advancing by 360° less one step over the period.
        let all: Vec<(f64, f64)> = b
            .iter()
            .flat_map(|b| b.points.iter().skip(1))
            .copied()
            .collect();
        let first = b[0].points[0];
        assert!((first.0 - (2.5 + 0.3 * 0.5f64.sin()).to_degrees()).abs() < 1e-9);
        assert!((first.1 - 0.5f64.to_degrees()).abs() < 1e-9);
        let mut last = first;
        for p in &all {
            assert!((p.1 - last.1 - 9.0).abs() < 1e-9, "{p:?} after {last:?}");
            last = *p;
        }
        // The fold, given a turn away in both angles, is put on the curve: y within the
        // period, x next to the curve's input there.
        let f = folds(&c);
        assert_eq!(f.len(), 1);
        assert!((f[0].1 - 2.1f64.to_degrees()).abs() < 1e-9, "{f:?}");
        assert!(
            (f[0].0 - (4.1 + 0.3 * 2.1f64.sin()).to_degrees()).abs() < 1e-9,
            "{f:?}"
        );
    }

    #[test]
    fn the_figure_renders_with_degrees_on_both_axes() {
        let fig = SCurve::new(&curve(), "tube 2", "rotation");
        assert!(fig.x_label.ends_with("rotation (°)"), "{}", fig.x_label);
        assert!(fig.y_label.contains("tip angle") && fig.y_label.ends_with("(°)"));
        let r = crate::plot::render(&fig).unwrap();
        assert!(r.svg.contains("UNSTABLE (dashed)") && r.svg.contains("fold (snap)"));
        // One polyline per stable branch, not one per point (the unstable one is drawn as
        // dashes, the legend's sample is two points).
        let doc = roxmltree::Document::parse(&r.svg).unwrap();
        let c = PALETTE[0];
        let stable = format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        let lines: Vec<usize> = doc
            .descendants()
            .filter(|n| n.tag_name().name() == "polyline")
            .filter(|n| n.attribute("stroke") == Some(stable.as_str()))
            .map(|n| {
                n.attribute("points")
                    .map_or(0, |p| p.split_whitespace().count())
            })
            .filter(|&n| n > 2)
            .collect();
        assert_eq!(lines.len(), 2, "{lines:?}");
    }
}
