//! `cannula ftl FILE --shapes OUT [--frames]`: every shape of a deployment as a table, one
//! row per sample, written as CSV, JSON or NumPy's `.npz` (docs/ftl.md "Every shape").
//!
//! The rows are the deployment's steps k = 1..steps in order, each with its `samples`
//! evenly spaced arc lengths from 0 to the shape's length L(t_k), ends included
//! ([`cannula::geometry::sample_arc_length`], the samples E of eq. 14 compares), so each
//! shape's last row is that step's tip. Columns: `step` (1-based), `t` (t_k = k/steps),
//! `s` (m), `x`, `y`, `z` (m, base frame), and with `--frames` the frame R(s) of the
//! backbone (`r11` … `r33`, row i and column j of R: its columns are the frame's axes in the
//! base frame, so `r13, r23, r33` is the tangent).

use std::io::{Cursor, Write as _};
use std::path::Path;

use cannula::geometry::sample_arc_length;
use cannula::Equilibrium;
use serde::ser::{SerializeMap, Serializer};

use crate::error::CliError;
use crate::output::exact;

/// The columns of every shape table, in order.
pub const COLUMNS: [&str; 6] = ["step", "t", "s", "x", "y", "z"];
/// The frame columns `--frames` adds: R(s) row by row.
pub const FRAME_COLUMNS: [&str; 9] = [
    "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
];

/// How the shape table is written, from the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapesFormat {
    /// `.csv` (and `-`, standard output): a header line, then one line per row.
    Csv,
    /// `.json`: one object, a key per column holding its values in row order, with `steps`,
    /// `samples` and `columns`.
    Json,
    /// `.npz`: NumPy's zip of `.npy` arrays, one 1-D array per column (`step` int64, the
    /// others float64), as `np.savez` writes them.
    Npz,
}

impl ShapesFormat {
    /// The format of the output path `path` (`-` is CSV on standard output); a path whose
    /// extension is none of `.csv`, `.json`, `.npz` (any case) is refused naming it.
    pub fn for_path(path: &Path) -> Result<ShapesFormat, CliError> {
        if path.as_os_str() == "-" {
            return Ok(ShapesFormat::Csv);
        }
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("csv") => Ok(ShapesFormat::Csv),
            Some("json") => Ok(ShapesFormat::Json),
            Some("npz") => Ok(ShapesFormat::Npz),
            _ => Err(CliError::flag(
                "shapes",
                format!(
                    "cannot tell the format of `{}`: name it *.csv, *.json or *.npz (or `-` \
                     for CSV on standard output)",
                    path.display()
                ),
            )),
        }
    }
}

/// Every shape of a deployment, column by column.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeTable {
    /// Shapes (the deployment's steps).
    pub steps: usize,
    /// Rows per shape.
    pub samples: usize,
    /// The `step` column, 1-based.
    pub step: Vec<u64>,
    /// The other columns, named, in the order of [`COLUMNS`] then [`FRAME_COLUMNS`].
    pub columns: Vec<(&'static str, Vec<f64>)>,
}

impl ShapeTable {
    /// The table of the shapes `solutions` at times `times` (t_k), `samples` rows each, with
    /// the frame columns when `frames`.
    pub fn new<S: Equilibrium>(
        times: &[f64],
        solutions: &[S],
        samples: usize,
        frames: bool,
    ) -> ShapeTable {
        let rows = solutions.len() * samples;
        let names = COLUMNS[1..]
            .iter()
            .chain(if frames { &FRAME_COLUMNS[..] } else { &[] });
        let mut columns: Vec<(&'static str, Vec<f64>)> =
            names.map(|n| (*n, Vec::with_capacity(rows))).collect();
        let mut step = Vec::with_capacity(rows);
        let mut positions = Vec::with_capacity(samples);
        for (k, (shape, &t)) in solutions.iter().zip(times).enumerate() {
            let l = shape.length();
            shape.sample_positions(samples, &mut positions);
            for (m, p) in positions.iter().enumerate() {
                let s = sample_arc_length(l, m, samples);
                step.push(k as u64 + 1);
                let mut row = vec![t, s, p.x, p.y, p.z];
                if frames {
                    let r = shape.frame(s);
                    row.extend((0..9).map(|ij| r[(ij / 3, ij % 3)]));
                }
                for ((_, column), x) in columns.iter_mut().zip(row) {
                    column.push(x);
                }
            }
        }
        ShapeTable {
            steps: solutions.len(),
            samples,
            step,
            columns,
        }
    }

    /// Every number of the table but the steps.
    pub fn numbers(&self) -> impl Iterator<Item = &f64> {
        self.columns.iter().flat_map(|(_, c)| c)
    }

    /// Rows of the table: steps × samples.
    pub fn rows(&self) -> usize {
        self.step.len()
    }

    /// The column names, `step` first.
    pub fn names(&self) -> Vec<&'static str> {
        std::iter::once("step")
            .chain(self.columns.iter().map(|(n, _)| *n))
            .collect()
    }

    /// The table in `format`, numbers written to read back exactly.
    pub fn encode(&self, format: ShapesFormat) -> Result<Vec<u8>, CliError> {
        match format {
            ShapesFormat::Csv => Ok(self.csv()),
            ShapesFormat::Json => Ok(self.json()),
            ShapesFormat::Npz => self
                .npz()
                .map_err(|e| CliError::new(format!("--shapes: cannot build the .npz: {e}"))),
        }
    }

    fn csv(&self) -> Vec<u8> {
        let width = 24 * (1 + self.columns.len());
        let mut out = String::with_capacity(width * (self.rows() + 1));
        out.push_str(&self.names().join(","));
        out.push('\n');
        for (i, step) in self.step.iter().enumerate() {
            out.push_str(&step.to_string());
            for (_, column) in &self.columns {
                out.push(',');
                out.push_str(&exact(column[i]));
            }
            out.push('\n');
        }
        out.into_bytes()
    }

    fn json(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(20 * (1 + self.columns.len()) * self.rows());
        self.write_json(&mut serde_json::Serializer::new(&mut out))
            .expect("JSON of finite numbers into memory");
        out.push(b'\n');
        out
    }

    fn write_json<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut map = ser.serialize_map(Some(4 + self.columns.len()))?;
        map.serialize_entry("columns", &self.names())?;
        map.serialize_entry("steps", &self.steps)?;
        map.serialize_entry("samples", &self.samples)?;
        map.serialize_entry("step", &self.step)?;
        for (name, column) in &self.columns {
            map.serialize_entry(name, column)?;
        }
        map.end()
    }

    fn npz(&self) -> std::io::Result<Vec<u8>> {
        let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        let rows = self.rows() as u64;
        zip.start_file("step.npy", options)?;
        // int64, numpy's default integer (the step count is far below 2⁶³).
        zip.write_all(&npy(rows, self.step.iter().map(|&k| k as i64))?)?;
        for (name, column) in &self.columns {
            zip.start_file(format!("{name}.npy"), options)?;
            zip.write_all(&npy(rows, column.iter().copied())?)?;
        }
        Ok(zip.finish()?.into_inner())
    }
}

/// A value stored in a `.npy` array: its numpy dtype and its little-endian bytes.
trait NpyValue: Copy {
    /// The dtype string of the `.npy` header (`<f8`, `<i8`).
    const DESCR: &'static str;
    /// The value's 8 little-endian bytes.
    fn le_bytes(self) -> [u8; 8];
}

impl NpyValue for f64 {
    const DESCR: &'static str = "<f8";
    fn le_bytes(self) -> [u8; 8] {
        self.to_le_bytes()
    }
}

impl NpyValue for i64 {
    const DESCR: &'static str = "<i8";
    fn le_bytes(self) -> [u8; 8] {
        self.to_le_bytes()
    }
}

/// A 1-D `.npy` array of `len` values, in format version 1.0 of numpy's NEP 1: the magic
/// `\x93NUMPY`, the version, the header's length (u16, little-endian), and the header, a
/// Python dict literal padded with spaces and a newline so that the data starts on a
/// multiple of 64 bytes; then the values. (Written here rather than with a crate: the one
/// maintained writer brings a Python-literal parser and a second `syn` for reading headers,
/// which this never does.)
fn npy<T: NpyValue>(len: u64, values: impl Iterator<Item = T>) -> std::io::Result<Vec<u8>> {
    const MAGIC: &[u8] = b"\x93NUMPY\x01\x00";
    let mut header = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': ({len},), }}",
        T::DESCR
    );
    let unpadded = MAGIC.len() + 2 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let header_len = u16::try_from(header.len())
        .map_err(|_| std::io::Error::other("a .npy header longer than 65535 bytes"))?;
    let mut out = Vec::with_capacity(MAGIC.len() + 2 + header.len() + 8 * len as usize);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&header_len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    let start = out.len();
    for v in values {
        out.extend_from_slice(&v.le_bytes());
    }
    if (out.len() - start) as u64 != 8 * len {
        return Err(std::io::Error::other(
            ".npy: the values do not match the shape",
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        let f = |p: &str| ShapesFormat::for_path(Path::new(p));
        assert_eq!(f("a.csv").unwrap(), ShapesFormat::Csv);
        assert_eq!(f("dir/a.JSON").unwrap(), ShapesFormat::Json);
        assert_eq!(f("a.npz").unwrap(), ShapesFormat::Npz);
        assert_eq!(f("-").unwrap(), ShapesFormat::Csv);
        let e = f("shapes.txt").unwrap_err().to_string();
        assert!(
            e.starts_with("--shapes: cannot tell the format of `shapes.txt`"),
            "{e}"
        );
        assert!(f("shapes").is_err());
    }

    #[test]
    fn npy_layout_is_numpys() {
        let bytes = npy(3, [1.5f64, -2.0, 0.25].into_iter()).unwrap();
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }"));
        assert!(header.ends_with('\n'));
        let data = &bytes[10 + header_len..];
        assert_eq!(data.len(), 24);
        assert_eq!(f64::from_le_bytes(data[8..16].try_into().unwrap()), -2.0);
        let ints = npy(1, [7i64].into_iter()).unwrap();
        assert!(std::str::from_utf8(&ints[10..]).unwrap().contains("'<i8'"));
    }
}
