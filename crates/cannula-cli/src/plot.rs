//! Plots for `cannula reproduce` and `cannula sweep`, drawn with plotters into SVG text and PNG
//! bytes in memory (written to disk by the caller, atomically).
//!
//! Text in the PNGs is rasterised by plotters' `ab_glyph` font backend from DejaVu Sans, which
//! is embedded in the binary (the `dejavu` crate), so plots need no system font, fontconfig or
//! FreeType: they render the same on a bare machine. The SVGs name the `sans-serif` family and
//! leave the glyphs to the viewer.

use std::sync::OnceLock;

mod raster;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::MultiLineText;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root` (already cleared to white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// A figure as SVG text and PNG bytes.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The SVG document.
    pub svg: String,
    /// The PNG file.
    pub png: Vec<u8>,
}

/// Registers the embedded font with plotters, once.
fn fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bad = |_| "the embedded font could not be loaded".to_owned();
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .map_err(bad)?;
        plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold())
            .map_err(bad)?;
        Ok(())
    })
    .clone()
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Font size of the legend's text.
const LEGEND_FONT: u32 = 15;
/// Padding inside the legend's box (px).
const LEGEND_MARGIN: i32 = 10;
/// Width of the legend's sample of each line (plotters' default, px).
const LEGEND_SAMPLE: i32 = 30;
/// Distance of the legend's box from the plotting area's edges (plotters', px).
const LEGEND_INSET: i32 = 5;
/// Clearance kept between the legend's box and any line (px).
const LEGEND_CLEARANCE: i32 = 4;

/// The legend of every line chart: a white box with a grey border at `at`.
pub fn draw_series_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    at: SeriesLabelPosition,
) -> Result<(), String>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(at)
        .label_font(("sans-serif", LEGEND_FONT))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .margin(LEGEND_MARGIN as u32)
        .draw()
        .map_err(err)
}

/// The size (px) of the box [`draw_series_legend`] draws for `labels`, as plotters lays it
/// out: the text's lines, the line samples and the padding.
pub fn legend_size(labels: &[&str]) -> Result<(i32, i32), String> {
    let font: TextStyle = ("sans-serif", LEGEND_FONT).into();
    let mut text = MultiLineText::<_, &str>::new((0, 0), &font);
    for l in labels {
        text.push_line(*l);
    }
    let (w, h) = text.estimate_dimension().map_err(err)?;
    Ok((w + LEGEND_SAMPLE + 2 * LEGEND_MARGIN, h + 2 * LEGEND_MARGIN))
}

/// Whether the segment `a`–`b` passes through the rectangle `[x0, x1] × [y0, y1]`
/// (Liang–Barsky clipping of the segment's parameter to the rectangle's four slabs).
fn segment_hits(a: (i32, i32), b: (i32, i32), r: [i32; 4]) -> bool {
    let (ax, ay) = (f64::from(a.0), f64::from(a.1));
    let (dx, dy) = (f64::from(b.0) - ax, f64::from(b.1) - ay);
    let [x0, x1, y0, y1] = r.map(f64::from);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, ax - x0), (dx, x1 - ax), (-dy, ay - y0), (dy, y1 - ay)] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t0 <= t1
}

/// The corners tried for a legend, `preferred` first.
fn corners(preferred: &SeriesLabelPosition) -> [SeriesLabelPosition; 4] {
    use SeriesLabelPosition::*;
    match preferred {
        UpperRight => [UpperRight, UpperLeft, LowerRight, LowerLeft],
        LowerLeft => [LowerLeft, LowerRight, UpperLeft, UpperRight],
        LowerRight => [LowerRight, LowerLeft, UpperRight, UpperLeft],
        _ => [UpperLeft, UpperRight, LowerLeft, LowerRight],
    }
}

/// The first corner of the plotting area `plot` (backend pixels), `preferred` first, where a
/// legend box of `size` crosses none of `lines` (polylines in backend pixels, markers
/// included as single points) with [`LEGEND_CLEARANCE`] to spare; `None` when every corner
/// is crossed.
pub fn free_corner(
    plot: &(std::ops::Range<i32>, std::ops::Range<i32>),
    size: (i32, i32),
    lines: &[Vec<(i32, i32)>],
    preferred: &SeriesLabelPosition,
) -> Option<SeriesLabelPosition> {
    use SeriesLabelPosition::*;
    let (xs, ys) = plot;
    let (w, h) = size;
    corners(preferred).into_iter().find(|c| {
        let x = match c {
            UpperLeft | LowerLeft => xs.start + LEGEND_INSET,
            _ => xs.end - w - LEGEND_INSET,
        };
        let y = match c {
            UpperLeft | UpperRight => ys.start + LEGEND_INSET,
            _ => ys.end - h - LEGEND_INSET,
        };
        let c = LEGEND_CLEARANCE;
        let r = [x - c, x + w + c, y - c, y + h + c];
        !lines.iter().any(|l| match l.as_slice() {
            [p] => segment_hits(*p, *p, r),
            l => l.windows(2).any(|s| segment_hits(s[0], s[1], r)),
        })
    })
}

/// The points of a polyline kept for drawing (by `pixel`, the chart's mapping to whole
/// pixels): first each one at least [`MIN_STEP`] pixels from the last kept (the first and the
/// last always kept), then only those the line needs to stay within [`TOLERANCE`] pixels of
/// the others (Ramer–Douglas–Peucker). plotters fills a line wider than a pixel as one polygon
/// around the whole polyline at whole pixels: points closer than its rounding fold it into
/// blotches, and many short chords between rounded points make it wiggle; thinned, the line
/// is drawn smooth. The figure's data are not changed, only which of them are joined.
pub fn thinned<P: Copy>(points: &[P], pixel: impl Fn(&P) -> (i32, i32)) -> Vec<P> {
    let mut spaced: Vec<(P, (f64, f64))> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let q = pixel(p);
        let q = (f64::from(q.0), f64::from(q.1));
        let far = spaced
            .last()
            .map_or(true, |(_, l)| (q.0 - l.0).hypot(q.1 - l.1) >= MIN_STEP);
        if far {
            spaced.push((*p, q));
        } else if i + 1 == points.len() {
            // The last point ends the line: it replaces a kept point too close to it.
            if spaced.len() > 1 {
                spaced.pop();
            }
            spaced.push((*p, q));
        }
    }
    let mut keep = vec![false; spaced.len()];
    if let Some(k) = keep.last_mut() {
        *k = true;
    }
    if let Some(k) = keep.first_mut() {
        *k = true;
    }
    let mut stack = vec![(0, spaced.len().saturating_sub(1))];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (spaced[a].1, spaced[b].1);
        let far = (a + 1..b)
            .map(|i| (i, distance_to_segment(spaced[i].1, pa, pb)))
            .max_by(|x, y| x.1.total_cmp(&y.1));
        if let Some((i, d)) = far {
            if d > TOLERANCE {
                keep[i] = true;
                stack.push((a, i));
                stack.push((i, b));
            }
        }
    }
    spaced
        .into_iter()
        .zip(keep)
        .filter_map(|((p, _), k)| k.then_some(p))
        .collect()
}

/// Distance (px) of `p` from the segment `a`–`b`.
fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// Smallest distance (px) between the points of a line as drawn ([`thinned`]).
const MIN_STEP: f64 = 3.0;

/// Largest distance (px) of a point left out of a line as drawn from the line ([`thinned`]).
const TOLERANCE: f64 = 0.75;

/// A figure's title at the top left of `area`.
pub fn draw_title<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<(), String> {
    area.draw_text(
        title,
        &("sans-serif", 22).into_font().color(&BLACK),
        (16, 10),
    )
    .map_err(err)
}

/// Draws `fig` as SVG and as PNG (antialiased: drawn at [`raster::FACTOR`] times the size
/// and averaged down, [`raster`]).
pub fn render(fig: &impl Figure) -> Result<Rendered, String> {
    fonts()?;
    let (w, h) = fig.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    let k = raster::FACTOR as usize;
    let mut big = vec![0u8; w as usize * h as usize * 3 * k * k];
    {
        let root = raster::Supersampled::new(&mut big, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
    let rgb = raster::downsample(&big, (w, h));
    let mut png = Vec::new();
    {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&rgb, w, h, image::ColorType::Rgb8)
            .map_err(err)?;
    }
    Ok(Rendered { svg, png })
}

/// Colours of successive series.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// One line of a [`LineChart`].
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text.
    pub name: String,
    /// (x, y) points in plot units.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
}

/// A chart of lines with markers, linear axes, a legend.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// Caption above the chart.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Line>,
    /// A second line of text under the caption, if any.
    pub subtitle: Option<String>,
    /// Where the legend goes.
    pub legend_at: SeriesLabelPosition,
}

/// A range around `lo..hi` with 5 % room on each side, never empty. With `from_zero` the
/// range starts at 0 when the data start close to it (0 ≤ lo ≤ 10 % of the span): a chart
/// of values that start near 0 keeps its origin, one of values far from 0 is scaled to
/// them, so that a change small against the values (4 µm on 80 mm) fills the axis.
pub fn padded(lo: f64, hi: f64, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = if lo.is_finite() && hi.is_finite() && lo <= hi {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if hi == 0.0 { 1.0 } else { hi.abs() * 0.1 };
        lo -= d;
        hi += d;
    }
    let pad = 0.05 * (hi - lo);
    let near_zero = from_zero && lo >= 0.0 && lo <= 0.1 * (hi - lo);
    (if near_zero { 0.0 } else { lo - pad }, hi + pad)
}

/// The smallest and largest x and y of `points`.
fn extent_2d<'a>(points: impl Iterator<Item = &'a (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    ((x0, x1), (y0, y1))
}

/// Width (px) of the y axis' label area for the ticks plotters draws on `y0..y1`: the
/// widest tick label, the axis' description and room between them.
fn y_label_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (y0, y1): (f64, f64),
    label_size: u32,
) -> u32 {
    let font: TextStyle = ("sans-serif", label_size).into();
    let widest = RangedCoordf64::from(y0..y1)
        .key_points(10)
        .into_iter()
        .map(|y| area.estimate_text_size(&tick(y), &font).map_or(0, |s| s.0))
        .max()
        .unwrap_or(0);
    (widest + 44).max(72)
}

/// The chart area under a title and an optional subtitle.
fn titled_area<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: Option<&str>,
) -> Result<DrawingArea<DB, Shift>, String> {
    let area = root
        .titled(title, ("sans-serif", 22).into_font().color(&BLACK))
        .map_err(err)?;
    Ok(match subtitle {
        Some(sub) => {
            let (top, rest) = area.split_vertically(22);
            let style = ("sans-serif", 14)
                .into_font()
                .color(&RGBColor(90, 90, 90))
                .pos(Pos::new(HPos::Center, VPos::Top));
            let w = top.dim_in_pixel().0 as i32;
            top.draw_text(sub, &style, (w / 2, 2)).map_err(err)?;
            rest
        }
        None => area,
    })
}

impl Figure for LineChart {
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = titled_area(root, &self.title, self.subtitle.as_deref())?;
        let (xs, ys) = self.ranges();
        let (ys, at) = self.place_legend(&area, xs, ys)?;
        let mut chart = self.build(&area, xs, ys)?;
        let mesh = Mesh {
            x: &self.x_label,
            y: &self.y_label,
            label_size: 14,
            desc_size: 16,
            light: RGBColor(235, 235, 235),
            ticks: None,
        };
        mesh.draw(&mut chart)?;
        for line in &self.lines {
            draw_line(&mut chart, line, true)?;
        }
        draw_series_legend(&mut chart, at.unwrap_or(self.legend_at.clone()))
    }
}

impl LineChart {
    /// The axis ranges: every point, padded; y from 0 when the values start near 0
    /// ([`padded`]).
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let ((x0, x1), (y0, y1)) = extent_2d(self.lines.iter().flat_map(|l| l.points.iter()));
        (padded(x0, x1, false), padded(y0, y1, true))
    }

    /// Where the legend goes on `area` over `xs` × `ys`: in a corner no line crosses, the
    /// preferred one first; when every corner is crossed the y axis is extended upwards, a
    /// legend's height at a time (three times at most), to make room above the data.
    /// Returns the y range and the corner (`None`: none free, use the preferred one).
    fn place_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        xs: (f64, f64),
        mut ys: (f64, f64),
    ) -> Result<((f64, f64), Option<SeriesLabelPosition>), String> {
        let names: Vec<&str> = self.lines.iter().map(|l| l.name.as_str()).collect();
        let legend = legend_size(&names)?;
        for _ in 0..4 {
            let chart = self.build(area, xs, ys)?;
            let lines: Vec<Vec<(i32, i32)>> = self
                .lines
                .iter()
                .map(|l| l.points.iter().map(|p| chart.backend_coord(p)).collect())
                .collect();
            let plot = chart.plotting_area().get_pixel_range();
            if let Some(at) = free_corner(&plot, legend, &lines, &self.legend_at) {
                return Ok((ys, Some(at)));
            }
            let h = f64::from((plot.1.end - plot.1.start).max(1));
            ys.1 += (ys.1 - ys.0) * f64::from(legend.1 + 2 * LEGEND_INSET) / h;
        }
        Ok((ys, None))
    }

    /// The chart on `area` over `xs` × `ys`, its y label area as wide as its ticks need.
    fn build<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        xs: (f64, f64),
        ys: (f64, f64),
    ) -> Result<Chart<'a, DB>, String> {
        ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(y_label_width(area, ys, 14))
            .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
            .map_err(err)
    }
}

/// One line of a chart with its markers; labelled for the legend when `legend`.
fn draw_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    line: &Line,
    legend: bool,
) -> Result<(), String> {
    let color = line.color;
    let pts = thinned(&line.points, |p| chart.backend_coord(p));
    let anno = chart
        .draw_series(LineSeries::new(pts, color.stroke_width(2)))
        .map_err(err)?;
    if legend {
        anno.label(&line.name).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
        });
    }
    chart
        .draw_series(
            line.points
                .iter()
                .map(|&p| Circle::new(p, 3, color.filled())),
        )
        .map_err(err)?;
    Ok(())
}

/// A [`LineChart`] drawn as one panel per line, stacked, sharing the x axis: each panel's y
/// axis is scaled to its own line ([`padded`], from 0 only when its values start near 0)
/// and labelled with the line's name and `unit`, so that lines of very different values
/// (a tip's x, y and z) each show their own changes. No legend: the panels' labels name the
/// lines.
#[derive(Debug, Clone)]
pub struct Stacked {
    /// The chart: its title, subtitle, x label and lines (its y label and legend position are
    /// not used).
    pub chart: LineChart,
    /// The unit of every line's values, for the panels' labels (`mm`).
    pub unit: String,
}

impl Stacked {
    /// Each panel's y range: its line's values, [`padded`].
    fn panel_ranges(&self) -> Vec<(f64, f64)> {
        self.chart
            .lines
            .iter()
            .map(|l| {
                let (_, (y0, y1)) = extent_2d(l.points.iter());
                padded(y0, y1, true)
            })
            .collect()
    }
}

/// Height (px) of one panel of a [`Stacked`] chart.
const STACKED_PANEL: u32 = 230;

impl Figure for Stacked {
    fn size(&self) -> (u32, u32) {
        let n = self.chart.lines.len().max(1) as u32;
        (900, 80 + n * STACKED_PANEL + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let c = &self.chart;
        let area = titled_area(root, &c.title, c.subtitle.as_deref())?;
        let ((x0, x1), _) = extent_2d(c.lines.iter().flat_map(|l| l.points.iter()));
        let xs = padded(x0, x1, false);
        let n = c.lines.len().max(1);
        let (_, h) = area.dim_in_pixel();
        // The last panel also holds the x axis' ticks and label.
        let bottom = 48;
        let panel = (h.saturating_sub(bottom) / n as u32).max(1);
        let mut rest = area;
        let ranges = self.panel_ranges();
        let label_width = ranges
            .iter()
            .map(|&r| y_label_width(&rest, r, 13))
            .max()
            .unwrap_or(72);
        for (i, (line, ys)) in c.lines.iter().zip(&ranges).enumerate() {
            let last = i + 1 == n;
            let (cell, below) = rest.split_vertically(panel + if last { bottom } else { 0 });
            rest = below;
            let mut chart = ChartBuilder::on(&cell)
                .margin_left(12)
                .margin_right(12)
                .margin_top(8)
                .x_label_area_size(if last { bottom } else { 0 })
                .y_label_area_size(label_width)
                .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
                .map_err(err)?;
            let y = format!("{} ({})", line.name, self.unit);
            let mesh = Mesh {
                x: if last { &c.x_label } else { "" },
                y: &y,
                label_size: 13,
                desc_size: 15,
                light: RGBColor(235, 235, 235),
                ticks: Some(6),
            };
            mesh.draw(&mut chart)?;
            draw_line(&mut chart, line, false)?;
        }
        Ok(())
    }
}

/// One robot shape of a [`ShapeFigure`], positions in mm.
#[derive(Debug, Clone)]
pub struct ShapePanel {
    /// Title of the row.
    pub title: String,
    /// The overlapped (two-tube) part, from s = 0.
    pub overlapped: Vec<[f64; 3]>,
    /// The single-tube part, to the tip.
    pub single: Vec<[f64; 3]>,
    /// Tip positions along the deployment, drawn as dots (on the shape when it follows the
    /// leader).
    pub tips: Vec<[f64; 3]>,
}

/// Robot shapes in three orthogonal projections (x–z, y–z, x–y), one row per shape, every
/// panel at the same scale (equal axis units in every panel and direction).
#[derive(Debug, Clone)]
pub struct ShapeFigure {
    /// Caption of the figure.
    pub title: String,
    /// The shapes.
    pub panels: Vec<ShapePanel>,
}

const PANEL: u32 = 300;
const ROW_TITLE: u32 = 26;
const HEADER: u32 = 70;
const LABEL_LEFT: u32 = 52;
const LABEL_BOTTOM: u32 = 40;
const PANEL_MARGIN: u32 = 8;

/// The projections: (horizontal axis, vertical axis, name).
const VIEWS: [(usize, usize, &str); 3] = [(0, 2, "x–z"), (1, 2, "y–z"), (0, 1, "x–y")];
const AXES: [&str; 3] = ["x", "y", "z"];

impl Figure for ShapeFigure {
    fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().max(1) as u32;
        (
            3 * (PANEL + LABEL_LEFT + 2 * PANEL_MARGIN),
            HEADER + rows * (ROW_TITLE + PANEL + LABEL_BOTTOM + 2 * PANEL_MARGIN),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (header, body) = root.split_vertically(HEADER);
        draw_title(&header, &self.title)?;
        draw_legend(&header)?;
        // One scale for every panel: the largest extent of any shape in any direction.
        let mut half = 0.0f64;
        for p in &self.panels {
            for (a, b, _) in VIEWS {
                for axis in [a, b] {
                    let (lo, hi) = extent(p, axis);
                    half = half.max((hi - lo) / 2.0);
                }
            }
        }
        let half = if half > 0.0 { half * 1.08 } else { 1.0 };
        let rows = body.split_evenly((self.panels.len().max(1), 1));
        for (p, row) in self.panels.iter().zip(rows) {
            let (title, row) = row.split_vertically(ROW_TITLE);
            title
                .draw_text(
                    &p.title,
                    &("sans-serif", 17).into_font().color(&BLACK),
                    (16, 6),
                )
                .map_err(err)?;
            for (&view, cell) in VIEWS.iter().zip(row.split_evenly((1, 3))) {
                draw_view(&cell, p, view, half)?;
            }
        }
        Ok(())
    }
}

/// The legend of the line styles of a [`ShapeFigure`], in its header.
fn draw_legend<DB: DrawingBackend>(header: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let legend_y = 48;
    let items: [(&str, ShapeStyle); 3] = [
        ("overlapped (two tubes)", PALETTE[0].stroke_width(5)),
        ("inner tube alone", PALETTE[3].stroke_width(2)),
        ("tip along the deployment", BLACK.filled()),
    ];
    let mut x = 16;
    for (name, style) in items {
        if style.filled {
            header
                .draw(&Circle::new((x + 15, legend_y), 3, style))
                .map_err(err)?;
        } else {
            header
                .draw(&PathElement::new(
                    vec![(x, legend_y), (x + 30, legend_y)],
                    style,
                ))
                .map_err(err)?;
        }
        header
            .draw_text(
                name,
                &("sans-serif", 14).into_font().color(&BLACK),
                (x + 38, legend_y - 8),
            )
            .map_err(err)?;
        x += 38 + 9 * name.len() as i32 + 24;
    }
    Ok(())
}

/// One projection `(a, b, name)` of a shape, centred, `half` mm from the centre to each side.
fn draw_view<DB: DrawingBackend>(
    cell: &DrawingArea<DB, Shift>,
    p: &ShapePanel,
    (a, b, view): (usize, usize, &str),
    half: f64,
) -> Result<(), String> {
    let (ca, cb) = (center(p, a), center(p, b));
    let mut chart = ChartBuilder::on(cell)
        .margin(PANEL_MARGIN)
        .x_label_area_size(LABEL_BOTTOM)
        .y_label_area_size(LABEL_LEFT)
        .build_cartesian_2d(ca - half..ca + half, cb - half..cb + half)
        .map_err(err)?;
    let (x, y) = (format!("{} (mm)", AXES[a]), format!("{} (mm)", AXES[b]));
    let mesh = Mesh {
        x: &x,
        y: &y,
        label_size: 12,
        desc_size: 13,
        light: RGBColor(240, 240, 240),
        ticks: Some(5),
    };
    mesh.draw(&mut chart)?;
    let proj = |q: &[f64; 3]| (q[a], q[b]);
    for (part, style) in [
        (&p.overlapped, PALETTE[0].stroke_width(5)),
        (&p.single, PALETTE[3].stroke_width(2)),
    ] {
        let pts: Vec<(f64, f64)> = part.iter().map(proj).collect();
        let pts = thinned(&pts, |q| chart.backend_coord(q));
        chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(err)?;
    }
    chart
        .draw_series(
            p.tips
                .iter()
                .map(|q| Circle::new(proj(q), 2, BLACK.filled())),
        )
        .map_err(err)?;
    chart
        .plotting_area()
        .draw(&Text::new(
            format!("{view} view"),
            (ca - half * 0.95, cb + half * 0.95),
            ("sans-serif", 12)
                .into_font()
                .color(&RGBColor(110, 110, 110)),
        ))
        .map_err(err)?;
    Ok(())
}

/// A chart on f64 axes.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The grid, ticks and axis labels of a chart: one style for every plot.
struct Mesh<'a> {
    /// Label of the x axis.
    x: &'a str,
    /// Label of the y axis.
    y: &'a str,
    /// Font size of the tick labels.
    label_size: u32,
    /// Font size of the axis labels.
    desc_size: u32,
    /// Colour of the fine grid.
    light: RGBColor,
    /// Ticks per axis, when not plotters' default.
    ticks: Option<usize>,
}

impl Mesh<'_> {
    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> Result<(), String> {
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(self.x)
            .y_desc(self.y)
            .label_style(("sans-serif", self.label_size))
            .axis_desc_style(("sans-serif", self.desc_size))
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .light_line_style(self.light);
        if let Some(n) = self.ticks {
            mesh.x_labels(n).y_labels(n);
        }
        mesh.draw().map_err(err)
    }
}

/// A tick label: as few decimals as the value needs (up to 6), no "-0".
fn tick(x: f64) -> String {
    for d in 0..6 {
        let s = format!("{x:.d$}");
        if (s.parse::<f64>().unwrap_or(x) - x).abs() <= 1e-9 * x.abs().max(1e-12) {
            return crate::output::fixed(x, d);
        }
    }
    crate::output::fixed(x, 6)
}

fn points(p: &ShapePanel) -> impl Iterator<Item = &[f64; 3]> {
    p.overlapped.iter().chain(&p.single).chain(&p.tips)
}

fn extent(p: &ShapePanel, axis: usize) -> (f64, f64) {
    points(p).fold((f64::MAX, f64::MIN), |(lo, hi), q| {
        (lo.min(q[axis]), hi.max(q[axis]))
    })
}

fn center(p: &ShapePanel, axis: usize) -> f64 {
    let (lo, hi) = extent(p, axis);
    if lo <= hi {
        (lo + hi) / 2.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart(lines: Vec<Vec<(f64, f64)>>, at: SeriesLabelPosition) -> LineChart {
        LineChart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            lines: lines
                .into_iter()
                .enumerate()
                .map(|(i, points)| Line {
                    name: format!("line {i}"),
                    points,
                    color: PALETTE[i],
                })
                .collect(),
            subtitle: None,
            legend_at: at,
        }
    }

    #[test]
    fn y_ranges_are_scaled_to_the_data() {
        // Values far from 0: the axis hugs them, 5 % room on each side, so a 4 µm change
        // (in mm) fills 10/11 of it.
        let (lo, hi) = padded(2.520, 2.524, true);
        assert!(
            (lo - 2.5198).abs() < 1e-12 && (hi - 2.5242).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert!(0.004 / (hi - lo) > 0.9);
        // Values from 0, or close to it: the axis starts at 0.
        assert_eq!(padded(0.0, 2.5, true).0, 0.0);
        assert_eq!(padded(0.2, 2.5, true).0, 0.0);
        assert!(padded(0.3, 2.5, true).0 > 0.0);
        // Negative values, and the x axis: never floored.
        assert!(padded(-1.0, 1.0, true).0 < -1.0);
        assert!(padded(0.0, 1.0, false).0 < 0.0);
        // A constant, and nothing finite: never an empty range.
        let (lo, hi) = padded(80.0, 80.0, true);
        assert!(lo < 80.0 && hi > 80.0);
        let (lo, hi) = padded(f64::MAX, f64::MIN, true);
        assert!(lo < hi);
        // A chart of a tip 80 mm up that moves 4 µm: its y axis is the 4 µm, not 0 to 80.
        let c = chart(
            vec![vec![(0.0, 80.0), (1.0, 80.002), (2.0, 80.004)]],
            SeriesLabelPosition::UpperRight,
        );
        let (_, (lo, hi)) = c.ranges();
        assert!(lo > 79.99 && hi < 80.01, "{lo} {hi}");
    }

    #[test]
    fn segments_and_boxes() {
        let r = [10, 20, 10, 20];
        assert!(segment_hits((0, 15), (30, 15), r));
        assert!(segment_hits((12, 12), (13, 13), r), "inside");
        assert!(!segment_hits((0, 0), (30, 5), r));
        assert!(!segment_hits((0, 30), (30, 30), r));
        assert!(segment_hits((0, 0), (30, 30), r), "diagonal");
        assert!(!segment_hits((0, 10), (9, 30), r));
        assert!(segment_hits((15, 15), (15, 15), r), "a point inside");
    }

    #[test]
    fn the_legend_goes_where_no_line_is() {
        let plot = (0..400, 0..300);
        let size = (100, 40);
        use SeriesLabelPosition::*;
        // A line along the top: a lower corner, the preferred side first.
        let top = vec![vec![(0, 20), (400, 20)]];
        assert!(matches!(
            free_corner(&plot, size, &top, &UpperRight),
            Some(LowerRight)
        ));
        assert!(matches!(
            free_corner(&plot, size, &top, &UpperLeft),
            Some(LowerLeft)
        ));
        // Nothing in the way: the preferred corner.
        assert!(matches!(
            free_corner(&plot, size, &[], &UpperRight),
            Some(UpperRight)
        ));
        // Lines along the top and the bottom: no corner.
        let both = vec![top[0].clone(), vec![(0, 280), (400, 280)]];
        assert!(free_corner(&plot, size, &both, &UpperRight).is_none());
        // A chart whose line crosses every corner gets room above it: the y axis is
        // extended and the legend goes in an upper corner.
        let c = chart(
            vec![vec![
                (0.0, 0.1),
                (0.0, 1.0),
                (3.0, 1.0),
                (3.0, 0.1),
                (0.0, 0.1),
            ]],
            SeriesLabelPosition::UpperRight,
        );
        let mut buf = vec![0u8; 900 * 600 * 3];
        let root = BitMapBackend::with_buffer(&mut buf, (900, 600)).into_drawing_area();
        fonts().unwrap();
        let (xs, ys) = c.ranges();
        let (ys2, at) = c.place_legend(&root, xs, ys).unwrap();
        assert!(ys2.1 > ys.1 && ys2.0 == ys.0, "{ys:?} → {ys2:?}");
        assert!(matches!(at, Some(UpperRight) | Some(UpperLeft)), "{at:?}");
    }

    #[test]
    fn thinning_keeps_the_ends_and_what_the_shape_needs() {
        // A straight line of points a pixel apart: its ends.
        let pts: Vec<(i32, i32)> = (0..=100).map(|i| (i, 0)).collect();
        assert_eq!(thinned(&pts, |p| *p), vec![(0, 0), (100, 0)]);
        // An arc of radius 100 px, a point per pixel: the first and last kept, the kept ones
        // at least 3 px apart, and every point within 0.75 px (and its rounding to whole
        // pixels) of the line drawn.
        let arc: Vec<(i32, i32)> = (0..=157)
            .map(|i| {
                let a = i as f64 / 100.0;
                (
                    (100.0 * a.cos()).round() as i32,
                    (100.0 * a.sin()).round() as i32,
                )
            })
            .collect();
        let t = thinned(&arc, |p| *p);
        assert_eq!((t.first(), t.last()), (arc.first(), arc.last()));
        assert!(t.len() > 4 && t.len() < 40, "{}", t.len());
        let f = |p: (i32, i32)| (f64::from(p.0), f64::from(p.1));
        for w in t.windows(2) {
            let (a, b) = (f(w[0]), f(w[1]));
            assert!((b.0 - a.0).hypot(b.1 - a.1) >= 3.0, "{w:?}");
        }
        for p in &arc {
            let d = t
                .windows(2)
                .map(|w| distance_to_segment(f(*p), f(w[0]), f(w[1])))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1.0, "{p:?} is {d} px from the line");
        }
        // Points far apart on a zigzag are all kept; one point is itself.
        let zig: Vec<(i32, i32)> = (0..10).map(|i| (10 * i, 10 * (i % 2))).collect();
        assert_eq!(thinned(&zig, |p| *p), zig);
        assert_eq!(thinned(&[(5, 5)], |p| *p), vec![(5, 5)]);
        assert!(thinned::<(i32, i32)>(&[], |p| *p).is_empty());
    }

    #[test]
    fn stacked_panels_each_have_their_own_scale() {
        let c = chart(
            vec![
                vec![(0.0, 20.0), (1.0, 20.003)],
                vec![(0.0, -5.0), (1.0, -5.001)],
                vec![(0.0, 95.6), (1.0, 95.604)],
            ],
            SeriesLabelPosition::UpperRight,
        );
        let s = Stacked {
            chart: c,
            unit: "mm".into(),
        };
        let r = s.panel_ranges();
        for ((lo, hi), line) in r.iter().zip(&s.chart.lines) {
            let (a, b) = (line.points[0].1, line.points[1].1);
            let (a, b) = (a.min(b), a.max(b));
            assert!(*lo < a && *hi > b && (b - a) / (hi - lo) > 0.9, "{lo} {hi}");
        }
        let out = render(&s).unwrap();
        assert!(out.svg.contains("line 0 (mm)") && out.svg.contains("line 2 (mm)"));
        let img = image::load_from_memory(&out.png).unwrap();
        assert_eq!((img.width(), img.height()), s.size());
    }

    #[test]
    fn renders_text_into_the_png() {
        let chart = LineChart {
            title: "E against Δ (κ, λ, ψ)".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            lines: vec![Line {
                name: "a".into(),
                points: vec![(0.0, 0.0), (1.0, 1.0)],
                color: PALETTE[0],
            }],
            subtitle: None,
            legend_at: SeriesLabelPosition::UpperLeft,
        };
        let r = render(&chart).unwrap();
        assert!(r.svg.contains("<svg"));
        let img = image::load_from_memory(&r.png).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), chart.size());
        // The caption is rasterised: dark pixels in the top band, where nothing else is drawn.
        let dark = (0..img.width())
            .flat_map(|x| (0..30).map(move |y| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 100))
            .count();
        assert!(
            dark > 50,
            "no text in the caption band ({dark} dark pixels)"
        );
    }
}
