//! What the two kinds of page share: the 3-D scene (equal scales, millimetres, camera),
//! points in drawing units and the colours.

use nalgebra::Vector3;
use plotly::common::Title;
use plotly::layout::{
    AspectMode, AspectRatio, Axis, Camera, CameraCenter, Eye, Layout, LayoutScene, Legend, Margin,
    Up,
};
use serde::Serialize;

use crate::plot::PALETTE;

/// Most points drawn per shape: shapes are drawn at this many evenly spaced arc lengths (or
/// at the file's samples when fewer). The numbers a page states are never decimated.
pub const MAX_DRAWN_POINTS: usize = 201;

/// Points drawn per shape for `samples` samples.
pub fn drawn_points(samples: usize) -> usize {
    samples.clamp(2, MAX_DRAWN_POINTS)
}

/// A coordinate for drawing: metres to millimetres, rounded to 0.1 µm (the page's hover
/// read-outs show 1 µm).
pub fn draw_mm(x: f64) -> f64 {
    (x * 1e7).round() / 1e4
}

/// A small value (m) for the colour scale and read-outs: in mm, four significant digits.
pub fn draw_small_mm(x: f64) -> f64 {
    format!("{:.3e}", x * 1e3).parse().unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawing_units_are_millimetres_to_a_tenth_of_a_micrometre() {
        assert_eq!(draw_mm(0.0123456789), 12.3457);
        assert_eq!(draw_mm(-4.38e-6), -0.0044);
        assert_eq!(draw_small_mm(2.5234567e-3), 2.523);
        assert_eq!(draw_small_mm(1.23456e-10), 1.235e-7);
    }
}

/// The drawing coordinates of `points` as three columns (mm).
pub fn columns(points: &[Vector3<f64>]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        points.iter().map(|p| draw_mm(p.x)).collect(),
        points.iter().map(|p| draw_mm(p.y)).collect(),
        points.iter().map(|p| draw_mm(p.z)).collect(),
    )
}

/// A list of numbers as a plotly colour (per-point colour values of a line).
#[derive(Debug, Clone, Serialize)]
#[serde(transparent)]
pub struct Values(pub Vec<f64>);

impl plotly::color::Color for Values {}

/// Colour `i` of the palette the PNG plots use, as CSS.
pub fn colour(i: usize) -> String {
    let c = PALETTE[i % PALETTE.len()];
    format!("rgb({}, {}, {})", c.0, c.1, c.2)
}

/// The box the drawing spans (m), grown point by point.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    lo: Vector3<f64>,
    hi: Vector3<f64>,
}

impl Bounds {
    /// The box of the base point p(0) = 0.
    pub fn new() -> Self {
        Bounds {
            lo: Vector3::zeros(),
            hi: Vector3::zeros(),
        }
    }

    /// Grows the box to hold `points`.
    pub fn extend<'a>(&mut self, points: impl IntoIterator<Item = &'a Vector3<f64>>) {
        for p in points {
            self.lo = self.lo.inf(p);
            self.hi = self.hi.sup(p);
        }
    }

    /// The axis ranges (mm) with a margin of 5 % of the longest side on each side, and the
    /// aspect ratio that draws one millimetre equally long on every axis (the longest side
    /// 1).
    fn ranges(&self) -> ([[f64; 2]; 3], [f64; 3]) {
        let side = (self.hi - self.lo).amax().max(1e-6);
        let pad = 0.05 * side;
        let mut ranges = [[0.0; 2]; 3];
        let mut ratio = [0.0; 3];
        let longest = side + 2.0 * pad;
        for i in 0..3 {
            let (a, b) = (self.lo[i] - pad, self.hi[i] + pad);
            ranges[i] = [a * 1e3, b * 1e3];
            ratio[i] = (b - a) / longest;
        }
        (ranges, ratio)
    }
}

/// A camera looking at the robot from the side across its plane of bending (so the bend is
/// seen in profile), slightly from above, z up. `tip` is the final tip position.
pub fn camera(tip: &Vector3<f64>) -> Camera {
    let lateral = Vector3::new(tip.x, tip.y, 0.0);
    let (ex, ey) = if lateral.norm() > 1e-9 {
        // Perpendicular to the direction of the bend in the xy-plane.
        let d = lateral.normalize();
        (-d.y, d.x)
    } else {
        (
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        )
    };
    Camera::new()
        .eye(Eye::new().x(1.3 * ex).y(1.3 * ey).z(0.3))
        .up(Up::new().x(0.0).y(0.0).z(1.0))
        .center(CameraCenter::new().x(0.0).y(0.0).z(0.0))
}

fn axis(name: &str, range: [f64; 2]) -> Axis {
    Axis::new()
        .title(Title::with_text(format!("{name} (mm)")))
        .range(range.to_vec())
        .zero_line(true)
}

/// The layout of a page: title, legend, equal scales in millimetres over `bounds`, the
/// camera.
pub fn layout(title: &str, bounds: &Bounds, tip: &Vector3<f64>) -> Layout {
    let (ranges, ratio) = bounds.ranges();
    Layout::new()
        .title(Title::with_text(title).x(0.02))
        .legend(Legend::new().x(0.01).y(0.92))
        .margin(Margin::new().left(0).right(0).top(110).bottom(40))
        .scene(
            LayoutScene::new()
                .aspect_mode(AspectMode::Manual)
                .aspect_ratio(AspectRatio::new().x(ratio[0]).y(ratio[1]).z(ratio[2]))
                .camera(camera(tip))
                .x_axis(axis("x", ranges[0]))
                .y_axis(axis("y", ranges[1]))
                .z_axis(axis("z", ranges[2])),
        )
}

/// Hover text lines for a point of a shape: arc length (customdata, mm) and position.
pub const HOVER_POINT: &str =
    "s = %{customdata:.2f} mm<br>x = %{x:.3f} mm<br>y = %{y:.3f} mm<br>z = %{z:.3f} mm";
