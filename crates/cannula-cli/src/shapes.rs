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
use npyz::WriterBuilder;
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

/// A 1-D `.npy` array of `len` values (little-endian, the dtype numpy gives `T`).
fn npy<T: npyz::AutoSerialize>(
    len: u64,
    values: impl Iterator<Item = T>,
) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::with_capacity(128 + 8 * len as usize);
    let mut writer = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[len])
        .writer(&mut out)
        .begin_nd()?;
    writer.extend(values)?;
    writer.finish()?;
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
}
