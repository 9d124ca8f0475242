//! Output helpers shared by the subcommands: writing an output file, the comment header of
//! the input files they write, and number formatting.

use std::path::Path;

pub use cannula::io::text::{commented, fixed, reading_length};

use crate::destination::{classify, write_all, Output};
use crate::error::CliError;
use crate::temporaries::Batch;

/// Writes the output file `path` as docs/limits.md "Output paths" says: `-` is standard
/// output; a FIFO or character device is written in place; a regular file (or a link to one)
/// is replaced atomically (a synced temporary beside the final target, renamed over it, so
/// that readers see the old file or the complete new one); anything else is refused. On an
/// error, or when SIGINT or SIGTERM lands, no temporary is left and `path` is untouched.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let out = Output {
        shown: path.to_path_buf(),
        target: classify(path)?,
        bytes,
    };
    write_all(&[out], &[], Batch::new())
}

/// `x` in the shortest form that reads back exactly, for CSV files: plain decimals for
/// ordinary magnitudes, scientific notation for very small or large ones.
pub fn exact(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// How [`length_mm`] writes a length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MmStyle {
    /// Decimals of the value in mm.
    pub decimals: usize,
    /// Text after the value in mm: `" mm"` in a sentence, `""` in a column headed in mm.
    pub unit: &'static str,
    /// A length that is not zero but smaller than this (m), where mm would read 0, is written
    /// in m with an exponent instead (`0.0`: never).
    pub small: f64,
    /// Decimals of that exponent form.
    pub small_decimals: usize,
}

/// A length `x` (m) in mm as `style` says: `2.518 mm`, `2.5177`, or `3.2e-9 m` when small.
pub fn length_mm(x: f64, style: MmStyle) -> String {
    if x != 0.0 && x.abs() < style.small {
        format!("{x:.d$e} m", d = style.small_decimals)
    } else {
        format!("{}{}", fixed(x * 1e3, style.decimals), style.unit)
    }
}

/// "1 tube", "3 tubes".
pub fn tube_count(n: usize) -> String {
    if n == 1 {
        "1 tube".to_owned()
    } else {
        format!("{n} tubes")
    }
}

/// An angle in degrees as written, shortest form: `160°`, `179.5°`.
pub fn degrees(a: f64) -> String {
    format!("{a}°")
}

/// A length `x` (m) in cm to 0.001 cm, shortest form without the unit: `7.5`, `10`.
pub fn centimetres(x: f64) -> String {
    format!("{}", (x * 1e5).round() / 1e3)
}

/// An error unless every number is finite (no NaN or infinity is ever printed).
pub fn ensure_finite<'a>(
    what: &str,
    values: impl IntoIterator<Item = &'a f64>,
) -> Result<(), CliError> {
    if values.into_iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(CliError::new(format!(
            "{what} is not finite (NaN or infinity); no output was written"
        )))
    }
}

/// Lengths (m) for people to read ([`reading_length`]), comma separated.
pub fn reading_lengths(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| reading_length(x)).collect();
    parts.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_reads_back() {
        for x in [
            0.0,
            -0.0,
            0.1,
            1.0 / 3.0,
            -2.5e-7,
            1e-300,
            6.02e23,
            123456.789,
        ] {
            assert_eq!(exact(x).parse::<f64>().unwrap(), x, "{}", exact(x));
        }
        assert_eq!(exact(0.25), "0.25");
        assert_eq!(exact(1e-7), "1e-7");
    }

    #[test]
    fn lengths_in_mm() {
        let sentence = MmStyle {
            decimals: 3,
            unit: " mm",
            small: 1e-6,
            small_decimals: 2,
        };
        assert_eq!(length_mm(2.5177e-3, sentence), "2.518 mm");
        assert_eq!(length_mm(0.0, sentence), "0.000 mm");
        assert_eq!(length_mm(3.21e-9, sentence), "3.21e-9 m");
        let column = MmStyle {
            decimals: 4,
            unit: "",
            small: 0.0,
            small_decimals: 0,
        };
        assert_eq!(length_mm(3.21e-9, column), "0.0000");
        assert_eq!(length_mm(-1e-12, column), "0.0000");
        assert_eq!(degrees(179.5), "179.5°");
        assert_eq!(degrees(160.0), "160°");
        assert_eq!(centimetres(0.075), "7.5");
        assert_eq!(centimetres(0.1), "10");
        assert_eq!(centimetres(0.1 * 0.7), "7"); // 0.06999999999999999
    }

    #[test]
    fn write_file_replaces_and_cleans_up() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        write_file(&p, b"first").unwrap();
        write_file(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);

        // A directory in the way: an error, and no temporary file is left behind.
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        assert!(write_file(&sub, b"x").is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
        // A missing directory: an error.
        assert!(write_file(&dir.path().join("missing/out.txt"), b"x").is_err());
    }
}
