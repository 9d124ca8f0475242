//! What the two kinds of page share: the 3-D scene (equal scales, millimetres, camera),
//! points in drawing units and the colours.

use nalgebra::Vector3;
use plotly::common::{Anchor, Title};
use plotly::layout::{
    AspectMode, AspectRatio, Axis, Camera, CameraCenter, Eye, Layout, LayoutScene, Legend, Margin,
    Up,
};
use serde::Serialize;

use crate::plot::PALETTE;

/// Most points drawn per shape: shapes are drawn at this many evenly spaced arc lengths (or
/// at the file's samples when fewer). The numbers a page states are never decimated.
pub const MAX_DRAWN_POINTS: usize = 201;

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

/// The camera's horizontal distance from the scene's centre (in units of the scene's box,
/// whose longest side is 1): far enough that the box and its axes' labels fit the height of
/// the scene, whatever the window's width (plotly.js' perspective has a fixed vertical field
/// of view).
const EYE_DISTANCE: f64 = 1.75;

/// A camera looking at the robot from the side across its plane of bending (so the bend is
/// seen in profile), slightly from above, z up. `tip` is the final tip position.
pub fn camera(tip: &Vector3<f64>) -> Camera {
    let [x, y, z] = eye(tip, EYE_DISTANCE);
    Camera::new()
        .eye(Eye::new().x(x).y(y).z(z))
        .up(Up::new().x(0.0).y(0.0).z(1.0))
        .center(CameraCenter::new().x(0.0).y(0.0).z(0.0))
}

/// The camera's eye of [`camera`] at horizontal distance `distance` (in units of the scene's
/// box): across the bend's plane, 0.3 above.
fn eye(tip: &Vector3<f64>, distance: f64) -> [f64; 3] {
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
    [distance * ex, distance * ey, 0.3 * distance / 1.3]
}

fn axis(name: &str, range: [f64; 2]) -> Axis {
    Axis::new()
        .title(Title::with_text(format!("{name} (mm)")))
        .range(range.to_vec())
        .zero_line(true)
}

/// The layout of a page's 3-D figure: the legend left of the scene and the colour bar right
/// of it (both outside the plotting area, so that plotly.js widens the margins to hold them
/// whole instead of drawing them over the scene or cutting them), equal scales in
/// millimetres over `bounds`, the camera. The title is the page's heading, not the figure's.
pub fn layout(bounds: &Bounds, tip: &Vector3<f64>) -> Layout {
    let (ranges, ratio) = bounds.ranges();
    Layout::new()
        .auto_size(true)
        .legend(
            Legend::new()
                .x(-0.01)
                .x_anchor(Anchor::Right)
                .y(1.0)
                .y_anchor(Anchor::Top)
                .font(plotly::common::Font::new().size(12)),
        )
        .margin(Margin::new().left(4).right(4).top(8).bottom(8))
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

/// A trace written as plotly.js JSON (for attributes the `plotly` crate's typed traces lack:
/// gaps in lines, two-column `customdata`, `meta`, a line's own colour bar).
#[derive(Clone, Serialize)]
#[serde(transparent)]
pub struct RawTrace(pub serde_json::Value);

impl plotly::Trace for RawTrace {
    fn to_json(&self) -> String {
        serde_json::to_string(&self.0).expect("JSON of a trace")
    }
}

/// [`RawTrace`] boxed for `Plot::add_trace`.
pub fn raw(trace: serde_json::Value) -> Box<dyn plotly::Trace> {
    Box::new(RawTrace(trace))
}

/// A coordinate for an animation frame: metres to millimetres, rounded to 1 µm (frames are
/// many; the hover read-outs show 1 µm).
pub fn frame_mm(x: f64) -> f64 {
    (x * 1e6).round() / 1e3
}

/// Three columns (mm, [`frame_mm`]) of several polylines, separated by gaps (`null`, which
/// plotly.js does not join), for drawing them as one trace.
pub fn gapped(lines: &[Vec<Vector3<f64>>]) -> [Vec<serde_json::Value>; 3] {
    let mut cols: [Vec<serde_json::Value>; 3] = Default::default();
    for (i, line) in lines.iter().enumerate() {
        if i > 0 {
            for c in &mut cols {
                c.push(serde_json::Value::Null);
            }
        }
        for p in line {
            for (a, c) in cols.iter_mut().enumerate() {
                c.push(serde_json::json!(frame_mm(p[a])));
            }
        }
    }
    cols
}

/// Two unit vectors perpendicular to `d` (not zero) and to each other.
pub fn perpendiculars(d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let d = d.normalize();
    let helper = if d.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = d.cross(&helper).normalize();
    (u, d.cross(&u))
}

/// An arrow from `from` along `v` as polylines: the shaft and a head of four barbs (visible
/// from any side); `heads` = 2 draws a second head behind the first (a moment).
pub fn arrow(from: &Vector3<f64>, v: &Vector3<f64>, heads: usize) -> Vec<Vec<Vector3<f64>>> {
    let len = v.norm();
    if len == 0.0 {
        return Vec::new();
    }
    let to = from + v;
    let d = v / len;
    let (u, w) = perpendiculars(&d);
    let h = 0.25 * len;
    let mut out = vec![vec![*from, to]];
    for j in 0..heads {
        let apex = to - d * (0.6 * h * j as f64);
        for side in [u, -u, w, -w] {
            out.push(vec![apex, apex - d * h + side * (0.45 * h)]);
        }
    }
    out
}

/// The vertices and triangles of a sphere (centre `c`, radius `r`, m) as a plotly.js
/// `mesh3d` trace (mm) with `attributes` added.
pub fn sphere(c: &Vector3<f64>, r: f64, attributes: serde_json::Value) -> serde_json::Value {
    const LAT: usize = 10;
    const LON: usize = 20;
    let mut v = vec![c + Vector3::new(0.0, 0.0, r)];
    for i in 1..LAT {
        let th = std::f64::consts::PI * i as f64 / LAT as f64;
        for j in 0..LON {
            let ph = std::f64::consts::TAU * j as f64 / LON as f64;
            v.push(c + r * Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
        }
    }
    v.push(c - Vector3::new(0.0, 0.0, r));
    let bottom = v.len() - 1;
    let ring = |i: usize, j: usize| 1 + (i - 1) * LON + j % LON;
    let (mut a, mut b, mut k) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..LON {
        a.extend([0, bottom]);
        b.extend([ring(1, j), ring(LAT - 1, j + 1)]);
        k.extend([ring(1, j + 1), ring(LAT - 1, j)]);
    }
    for i in 1..LAT - 1 {
        for j in 0..LON {
            a.extend([ring(i, j), ring(i, j + 1)]);
            b.extend([ring(i + 1, j), ring(i + 1, j)]);
            k.extend([ring(i, j + 1), ring(i + 1, j + 1)]);
        }
    }
    let (x, y, z) = columns(&v);
    let mut t = serde_json::json!({
        "type": "mesh3d", "x": x, "y": y, "z": z, "i": a, "j": b, "k": k,
        "hoverinfo": "skip", "flatshading": false,
    });
    merge(&mut t, attributes);
    t
}

/// A tube of radius `r` (m) around the polyline `rings` of (centre, frame x axis, frame y
/// axis): rings of vertices joined by triangles, as a plotly.js `mesh3d` trace (mm) with
/// `attributes` added.
pub fn tube_surface(
    rings: &[(Vector3<f64>, Vector3<f64>, Vector3<f64>)],
    r: f64,
    attributes: serde_json::Value,
) -> serde_json::Value {
    const AROUND: usize = 16;
    let mut vertices = Vec::with_capacity(rings.len() * AROUND);
    for (p, ex, ey) in rings {
        for a in 0..AROUND {
            let phi = std::f64::consts::TAU * a as f64 / AROUND as f64;
            vertices.push(p + (ex * phi.cos() + ey * phi.sin()) * r);
        }
    }
    let (mut i, mut j, mut k) = (Vec::new(), Vec::new(), Vec::new());
    for ring in 0..rings.len().saturating_sub(1) {
        for a in 0..AROUND {
            let (v0, v1) = (ring * AROUND + a, ring * AROUND + (a + 1) % AROUND);
            let (w0, w1) = (v0 + AROUND, v1 + AROUND);
            i.extend([v0, v1]);
            j.extend([v1, w1]);
            k.extend([w0, w0]);
        }
    }
    let (x, y, z) = columns(&vertices);
    let mut t = serde_json::json!({
        "type": "mesh3d", "x": x, "y": y, "z": z, "i": i, "j": j, "k": k, "hoverinfo": "skip",
    });
    merge(&mut t, attributes);
    t
}

/// Adds (replaces) the keys of `extra` in `target`, recursively for objects.
pub fn merge(target: &mut serde_json::Value, extra: serde_json::Value) {
    match (target, extra) {
        (serde_json::Value::Object(t), serde_json::Value::Object(e)) => {
            for (k, v) in e {
                match t.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        t.insert(k, v);
                    }
                }
            }
        }
        (t, e) => *t = e,
    }
}

#[cfg(test)]
mod geometry_tests {
    use super::*;

    #[test]
    fn arrows_point_along_their_vector() {
        let from = Vector3::new(0.01, 0.0, 0.0);
        let v = Vector3::new(0.0, 0.0, 0.02);
        let lines = arrow(&from, &v, 1);
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0], vec![from, from + v]);
        for barb in &lines[1..] {
            // Each barb starts at the head and goes back along the shaft, 0.45 h aside.
            assert_eq!(barb[0], from + v);
            let back = barb[1] - barb[0];
            assert!((back.z + 0.005).abs() < 1e-15, "{back:?}");
            assert!((back.xy().norm() - 0.45 * 0.005).abs() < 1e-15);
        }
        assert_eq!(arrow(&from, &Vector3::zeros(), 1).len(), 0);
        assert_eq!(arrow(&from, &v, 2).len(), 9);
    }

    #[test]
    fn sphere_vertices_are_on_the_sphere() {
        let c = Vector3::new(0.01, -0.02, 0.03);
        let t = sphere(&c, 0.004, serde_json::json!({"opacity": 0.3}));
        let col = |k: &str| -> Vec<f64> {
            t[k].as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        let (x, y, z) = (col("x"), col("y"), col("z"));
        for m in 0..x.len() {
            let r = ((x[m] - 10.0).powi(2) + (y[m] + 20.0).powi(2) + (z[m] - 30.0).powi(2)).sqrt();
            assert!((r - 4.0).abs() < 1e-3, "{r}");
        }
        let n = x.len() as u64;
        for k in ["i", "j", "k"] {
            assert!(t[k]
                .as_array()
                .unwrap()
                .iter()
                .all(|v| v.as_u64().unwrap() < n));
        }
        assert_eq!(t["opacity"], 0.3);
    }

    #[test]
    fn gaps_separate_lines() {
        let a = vec![Vector3::zeros(), Vector3::new(0.001, 0.0, 0.0)];
        let [x, _, _] = gapped(&[a.clone(), a]);
        assert_eq!(x.len(), 5);
        assert!(x[2].is_null());
        assert_eq!(x[1], 1.0);
    }
}
