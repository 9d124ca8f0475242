//! Plots for `cannula reproduce` and `cannula sweep`, drawn with plotters into SVG text and PNG
//! bytes in memory (written to disk by the caller, atomically).
//!
//! Text in the PNGs is rasterised by plotters' `ab_glyph` font backend from DejaVu Sans, which
//! is embedded in the binary (the `dejavu` crate), so plots need no system font, fontconfig or
//! FreeType: they render the same on a bare machine. The SVGs name the `sans-serif` family and
//! leave the glyphs to the viewer.

use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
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
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .margin(10)
        .draw()
        .map_err(err)
}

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

/// Draws `fig` as SVG and as PNG.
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
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        fig.draw(&root)?;
        root.present().map_err(err)?;
    }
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

/// A range around `lo..hi` with a little room, never empty.
fn padded(lo: f64, hi: f64, floor_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if hi == 0.0 { 1.0 } else { hi.abs() * 0.1 };
        lo -= d;
        hi += d;
    }
    let pad = 0.05 * (hi - lo);
    let lo = if floor_zero && lo >= 0.0 {
        0.0
    } else {
        lo - pad
    };
    (lo, hi + pad)
}

impl Figure for LineChart {
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let area = root
            .titled(&self.title, ("sans-serif", 22).into_font().color(&BLACK))
            .map_err(err)?;
        let area = match &self.subtitle {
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
        };
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let mesh = Mesh {
            x: &self.x_label,
            y: &self.y_label,
            label_size: 14,
            desc_size: 16,
            light: RGBColor(235, 235, 235),
            ticks: None,
        };
        mesh.draw(&mut chart)?;
        self.draw_lines(&mut chart)
    }
}

impl LineChart {
    /// The axis ranges: every point, padded; y from 0 when no value is negative.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.lines.iter().flat_map(|l| l.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        (padded(x0, x1, false), padded(y0, y1, y0 >= 0.0))
    }

    /// The lines with their markers, and the legend.
    fn draw_lines<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
    ) -> Result<(), String> {
        for line in &self.lines {
            let color = line.color;
            chart
                .draw_series(LineSeries::new(
                    line.points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(&line.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
                });
            chart
                .draw_series(
                    line.points
                        .iter()
                        .map(|&p| Circle::new(p, 3, color.filled())),
                )
                .map_err(err)?;
        }
        draw_series_legend(chart, self.legend_at.clone())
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
    chart
        .draw_series(LineSeries::new(
            p.overlapped.iter().map(proj),
            PALETTE[0].stroke_width(5),
        ))
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            p.single.iter().map(proj),
            PALETTE[3].stroke_width(2),
        ))
        .map_err(err)?;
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
