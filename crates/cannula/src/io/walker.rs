//! Walking a document tree into the model's types: tables with their key paths, and the
//! checks every key goes through (types, finiteness, signs, unknown keys), each error naming
//! the file and the key.

use crate::io::error::InputError;
use crate::io::tree::Node;
use crate::io::units::UnitState;
use crate::model::ModelError;

pub(crate) fn kind(node: &Node) -> &'static str {
    match node {
        Node::Table(_) => "a table",
        Node::Array(_) => "an array",
        Node::Float(_) | Node::Int(_) => "a number",
        Node::Str(_) => "a string",
        Node::Bool(_) => "a boolean",
        Node::Datetime => "a date-time",
        Node::Null => "null",
    }
}

/// A number as TOML spells it (`inf`, `-inf`, `nan`), else Rust's shortest round-trip form.
pub(crate) fn show(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        x.to_string()
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_owned()
    } else {
        format!("{path}.{key}")
    }
}

/// A table with its path, for key look-ups and messages.
pub(crate) struct Table<'a> {
    pub(crate) path: String,
    pub(crate) entries: &'a [(String, Node)],
}

impl<'a> Table<'a> {
    pub(crate) fn get(&self, key: &str) -> Option<&'a Node> {
        self.entries.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
    pub(crate) fn key(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

pub(crate) struct Walker<'f> {
    pub(crate) file: &'f str,
    /// The file's `[units]` and the warnings raised so far (`io/units.rs`).
    pub(crate) units: UnitState,
}

impl<'f> Walker<'f> {
    /// A walker of file `file` in SI units.
    pub(crate) fn new(file: &'f str) -> Walker<'f> {
        Walker {
            file,
            units: UnitState::default(),
        }
    }
}

impl Walker<'_> {
    pub(crate) fn invalid(&self, key: impl Into<String>, problem: impl Into<String>) -> InputError {
        InputError::Invalid {
            file: self.file.to_owned(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    pub(crate) fn model(&self, source: ModelError) -> InputError {
        InputError::Model {
            file: self.file.to_owned(),
            source,
        }
    }

    pub(crate) fn table<'a>(
        &self,
        node: &'a Node,
        path: String,
        what: &str,
    ) -> Result<Table<'a>, InputError> {
        match node {
            Node::Table(entries) => Ok(Table { path, entries }),
            other => Err(self.invalid(path, format!("must be {what}, got {}", kind(other)))),
        }
    }

    pub(crate) fn check_keys(&self, t: &Table, known: &[&str]) -> Result<(), InputError> {
        if let Some((k, _)) = t.entries.iter().find(|(k, _)| !known.contains(&k.as_str())) {
            let list = known.join(", ");
            let problem = if t.path.is_empty() {
                format!("unknown top-level key `{k}` (known keys: {list})")
            } else {
                format!("unknown key `{k}` (known keys: {list})")
            };
            return Err(self.invalid(t.path.clone(), problem));
        }
        Ok(())
    }

    pub(crate) fn required<'a>(&self, t: &Table<'a>, key: &str) -> Result<&'a Node, InputError> {
        t.get(key)
            .ok_or_else(|| self.invalid(t.path.clone(), format!("missing key `{key}`")))
    }

    pub(crate) fn number(&self, node: &Node, key: &str) -> Result<f64, InputError> {
        let x = match node {
            Node::Float(x) => *x,
            Node::Int(i) => *i as f64,
            other => {
                return Err(self.invalid(key, format!("must be a number, got {}", kind(other))))
            }
        };
        if !x.is_finite() {
            return Err(self.invalid(key, format!("must be a finite number, got {}", show(x))));
        }
        Ok(x)
    }

    pub(crate) fn opt_number(&self, t: &Table, key: &str) -> Result<Option<f64>, InputError> {
        t.get(key).map(|n| self.number(n, &t.key(key))).transpose()
    }

    pub(crate) fn req_number(&self, t: &Table, key: &str) -> Result<f64, InputError> {
        let n = self.required(t, key)?;
        self.number(n, &t.key(key))
    }

    pub(crate) fn positive(&self, t: &Table, key: &str, x: f64) -> Result<f64, InputError> {
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(t.key(key), format!("must be positive, got {}", show(x))))
        }
    }

    pub(crate) fn positive_integer(&self, t: &Table, key: &str) -> Result<usize, InputError> {
        let path = t.key(key);
        let node = self.required(t, key)?;
        let bad = |got: String| {
            self.invalid(
                path.clone(),
                format!("must be a positive integer, got {got}"),
            )
        };
        match node {
            Node::Int(i) if *i >= 1 => usize::try_from(*i).map_err(|_| bad(i.to_string())),
            Node::Int(i) => Err(bad(i.to_string())),
            // A float is refused even when integral (`200.0`): the key is a count.
            Node::Float(x) if x.is_finite() && x.fract() == 0.0 => Err(bad(format!(
                "{x:?}, a floating-point number; write it without a decimal point or exponent"
            ))),
            Node::Float(x) => Err(bad(show(*x))),
            other => Err(bad(kind(other).to_owned())),
        }
    }

    pub(crate) fn number_array(&self, node: &Node, key: &str) -> Result<Vec<f64>, InputError> {
        match node {
            Node::Array(items) => items
                .iter()
                .enumerate()
                .map(|(i, n)| self.number(n, &format!("{key}[{}]", i + 1)))
                .collect(),
            other => Err(self.invalid(
                key,
                format!("must be an array of numbers, got {}", kind(other)),
            )),
        }
    }

    /// A 3-vector key.
    pub(crate) fn vector3(
        &self,
        node: &Node,
        key: &str,
    ) -> Result<nalgebra::Vector3<f64>, InputError> {
        let v = self.number_array(node, key)?;
        if v.len() != 3 {
            return Err(self.invalid(
                key,
                format!("must have 3 components [x, y, z], got {}", v.len()),
            ));
        }
        Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
    }

    /// Which one of two keys `t` gives, with its value; `both` or `neither` as the problem
    /// otherwise.
    pub(crate) fn one_of<'n>(
        &self,
        t: &Table<'n>,
        keys: [&str; 2],
        both: &str,
        neither: &str,
    ) -> Result<(usize, &'n Node), InputError> {
        match (t.get(keys[0]), t.get(keys[1])) {
            (Some(a), None) => Ok((0, a)),
            (None, Some(b)) => Ok((1, b)),
            (Some(_), Some(_)) => Err(self.invalid(t.path.clone(), both)),
            (None, None) => Err(self.invalid(t.path.clone(), neither)),
        }
    }
}
