//! Antialiased PNGs: plotters' bitmap backend fills lines, circles and polygons without
//! antialiasing, so a curve's edge steps from pixel to pixel. [`Supersampled`] draws a figure
//! at [`FACTOR`] times its size (every coordinate, line width and radius scaled) into an
//! ordinary bitmap, and [`downsample`] averages each FACTOR × FACTOR block into one pixel:
//! the PNG gets edges shaded by how much of each pixel they cover. Text is rasterised (and
//! antialiased) by the font at its own size and each of its pixels drawn as a whole block, so
//! it comes out as it would at 1×.

use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, DrawingBackend, DrawingErrorKind,
};

/// How many pixels each pixel of the PNG is drawn as, along each axis.
pub const FACTOR: i32 = 3;

/// A drawing backend of `size` pixels that draws into `inner`, FACTOR times as large.
pub struct Supersampled<'a> {
    inner: BitMapBackend<'a>,
    size: (u32, u32),
}

impl<'a> Supersampled<'a> {
    /// Draws a figure of `size` into `buf`, an RGB buffer of FACTOR² times as many pixels.
    pub fn new(buf: &'a mut [u8], size: (u32, u32)) -> Self {
        let k = FACTOR as u32;
        Supersampled {
            inner: BitMapBackend::with_buffer(buf, (size.0 * k, size.1 * k)),
            size,
        }
    }
}

/// A style with its stroke width scaled by FACTOR.
struct Wide(BackendColor, u32);

impl BackendStyle for Wide {
    fn color(&self) -> BackendColor {
        self.0
    }
    fn stroke_width(&self) -> u32 {
        self.1
    }
}

/// A style scaled: its colour, FACTOR times its width.
fn wide<S: BackendStyle>(style: &S) -> Wide {
    Wide(style.color(), style.stroke_width().max(1) * FACTOR as u32)
}

/// The centre of pixel `p` in the large bitmap.
fn centre(p: BackendCoord) -> BackendCoord {
    (p.0 * FACTOR + FACTOR / 2, p.1 * FACTOR + FACTOR / 2)
}

type Error<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

impl<'a> DrawingBackend for Supersampled<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), Error<'a>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), Error<'a>> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, p: BackendCoord, color: BackendColor) -> Result<(), Error<'a>> {
        // The bitmap fills a rectangle up to, not including, its second corner.
        let a = (p.0 * FACTOR, p.1 * FACTOR);
        let b = (a.0 + FACTOR, a.1 + FACTOR);
        self.inner.draw_rect(a, b, &color, true)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.draw_path([from, to], style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        let (a, b) = (upper_left, bottom_right);
        if fill {
            // Filled up to, not including, the second corner, as the bitmap fills.
            let big = (a.0 * FACTOR, a.1 * FACTOR);
            let end = (b.0 * FACTOR, b.1 * FACTOR);
            return self.inner.draw_rect(big, end, &style.color(), true);
        }
        let corners = [a, (b.0, a.1), b, (a.0, b.1), a];
        self.draw_path(corners, style)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        let points: Vec<BackendCoord> = path.into_iter().map(centre).collect();
        self.inner.draw_path(points, &wide(style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        let r = radius * FACTOR as u32 + FACTOR as u32 / 2;
        self.inner
            .draw_circle(centre(center), r, &wide(style), fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        let points: Vec<BackendCoord> = vert.into_iter().map(centre).collect();
        self.inner.fill_polygon(points, &style.color())
    }
}

/// The RGB image of `size` pixels whose every pixel is the mean of a FACTOR × FACTOR block of
/// `big` (RGB, FACTOR times `size` along each axis).
pub fn downsample(big: &[u8], size: (u32, u32)) -> Vec<u8> {
    let k = FACTOR as usize;
    let (w, h) = (size.0 as usize, size.1 as usize);
    let row = w * k * 3;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..k {
                    let line = (y * k + dy) * row;
                    for dx in 0..k {
                        sum += u32::from(big[line + (x * k + dx) * 3 + c]);
                    }
                }
                let n = (k * k) as u32;
                out[(y * w + x) * 3 + c] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_of_one_colour_is_that_colour_and_an_edge_is_shaded() {
        let size = (4, 2);
        let k = FACTOR as usize;
        let mut big = vec![255u8; 4 * k * 2 * k * 3];
        // The left half of the first pixel black: a grey pixel.
        for y in 0..k {
            for x in 0..k / 2 + 1 {
                let i = (y * 4 * k + x) * 3;
                big[i..i + 3].copy_from_slice(&[0, 0, 0]);
            }
        }
        let small = downsample(&big, size);
        assert_eq!(small.len(), 4 * 2 * 3);
        let grey = small[0];
        assert!(grey > 0 && grey < 255, "{grey}");
        assert!(small[3..].iter().all(|&v| v == 255));
    }

    #[test]
    fn a_pixel_is_drawn_whole() {
        let size = (3u32, 3u32);
        let k = FACTOR as u32;
        let mut big = vec![255u8; (size.0 * k * size.1 * k * 3) as usize];
        {
            let mut b = Supersampled::new(&mut big, size);
            let black = BackendColor {
                alpha: 1.0,
                rgb: (0, 0, 0),
            };
            b.draw_pixel((1, 1), black).unwrap();
            b.present().unwrap();
        }
        let small = downsample(&big, size);
        for (i, px) in small.chunks(3).enumerate() {
            let want = if i == 4 { 0 } else { 255 };
            assert_eq!(px, [want; 3], "pixel {i}");
        }
    }

    #[test]
    fn a_thick_line_gets_shaded_edges() {
        let size = (60u32, 40u32);
        let k = FACTOR as u32;
        let mut big = vec![0u8; (size.0 * k * size.1 * k * 3) as usize];
        {
            let root = Supersampled::new(&mut big, size).into_drawing_area();
            root.fill(&WHITE).unwrap();
            root.draw(&PathElement::new(
                vec![(5, 5), (55, 30)],
                Color::stroke_width(&BLACK, 3),
            ))
            .unwrap();
            root.present().unwrap();
        }
        let small = downsample(&big, size);
        let levels: std::collections::BTreeSet<u8> = small.iter().copied().collect();
        // Black core, white background and shades between along the slanted edges.
        assert!(levels.contains(&0) && levels.contains(&255));
        assert!(levels.len() > 4, "{levels:?}");
    }
}
