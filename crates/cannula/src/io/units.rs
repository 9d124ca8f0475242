//! The `[units]` table of input and task files and the one conversion every angle key goes
//! through, with the warnings it raises.
//!
//! ```toml
//! [units]
//! angle = "degree"   # or "radian", the default
//! ```
//!
//! Angles are converted once, when the file is read: in degrees, x ↦ `x.to_radians()`
//! (x·π/180, rounded once); in radians they are taken as written. The library's data is in
//! radians either way, so a file in degrees solves exactly as the radian file that holds
//! `x.to_radians()`. An angle given in radians larger than a turn (|x| > 2π) is read as
//! written, and an [`InputWarning`] says how to give it in degrees: multi-turn rotations are
//! legitimate, a forgotten `[units]` table is the likelier cause.
//!
//! A new angle key reads its value through [`Walker::angle_array`] or
//! [`Walker::opt_angle`]; nothing else is needed.

use std::cell::RefCell;
use std::f64::consts::TAU;
use std::fmt;

use crate::io::error::InputError;
use crate::io::format::Format;
use crate::io::tree::Node;
use crate::io::walker::{kind, show, Table, Walker};

/// The keys of the `[units]` table.
pub const UNITS_KEYS: &[&str] = &["angle"];

/// The unit of every angle key of a file (`[units] angle`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum AngleUnit {
    /// `"radian"` (the default): angles are taken as written.
    #[default]
    Radian,
    /// `"degree"`: an angle x is read as `x.to_radians()`.
    Degree,
}

impl AngleUnit {
    /// Every unit with its spelling in the file.
    pub const ALL: [(AngleUnit, &'static str); 2] =
        [(AngleUnit::Radian, "radian"), (AngleUnit::Degree, "degree")];

    /// The unit's spelling in the file: `"radian"`, `"degree"`.
    pub fn name(self) -> &'static str {
        match self {
            AngleUnit::Radian => "radian",
            AngleUnit::Degree => "degree",
        }
    }

    /// The unit spelt `name` in a file, if any.
    pub fn from_name(name: &str) -> Option<AngleUnit> {
        Self::ALL.iter().find(|(_, n)| *n == name).map(|(u, _)| *u)
    }

    /// An angle `x` written in this unit, in radians: `x` itself, or `x.to_radians()`.
    pub fn to_radians(self, x: f64) -> f64 {
        match self {
            AngleUnit::Radian => x,
            AngleUnit::Degree => x.to_radians(),
        }
    }
}

/// The `[units]` table of a file: the units its values are written in. Absent keys (or an
/// absent table) are SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub struct Units {
    /// The unit of every angle key.
    pub angle: AngleUnit,
}

/// Something in a file that is read as written but is probably not what was meant. The
/// `Display` starts with the file's label and names the key, like an [`InputError`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum InputWarning {
    /// An angle given in radians is more than a turn in magnitude (|x| > 2π): perhaps
    /// degrees without `[units] angle = "degree"`.
    AngleOverTurn {
        /// The file's label.
        file: String,
        /// The key path, e.g. `configuration.rotation[2]`.
        key: String,
        /// The value as written (rad).
        value: f64,
        /// The file's syntax, for the spelling of the fix.
        format: Format,
    },
}

impl fmt::Display for InputWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            InputWarning::AngleOverTurn {
                file,
                key,
                value,
                format,
            } => {
                let fix = match format {
                    Format::Toml => r#"[units] angle = "degree""#,
                    Format::Json => r#""units": {"angle": "degree"}"#,
                };
                write!(
                    f,
                    "{file}: {key} = {} rad is more than a turn; if you meant degrees, add {fix}",
                    show(*value)
                )
            }
        }
    }
}

/// A file's contents as read, with the units it was written in and the warnings the reader
/// raised (each once, in the order of the file).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Loaded<T> {
    /// The validated contents, in SI units (angles in radians).
    pub value: T,
    /// The file's `[units]`.
    pub units: Units,
    /// What the reader noticed but accepted.
    pub warnings: Vec<InputWarning>,
}

/// What the walker of one file knows about its units, and the warnings it has raised.
#[derive(Debug, Default)]
pub(crate) struct UnitState {
    pub(crate) units: Units,
    pub(crate) format: Option<Format>,
    pub(crate) warnings: RefCell<Vec<InputWarning>>,
}

impl<'f> Walker<'f> {
    /// The walker of a file whose document is `root`, with the units of its `[units]` table
    /// (SI when absent, or when `root` is not a table: the caller reports that).
    pub(crate) fn for_document(
        file: &'f str,
        format: Format,
        root: &Node,
    ) -> Result<Walker<'f>, InputError> {
        let mut w = Walker::new(file);
        w.units.format = Some(format);
        if let Node::Table(entries) = root {
            let top = Table {
                path: String::new(),
                entries,
            };
            if let Some(node) = top.get("units") {
                w.units.units = w.units_table(node)?;
            }
        }
        Ok(w)
    }

    /// The file's contents with the units and the warnings raised while reading it.
    pub(crate) fn finish<T>(self, value: T) -> Loaded<T> {
        Loaded {
            value,
            units: self.units.units,
            warnings: self.units.warnings.into_inner(),
        }
    }

    fn units_table(&self, node: &Node) -> Result<Units, InputError> {
        let t = self.table(node, "units".into(), "a table ([units])")?;
        self.check_keys(&t, UNITS_KEYS)?;
        let mut units = Units::default();
        if let Some(node) = t.get("angle") {
            let names = AngleUnit::ALL.map(|(_, n)| format!("\"{n}\"")).join(" or ");
            units.angle = match node {
                Node::Str(s) => AngleUnit::from_name(s).ok_or_else(|| {
                    self.invalid(t.key("angle"), format!("must be {names}, got \"{s}\""))
                })?,
                other => {
                    return Err(self.invalid(
                        t.key("angle"),
                        format!("must be {names}, got {}", kind(other)),
                    ))
                }
            };
        }
        Ok(units)
    }

    /// An angle `x` as written at `key`, in radians: the one conversion of every angle key
    /// ([`AngleUnit::to_radians`]). In radians, |x| > 2π raises an
    /// [`InputWarning::AngleOverTurn`].
    pub(crate) fn angle_value(&self, x: f64, key: &str) -> f64 {
        let unit = self.units.units.angle;
        if unit == AngleUnit::Radian && x.abs() > TAU {
            self.units
                .warnings
                .borrow_mut()
                .push(InputWarning::AngleOverTurn {
                    file: self.file.to_owned(),
                    key: key.to_owned(),
                    value: x,
                    format: self.units.format.unwrap_or(Format::Toml),
                });
        }
        unit.to_radians(x)
    }

    /// An array of angles at `key` (one per tube), in radians.
    pub(crate) fn angle_array(&self, node: &Node, key: &str) -> Result<Vec<f64>, InputError> {
        let values = self.number_array(node, key)?;
        Ok(values
            .iter()
            .enumerate()
            .map(|(i, &x)| self.angle_value(x, &format!("{key}[{}]", i + 1)))
            .collect())
    }

    /// The optional angle `key` of table `t` (`max_rotation_excursion`, and a tube's
    /// `key_angle`), in radians.
    pub(crate) fn opt_angle(&self, t: &Table, key: &str) -> Result<Option<f64>, InputError> {
        let path = t.key(key);
        Ok(self.opt_number(t, key)?.map(|x| self.angle_value(x, &path)))
    }
}
