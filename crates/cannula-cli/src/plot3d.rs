//! The 3-D plot of `cannula design --plot`: the chosen design's solved backbone (one colour
//! per segment, thicker where more tubes overlap), the obstacles as wire spheres, the lumen's
//! centreline, the target and the wanted direction. Axes in mm, equal scales, the robot's z
//! axis (insertion) drawn vertical.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use cannula::io::InputError;
use cannula::study::design::{Design, DesignTask};
use cannula::SolverOptions;

use crate::error::CliError;
use crate::output::reading_length;
use crate::plot::{draw_title, thinned, Figure, PALETTE};

/// The figure of one design.
#[derive(Debug, Clone)]
pub struct DesignFigure {
    title: String,
    /// Lines under the title: the stops and the errors, each tube's base rotation.
    subtitle: Vec<String>,
    /// Backbone segments from the base (mm), each with the number of tubes present.
    segments: Vec<(usize, Vec<[f64; 3]>)>,
    /// Obstacles (centre mm, radius mm).
    spheres: Vec<([f64; 3], f64)>,
    /// Lumen centreline (mm).
    lumen: Vec<[f64; 3]>,
    target: [f64; 3],
    /// The wanted direction's arrow, from the target (mm).
    arrow: Option<[f64; 3]>,
}

fn mm(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x * 1e3, v.y * 1e3, v.z * 1e3]
}

impl DesignFigure {
    /// Solves the design's final configuration and collects what the figure shows; errors
    /// name the task file `label`.
    pub fn new(
        task: &DesignTask,
        d: &Design,
        label: &str,
        options: &SolverOptions,
    ) -> Result<DesignFigure, CliError> {
        let robot = d.robot(task).map_err(|source| InputError::Model {
            file: label.to_owned(),
            source,
        })?;
        let sol = cannula::solve(&robot, &d.configuration(), options).map_err(|source| {
            CliError::Solve {
                file: label.to_owned(),
                source,
            }
        })?;
        let n = d.extension.len();
        let mut segments = Vec::new();
        let mut start = 0.0;
        for m in (0..n).rev() {
            let end = d.extension[m];
            if end > start {
                let pts = (0..=200)
                    .map(|k| mm(&sol.position(start + (end - start) * k as f64 / 200.0)))
                    .collect();
                segments.push((m + 1, pts));
            }
            start = end;
        }
        let length = d.extension[0] * 1e3;
        let arrow = task.target.direction.map(|v| {
            let p = mm(&task.target.point);
            let s = 0.15 * length;
            [p[0] + v.x * s, p[1] + v.y * s, p[2] + v.z * s]
        });
        let rotations: Vec<String> = d
            .names
            .iter()
            .zip(&d.rotation)
            .map(|(n, r)| format!("{n} {:.1}°", r.to_degrees()))
            .collect();
        Ok(DesignFigure {
            title: format!("cannula design: {}", d.names.join(" + ")),
            subtitle: vec![
                format!(
                    "stops at [{}] mm (inner first); tip error {}{}",
                    d.extension
                        .iter()
                        .map(|e| format!("{:.2}", e * 1e3))
                        .collect::<Vec<_>>()
                        .join(", "),
                    reading_length(d.tip_error),
                    d.clearance.map_or(String::new(), |c| format!(
                        ", clearance {:.2} mm",
                        c.value * 1e3
                    ))
                ),
                format!(
                    "base rotations ψ(0): {} (the set turned by {:.1}°)",
                    rotations.join(", "),
                    d.set_rotation.to_degrees()
                ),
            ],
            segments,
            spheres: task
                .obstacles
                .iter()
                .map(|o| (mm(&o.center), o.radius * 1e3))
                .collect(),
            lumen: task
                .lumen
                .as_ref()
                .map_or(Vec::new(), |l| l.centreline.iter().map(mm).collect()),
            target: mm(&task.target.point),
            arrow,
        })
    }

    /// Centre and half-width of a cube holding everything.
    fn cube(&self) -> ([f64; 3], f64) {
        let mut lo = [0.0f64; 3];
        let mut hi = [0.0f64; 3];
        let mut add = |p: &[f64; 3], r: f64| {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a] - r);
                hi[a] = hi[a].max(p[a] + r);
            }
        };
        for (_, pts) in &self.segments {
            pts.iter().for_each(|p| add(p, 0.0));
        }
        self.spheres.iter().for_each(|(c, r)| add(c, *r));
        self.lumen.iter().for_each(|p| add(p, 0.0));
        add(&self.target, 0.0);
        if let Some(a) = &self.arrow {
            add(a, 0.0);
        }
        let c = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let half = (0..3).map(|a| 0.5 * (hi[a] - lo[a])).fold(1.0, f64::max) * 1.05;
        (c, half)
    }
}

/// Plot coordinates: x, robot z (vertical), robot y.
fn plot_xyz(p: &[f64; 3]) -> (f64, f64, f64) {
    (p[0], p[2], p[1])
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The header's height (px): the title and the subtitle's lines.
const HEADER: u32 = 96;

impl Figure for DesignFigure {
    fn size(&self) -> (u32, u32) {
        (900, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (header, body) = root.split_vertically(HEADER);
        draw_title(&header, &self.title)?;
        for (i, line) in self.subtitle.iter().enumerate() {
            header
                .draw_text(
                    line,
                    &("sans-serif", 15).into_font().color(&BLACK),
                    (16, 42 + 24 * i as i32),
                )
                .map_err(err)?;
        }
        let (c, h) = self.cube();
        let mut chart = ChartBuilder::on(&body)
            .margin(20)
            .margin_left(50)
            .margin_bottom(40)
            .build_cartesian_3d(c[0] - h..c[0] + h, c[2] - h..c[2] + h, c[1] - h..c[1] + h)
            .map_err(err)?;
        chart.with_projection(|mut pb| {
            pb.yaw = 0.6;
            pb.pitch = 0.25;
            pb.scale = 0.8;
            pb.into_matrix()
        });
        chart
            .configure_axes()
            .light_grid_style(BLACK.mix(0.1))
            .max_light_lines(4)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        self.draw_scene(&mut chart)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        let project = |p: (f64, f64, f64)| chart.as_coord_spec().translate(&p);
        axis_labels(&body, ([c[0], c[2], c[1]], h), project)
    }
}

/// A chart of the 3-D figure.
type Chart3d<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::ranged3d::Cartesian3d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

impl DesignFigure {
    /// The lumen, the obstacles, the backbone, the target, the wanted direction and the base,
    /// each labelled for the legend.
    fn draw_scene<DB: DrawingBackend>(&self, chart: &mut Chart3d<'_, DB>) -> Result<(), String> {
        if !self.lumen.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    self.lumen.iter().map(plot_xyz),
                    RGBColor(150, 150, 150).stroke_width(2),
                ))
                .map_err(err)?
                .label("lumen centreline")
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        RGBColor(150, 150, 150).stroke_width(2),
                    )
                });
        }
        for (i, (center, r)) in self.spheres.iter().enumerate() {
            let color = PALETTE[3].mix(0.55);
            for (j, ring) in wire_sphere(center, *r).into_iter().enumerate() {
                let s = chart
                    .draw_series(LineSeries::new(ring, color.stroke_width(1)))
                    .map_err(err)?;
                if i == 0 && j == 0 {
                    s.label("obstacles").legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[3].stroke_width(2))
                    });
                }
            }
        }
        for (tubes, pts) in &self.segments {
            let color = PALETTE[(tubes - 1) % PALETTE.len()];
            let style = color.stroke_width(1 + 2 * *tubes as u32);
            let pts: Vec<(f64, f64, f64)> = pts.iter().map(plot_xyz).collect();
            let pts = thinned(&pts, |p| chart.as_coord_spec().translate(p));
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(err)?
                .label(if *tubes == 1 {
                    "innermost tube alone".to_string()
                } else {
                    format!("{tubes} tubes overlapped")
                })
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                plot_xyz(&self.target),
                5,
                BLACK.filled(),
            )))
            .map_err(err)?
            .label("target")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
        if let Some(a) = &self.arrow {
            chart
                .draw_series(LineSeries::new(
                    [plot_xyz(&self.target), plot_xyz(a)],
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?
                .label("wanted direction")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (0.0, 0.0, 0.0),
                4,
                PALETTE[2].filled(),
            )))
            .map_err(err)?
            .label("base (s = 0)")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, PALETTE[2].filled()));
        Ok(())
    }
}

/// The names of the three axes, each beside the middle of the edge of the cube
/// (`centre`, `half`-width, plot coordinates) that plotters draws its ticks on — the lowest
/// on screen of the four edges along x and along the robot's y, the leftmost along the
/// vertical robot z — and outside it, past the tick labels. `project` maps plot coordinates
/// to backend pixels.
fn axis_labels<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    (centre, half): ([f64; 3], f64),
    project: impl Fn((f64, f64, f64)) -> (i32, i32),
) -> Result<(), String> {
    let (bx, by) = body.get_base_pixel();
    let mid = project((centre[0], centre[1], centre[2]));
    let names = ["x (mm)", "z (mm), insertion", "y (mm)"];
    for (axis, name) in names.iter().enumerate() {
        // The midpoints of the four edges along `axis`, on screen.
        let edges = (0..4).map(|k| {
            let mut p = centre;
            let others: Vec<usize> = (0..3).filter(|&a| a != axis).collect();
            p[others[0]] += if k & 1 == 0 { -half } else { half };
            p[others[1]] += if k & 2 == 0 { -half } else { half };
            project((p[0], p[1], p[2]))
        });
        let edge = if axis == 1 {
            edges.min_by_key(|q| q.0)
        } else {
            edges.max_by_key(|q| q.1)
        };
        let Some(q) = edge else { continue };
        let (dx, dy) = (f64::from(q.0 - mid.0), f64::from(q.1 - mid.1));
        let n = dx.hypot(dy).max(1.0);
        let out = if axis == 1 { 62.0 } else { 46.0 };
        let at = (
            q.0 - bx + (out * dx / n) as i32,
            q.1 - by + (out * dy / n) as i32,
        );
        let font = ("sans-serif", 15).into_font().color(&BLACK);
        let style = if axis == 1 {
            font.transform(FontTransform::Rotate270)
                .pos(Pos::new(HPos::Center, VPos::Center))
        } else {
            font.pos(Pos::new(HPos::Center, VPos::Center))
        };
        body.draw_text(name, &style, at).map_err(err)?;
    }
    Ok(())
}

/// Rings of a wire sphere: 5 latitudes and 6 meridians, in plot coordinates.
fn wire_sphere(c: &[f64; 3], r: f64) -> Vec<Vec<(f64, f64, f64)>> {
    use std::f64::consts::PI;
    let mut rings = Vec::new();
    let ring = |f: &dyn Fn(f64) -> [f64; 3]| -> Vec<(f64, f64, f64)> {
        (0..=48)
            .map(|k| plot_xyz(&f(2.0 * PI * k as f64 / 48.0)))
            .collect()
    };
    for i in 1..=5 {
        let lat = -PI / 2.0 + PI * i as f64 / 6.0;
        let (rz, z) = (r * lat.cos(), r * lat.sin());
        rings.push(ring(&|a: f64| {
            [c[0] + rz * a.cos(), c[1] + rz * a.sin(), c[2] + z]
        }));
    }
    for j in 0..6 {
        let lon = PI * j as f64 / 6.0;
        rings.push(ring(&|a: f64| {
            [
                c[0] + r * a.cos() * lon.cos(),
                c[1] + r * a.cos() * lon.sin(),
                c[2] + r * a.sin(),
            ]
        }));
    }
    rings
}
