//! Input files (TOML or JSON): tubes, a configuration and a deployment.
//!
//! The structure is documented in docs/file-format.md: a top-level array of tables `tubes` (innermost
//! first), an optional table `configuration` and an optional table `deployment`. Unknown keys
//! are errors. Every error names the file, the key (tubes and waypoints numbered from 1) and
//! what is wrong; syntax errors give the line and column.
//!
//! ```
//! use cannula::io::{parse_str, to_toml_string, Format};
//! let text = r#"
//! [[tubes]]
//! length = 0.3
//! curvature = 12
//! bending_stiffness = 1
//! torsional_stiffness = 0.77
//!
//! [configuration]
//! extension = [0.1]
//! rotation = [0.0]
//! "#;
//! let file = parse_str(text, Format::Toml, "robot.toml").unwrap();
//! assert_eq!(file.robot.len(), 1);
//! let again = to_toml_string(&file.robot, file.configuration.as_ref(), None);
//! assert_eq!(parse_str(&again, Format::Toml, "again.toml").unwrap(), file);
//!
//! let err = parse_str("[[tubes]]\nlength = 0.3\n", Format::Toml, "robot.toml").unwrap_err();
//! assert_eq!(err.to_string(), "robot.toml: tubes[1]: missing key `curvature`");
//! ```

use std::fmt;
use std::path::Path;

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use thiserror::Error;

use crate::model::ModelError;
use crate::model::Robot;
use crate::model::{self as tube, Tube, TubeField};
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};
use crate::model::{Loads, PointForce};
use crate::study::optimize::OptimizeSettings;
pub use crate::study::Scenario;

/// The contents of an input file, validated: a [`Scenario`], the studies' view of it.
pub type InputFile = Scenario;

/// The syntax of an input file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML (`.toml`).
    Toml,
    /// JSON (`.json`), with the same structure as the TOML file.
    Json,
}

impl Format {
    /// The format for a file name's extension (`.toml` or `.json`, case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "toml" => Some(Format::Toml),
            "json" => Some(Format::Json),
            _ => None,
        }
    }

    /// A guess from the text: JSON if the first non-blank character is `{`, else TOML.
    pub fn guess(text: &str) -> Format {
        if text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('{')
        {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Toml => "TOML",
            Format::Json => "JSON",
        })
    }
}

/// Why an input file could not be loaded. The `Display` of every variant starts with the
/// file's label, then names the key (or the line and column) and the problem.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {source}")]
    Read {
        /// The file's label.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not valid TOML or JSON.
    #[error("{file}: {}{format} syntax error: {message}", position(*.line, *.column))]
    Syntax {
        /// The file's label.
        file: String,
        /// The syntax the file was read as.
        format: Format,
        /// 1-based line of the error, when known.
        line: Option<usize>,
        /// 1-based column (in characters) of the error, when known.
        column: Option<usize>,
        /// The parser's description of the problem.
        message: String,
    },
    /// A key is unknown, missing, of the wrong type or has a bad value.
    #[error("{file}: {}{problem}", key_prefix(key))]
    Invalid {
        /// The file's label.
        file: String,
        /// Path of the key, e.g. `tubes[2].curvature` (tubes numbered from 1); empty for the
        /// top level of the file.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// The values are well-formed but the model rejects them (names its own key).
    #[error("{file}: {source}")]
    Model {
        /// The file's label.
        file: String,
        /// The model's error.
        #[source]
        source: ModelError,
    },
}

fn position(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: "),
        (Some(l), None) => format!("line {l}: "),
        _ => String::new(),
    }
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("{key}: ")
    }
}

impl InputError {
    /// The file's label.
    pub fn file(&self) -> &str {
        match self {
            InputError::Read { file, .. }
            | InputError::Syntax { file, .. }
            | InputError::Invalid { file, .. }
            | InputError::Model { file, .. } => file,
        }
    }
}

/// The text of the file at `path`, its format (from the extension, else the content) and
/// its label for messages (the path as given).
pub(crate) fn read_text(path: &Path) -> Result<(String, Format, String), InputError> {
    let label = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Read {
        file: label.clone(),
        source,
    })?;
    let format = Format::from_path(path).unwrap_or_else(|| Format::guess(&text));
    Ok((text, format, label))
}

/// Reads and validates an input file. The format follows the extension (`.toml`, `.json`);
/// for any other extension it is guessed from the content (JSON if it starts with `{`).
/// Errors are labelled with `path` as given.
pub fn load(path: &Path) -> Result<InputFile, InputError> {
    let (text, format, label) = read_text(path)?;
    parse_str(&text, format, &label)
}

/// Parses and validates the text of an input file; `file_label` starts every error message.
pub fn parse_str(text: &str, format: Format, file_label: &str) -> Result<InputFile, InputError> {
    let root = parse_tree(text, format, file_label)?;
    Walker { file: file_label }.input_file(&root)
}

/// The document tree of a TOML or JSON text (syntax errors named with `file_label`).
pub(crate) fn parse_tree(text: &str, format: Format, file_label: &str) -> Result<Node, InputError> {
    match format {
        Format::Toml => parse_toml(text, file_label),
        Format::Json => parse_json(text, file_label),
    }
}

// ---------------------------------------------------------------------------------------
// A format-neutral document tree, keeping the keys' order.

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Node {
    Table(Vec<(String, Node)>),
    Array(Vec<Node>),
    Float(f64),
    Int(i128),
    Str(String),
    Bool(bool),
    Datetime,
    Null,
}

/// The key under which the toml crate passes date-times through serde.
const TOML_DATETIME_KEY: &str = "$__toml_private_datetime";

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
    type Value = Node;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Node, E> {
        Ok(Node::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Node, E> {
        Ok(Node::Int(v.into()))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Node, E> {
        Ok(Node::Int(v.into()))
    }
    fn visit_i128<E>(self, v: i128) -> Result<Node, E> {
        Ok(Node::Int(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Node, E> {
        Ok(Node::Float(v))
    }
    fn visit_str<E>(self, v: &str) -> Result<Node, E> {
        Ok(Node::Str(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Node, E> {
        Ok(Node::Str(v))
    }
    fn visit_unit<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_none<E>(self) -> Result<Node, E> {
        Ok(Node::Null)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Node, D::Error> {
        Node::deserialize(d)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Node, A::Error> {
        let mut v = Vec::new();
        while let Some(x) = seq.next_element()? {
            v.push(x);
        }
        Ok(Node::Array(v))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Node, A::Error> {
        let mut entries: Vec<(String, Node)> = Vec::new();
        while let Some(key) = map.next_key::<String>()? {
            if key == TOML_DATETIME_KEY {
                let _: de::IgnoredAny = map.next_value()?;
                return Ok(Node::Datetime);
            }
            if entries.iter().any(|(k, _)| *k == key) {
                return Err(de::Error::custom(format_args!("duplicate key `{key}`")));
            }
            let value = map.next_value()?;
            entries.push((key, value));
        }
        Ok(Node::Table(entries))
    }
}

fn parse_toml(text: &str, file: &str) -> Result<Node, InputError> {
    toml::from_str::<Node>(text).map_err(|e| {
        let (line, column) = match e.span() {
            Some(span) => {
                let (l, c) = line_column(text, span.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        InputError::Syntax {
            file: file.to_owned(),
            format: Format::Toml,
            line,
            column,
            message: one_line(e.message()),
        }
    })
}

fn parse_json(text: &str, file: &str) -> Result<Node, InputError> {
    serde_json::from_str::<Node>(text).map_err(|e| {
        // serde_json appends " at line L column C" to the message; keep the bare problem.
        let full = e.to_string();
        let message = match full.rfind(" at line ") {
            Some(i) if e.line() > 0 => full[..i].to_owned(),
            _ => full,
        };
        let known = e.line() > 0;
        InputError::Syntax {
            file: file.to_owned(),
            format: Format::Json,
            line: known.then_some(e.line()),
            // serde_json counts columns from 0 before the first character of a line.
            column: known.then_some(e.column().max(1)),
            message: one_line(&message),
        }
    })
}

/// The lines of a parser's message joined with `; `.
fn one_line(message: &str) -> String {
    let lines: Vec<&str> = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines.join("; ")
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

// ---------------------------------------------------------------------------------------
// Walking the tree into the model's types.

const TOP_KEYS: &[&str] = &["tubes", "configuration", "deployment", "loads", "optimize"];
const LOADS_KEYS: &[&str] = &[
    "tip_force",
    "tip_moment",
    "distributed_force",
    "gravity",
    "point_forces",
];
const CONFIGURATION_KEYS: &[&str] = &["extension", "rotation", "actuator_rotation"];
const DEPLOYMENT_KEYS: &[&str] = &["steps", "samples", "waypoints"];
const WAYPOINT_KEYS: &[&str] = &["t", "extension", "rotation", "actuator_rotation"];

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
    fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }
    pub(crate) fn key(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

pub(crate) struct Walker<'f> {
    pub(crate) file: &'f str,
}

impl Walker<'_> {
    pub(crate) fn invalid(&self, key: impl Into<String>, problem: impl Into<String>) -> InputError {
        InputError::Invalid {
            file: self.file.to_owned(),
            key: key.into(),
            problem: problem.into(),
        }
    }

    fn model(&self, source: ModelError) -> InputError {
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

    fn input_file(&self, root: &Node) -> Result<InputFile, InputError> {
        let top = self.table(root, String::new(), "a table of keys")?;
        self.check_keys(&top, TOP_KEYS)?;
        let tubes = match self.required(&top, "tubes")? {
            Node::Array(items) => items,
            other => {
                return Err(self.invalid(
                    "tubes",
                    format!(
                        "must be an array of tables ([[tubes]]), got {}",
                        kind(other)
                    ),
                ))
            }
        };
        let tubes = tubes
            .iter()
            .enumerate()
            .map(|(i, n)| self.tube(n, i))
            .collect::<Result<Vec<_>, _>>()?;
        let robot = Robot::new(tubes).map_err(|e| self.model(e))?;

        let configuration = match top.get("configuration") {
            Some(node) => {
                let t = self.table(node, "configuration".into(), "a table ([configuration])")?;
                self.check_keys(&t, CONFIGURATION_KEYS)?;
                let c = self.joints(&t)?;
                c.validate(&robot, "configuration.")
                    .map_err(|e| self.model(e))?;
                Some(c)
            }
            None => None,
        };
        let deployment = match top.get("deployment") {
            Some(node) => Some(self.deployment(node, &robot)?),
            None => None,
        };
        let loads = match top.get("loads") {
            Some(node) => Some(self.loads(node, &robot)?),
            None => None,
        };
        let optimize = match top.get("optimize") {
            Some(node) => Some(self.optimize(node, &robot)?),
            None => None,
        };
        Ok(InputFile {
            robot,
            configuration,
            deployment,
            loads,
            optimize,
        })
    }

    fn tube(&self, node: &Node, index: usize) -> Result<Tube, InputError> {
        self.tube_in(node, "tubes", index)
    }

    /// Tube `index` (0-based) of the array of tables `section` (`tubes`, or a design task's
    /// `catalog`), with the keys of `[[tubes]]`.
    pub(crate) fn tube_in(
        &self,
        node: &Node,
        section: &str,
        index: usize,
    ) -> Result<Tube, InputError> {
        let t = self.table(
            node,
            format!("{section}[{}]", index + 1),
            &format!("a table ([[{section}]])"),
        )?;
        self.check_keys(&t, &TubeField::input_keys())?;
        let name = match t.get("name") {
            None => None,
            Some(Node::Str(s)) => Some(s.clone()),
            Some(other) => {
                return Err(self.invalid(
                    t.key("name"),
                    format!("must be a string, got {}", kind(other)),
                ))
            }
        };
        let length = self.req_number(&t, "length")?;
        let curvature = self.req_number(&t, "curvature")?;
        let curved_length = self.opt_number(&t, "curved_length")?;
        let torsion = self.opt_number(&t, "torsion")?.unwrap_or(0.0);
        let outer = self.opt_number(&t, "outer_diameter")?;
        let inner = self.opt_number(&t, "inner_diameter")?;

        let direct: Vec<&str> = ["bending_stiffness", "torsional_stiffness"]
            .into_iter()
            .filter(|k| t.has(k))
            .collect();
        let material: Vec<&str> = ["youngs_modulus", "poisson_ratio", "shear_modulus"]
            .into_iter()
            .filter(|k| t.has(k))
            .collect();
        let mut tube = match (direct.is_empty(), material.is_empty()) {
            (false, false) => {
                return Err(self.invalid(
                    t.path.clone(),
                    format!(
                        "give the stiffness either directly (`bending_stiffness`, `torsional_stiffness`) or from \
                         the material (`youngs_modulus`, `poisson_ratio` or `shear_modulus`, `outer_diameter`, \
                         `inner_diameter`), not both; found `{}` and `{}`",
                        direct[0], material[0]
                    ),
                ))
            }
            (true, true) => {
                return Err(self.invalid(
                    t.path.clone(),
                    "missing stiffness: give `bending_stiffness` and `torsional_stiffness`, or `youngs_modulus`, \
                     `poisson_ratio` (or `shear_modulus`), `outer_diameter` and `inner_diameter`",
                ))
            }
            (false, true) => {
                let ei = self.req_number(&t, "bending_stiffness")?;
                let gj = self.req_number(&t, "torsional_stiffness")?;
                let mut tube = Tube::new(length, curvature, ei, gj);
                tube.outer_diameter = outer;
                tube.inner_diameter = inner;
                tube
            }
            (true, false) => self.material_tube(&t, length, curvature, material[0])?,
        };
        tube.name = name;
        tube.density = self.opt_number(&t, "density")?;
        tube.curved_length = curved_length.unwrap_or(length);
        tube.torsion = torsion;
        Ok(tube)
    }

    /// A 3-vector key.
    fn vector3(&self, node: &Node, key: &str) -> Result<nalgebra::Vector3<f64>, InputError> {
        let v = self.number_array(node, key)?;
        if v.len() != 3 {
            return Err(self.invalid(
                key,
                format!("must have 3 components [x, y, z], got {}", v.len()),
            ));
        }
        Ok(nalgebra::Vector3::new(v[0], v[1], v[2]))
    }

    /// The `[loads]` table (docs/loads.md "External loads").
    fn loads(&self, node: &Node, robot: &Robot) -> Result<Loads, InputError> {
        let t = self.table(node, "loads".into(), "a table ([loads])")?;
        self.check_keys(&t, LOADS_KEYS)?;
        let mut loads = Loads::default();
        for (key, slot) in [
            ("tip_force", &mut loads.tip_force),
            ("tip_moment", &mut loads.tip_moment),
            ("distributed_force", &mut loads.distributed_force),
            ("gravity", &mut loads.gravity),
        ] {
            if let Some(n) = t.get(key) {
                *slot = self.vector3(n, &t.key(key))?;
            }
        }
        if let Some(n) = t.get("point_forces") {
            let Node::Array(items) = n else {
                return Err(self.invalid(
                    t.key("point_forces"),
                    format!(
                        "must be an array of tables ([[loads.point_forces]]), got {}",
                        kind(n)
                    ),
                ));
            };
            for (i, item) in items.iter().enumerate() {
                let pt = self.table(item, format!("loads.point_forces[{}]", i + 1), "a table")?;
                self.check_keys(&pt, &["s", "force"])?;
                let s = self.req_number(&pt, "s")?;
                let force = self.vector3(self.required(&pt, "force")?, &pt.key("force"))?;
                loads.point_forces.push(PointForce { s, force });
            }
        }
        loads.validate(robot).map_err(|e| self.model(e))?;
        Ok(loads)
    }

    /// A tube whose stiffness comes from its material and cross-section (`first` is the
    /// first material key found, for messages).
    fn material_tube(
        &self,
        t: &Table,
        length: f64,
        curvature: f64,
        first: &str,
    ) -> Result<Tube, InputError> {
        let needed = |key: &str| -> Result<f64, InputError> {
            match t.get(key) {
                Some(n) => self.number(n, &t.key(key)),
                None => Err(self.invalid(
                    t.path.clone(),
                    format!("missing key `{key}` (needed with `{first}`)"),
                )),
            }
        };
        let e = needed("youngs_modulus")?;
        let e = self.positive(t, "youngs_modulus", e)?;
        let both = "give `poisson_ratio` or `shear_modulus`, not both";
        let neither =
            "missing key `poisson_ratio` (or `shear_modulus`), needed with `youngs_modulus`";
        let g = match self.one_of(t, ["poisson_ratio", "shear_modulus"], both, neither)? {
            (0, nu) => {
                let nu = self.number(nu, &t.key("poisson_ratio"))?;
                if !(nu > -1.0 && nu <= 0.5) {
                    return Err(self.invalid(
                        t.key("poisson_ratio"),
                        format!("must be in (-1, 0.5], got {}", show(nu)),
                    ));
                }
                tube::shear_modulus(e, nu)
            }
            (_, g) => {
                let g = self.number(g, &t.key("shear_modulus"))?;
                self.positive(t, "shear_modulus", g)?
            }
        };
        let od = needed("outer_diameter")?;
        let od = self.positive(t, "outer_diameter", od)?;
        let id = needed("inner_diameter")?;
        if id < 0.0 {
            return Err(self.invalid(
                t.key("inner_diameter"),
                format!("must not be negative, got {}", show(id)),
            ));
        }
        if id >= od {
            return Err(self.invalid(
                t.key("inner_diameter"),
                format!("{} is not below the outer diameter {}", show(id), show(od)),
            ));
        }
        Ok(Tube::from_material(length, curvature, e, g, od, id))
    }

    /// Which one of two keys `t` gives, with its value; `both` or `neither` as the problem
    /// otherwise.
    fn one_of<'n>(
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

    /// Extension and exactly one rotation input from a configuration or waypoint table.
    fn joints(&self, t: &Table) -> Result<Configuration, InputError> {
        let extension = self.number_array(self.required(t, "extension")?, &t.key("extension"))?;
        let both = "give exactly one of `rotation` and `actuator_rotation`, not both";
        let neither = "give exactly one of `rotation` and `actuator_rotation`; neither is given";
        let rotation = match self.one_of(t, ["rotation", "actuator_rotation"], both, neither)? {
            (0, r) => Rotation::Base(self.number_array(r, &t.key("rotation"))?),
            (_, a) => Rotation::Actuator(self.number_array(a, &t.key("actuator_rotation"))?),
        };
        Ok(Configuration {
            extension,
            rotation,
        })
    }

    fn deployment(&self, node: &Node, robot: &Robot) -> Result<Deployment, InputError> {
        let t = self.table(node, "deployment".into(), "a table ([deployment])")?;
        self.check_keys(&t, DEPLOYMENT_KEYS)?;
        let steps = self.positive_integer(&t, "steps")?;
        let samples = self.positive_integer(&t, "samples")?;
        let items = match self.required(&t, "waypoints")? {
            Node::Array(items) => items,
            other => {
                return Err(self.invalid(
                    t.key("waypoints"),
                    format!(
                        "must be an array of tables ([[deployment.waypoints]]), got {}",
                        kind(other)
                    ),
                ))
            }
        };
        let mut waypoints: Vec<Waypoint> = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let w = self.table(
                item,
                format!("deployment.waypoints[{}]", i + 1),
                "a table ([[deployment.waypoints]])",
            )?;
            self.check_keys(&w, WAYPOINT_KEYS)?;
            let tkey = w.key("t");
            let time = self.req_number(&w, "t")?;
            if !(0.0..=1.0).contains(&time) {
                return Err(self.invalid(
                    tkey,
                    format!("must be a number in [0, 1], got {}", show(time)),
                ));
            }
            if i == 0 && time != 0.0 {
                return Err(self.invalid(
                    tkey,
                    format!("the first waypoint must be at t = 0, got {}", show(time)),
                ));
            }
            if let Some(prev) = waypoints.last() {
                if time <= prev.t {
                    return Err(self.invalid(
                        tkey,
                        format!(
                            "{} does not come after the previous waypoint's t = {}",
                            show(time),
                            show(prev.t)
                        ),
                    ));
                }
            }
            if i + 1 == items.len() && i > 0 && time != 1.0 {
                return Err(self.invalid(
                    tkey,
                    format!("the last waypoint must be at t = 1, got {}", show(time)),
                ));
            }
            let c = self.joints(&w)?;
            if let Some(first) = waypoints.first() {
                let k0 = first.configuration.rotation.key();
                if c.rotation.key() != k0 {
                    return Err(self.invalid(
                        w.key(c.rotation.key()),
                        format!("every waypoint must give the same rotation input; waypoints[1] gives `{k0}`"),
                    ));
                }
            }
            c.validate(robot, &format!("{}.", w.path))
                .map_err(|e| self.model(e))?;
            waypoints.push(Waypoint {
                t: time,
                configuration: c,
            });
        }
        let d = Deployment {
            steps,
            samples,
            waypoints,
        };
        d.validate(robot, "deployment.")
            .map_err(|e| self.model(e))?;
        Ok(d)
    }
}

// The `[optimize]` table (study::optimize): absent keys keep their defaults.
impl Walker<'_> {
    /// A non-negative integer.
    fn count(&self, node: &Node, key: &str) -> Result<u64, InputError> {
        match node {
            Node::Int(i) => u64::try_from(*i)
                .map_err(|_| self.invalid(key, format!("must be a non-negative integer, got {i}"))),
            Node::Float(x) if x.fract() == 0.0 && (0.0..9.007e15).contains(x) => Ok(*x as u64),
            other => Err(self.invalid(
                key,
                format!(
                    "must be a non-negative integer, got {}",
                    match other {
                        Node::Float(x) => show(*x),
                        o => kind(o).to_owned(),
                    }
                ),
            )),
        }
    }

    fn optimize(&self, node: &Node, robot: &Robot) -> Result<OptimizeSettings, InputError> {
        let t = self.table(node, "optimize".into(), "a table ([optimize])")?;
        self.check_keys(&t, OptimizeSettings::KEYS)?;
        let mut o = OptimizeSettings::default();
        let int = |key: &str| -> Result<Option<u64>, InputError> {
            t.get(key).map(|n| self.count(n, &t.key(key))).transpose()
        };
        let size = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        for (key, field) in [
            ("knots", &mut o.knots),
            ("budget", &mut o.budget),
            ("steps", &mut o.steps),
            ("samples", &mut o.samples),
            ("coarse_steps", &mut o.coarse_steps),
            ("coarse_samples", &mut o.coarse_samples),
        ] {
            if let Some(v) = int(key)? {
                *field = size(v);
            }
        }
        if let Some(v) = int("seed")? {
            o.seed = v;
        }
        for (key, field) in [
            ("refine_share", &mut o.refine_share),
            ("step_size", &mut o.step_size),
        ] {
            if let Some(v) = self.opt_number(&t, key)? {
                *field = v;
            }
        }
        o.max_rotation_excursion = self.opt_number(&t, "max_rotation_excursion")?;
        match t.get("insertion_only") {
            None => {}
            Some(Node::Bool(b)) => o.insertion_only = *b,
            Some(other) => {
                return Err(self.invalid(
                    t.key("insertion_only"),
                    format!("must be a boolean, got {}", kind(other)),
                ))
            }
        }
        if let Some(node) = t.get("fixed_rotation") {
            let key = t.key("fixed_rotation");
            let Node::Array(items) = node else {
                return Err(self.invalid(
                    key,
                    format!("must be an array of tube numbers, got {}", kind(node)),
                ));
            };
            o.fixed_rotation = items
                .iter()
                .enumerate()
                .map(|(i, n)| self.count(n, &format!("{key}[{}]", i + 1)).map(size))
                .collect::<Result<_, _>>()?;
        }
        o.validate(robot)
            .map_err(|e| self.invalid(format!("optimize.{}", e.key), e.problem))?;
        Ok(o)
    }
}

// ---------------------------------------------------------------------------------------
// Writing.

fn toml_float(x: f64) -> String {
    toml::Value::Float(x).to_string()
}

fn toml_floats(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| toml_float(x)).collect();
    format!("[{}]", items.join(", "))
}

fn write_joints(out: &mut String, c: &Configuration) {
    out.push_str(&format!("extension = {}\n", toml_floats(&c.extension)));
    out.push_str(&format!(
        "{} = {}\n",
        c.rotation.key(),
        toml_floats(c.rotation.values())
    ));
}

/// The TOML input file (the keys of docs/file-format.md) of a robot and, optionally, a configuration and a
/// deployment. Stiffness is written directly (`bending_stiffness`, `torsional_stiffness`),
/// with the diameters when known; numbers are written so that they read back exactly, so
/// `parse_str(&to_toml_string(r, c, d), Format::Toml, _)` gives back `r`, `c` and `d`.
pub fn to_toml_string(
    robot: &Robot,
    configuration: Option<&Configuration>,
    deployment: Option<&Deployment>,
) -> String {
    let mut out = String::from("# cannula input file; tubes innermost first, SI units\n");
    for t in robot.tubes() {
        out.push_str("\n[[tubes]]\n");
        if let Some(name) = &t.name {
            out.push_str(&format!("name = {}\n", toml::Value::String(name.clone())));
        }
        for field in TubeField::ALL {
            if let Some(x) = field.get(t) {
                out.push_str(&format!("{} = {}\n", field.key(), toml_float(x)));
            }
        }
    }
    if let Some(c) = configuration {
        out.push_str("\n[configuration]\n");
        write_joints(&mut out, c);
    }
    if let Some(d) = deployment {
        out.push_str(&format!(
            "\n[deployment]\nsteps = {}\nsamples = {}\n",
            d.steps, d.samples
        ));
        for w in &d.waypoints {
            out.push_str(&format!(
                "\n[[deployment.waypoints]]\nt = {}\n",
                toml_float(w.t)
            ));
            write_joints(&mut out, &w.configuration);
        }
    }
    out
}

/// The `[loads]` table of `loads` in the file format (numbers written to read back exactly),
/// to append to [`to_toml_string`]'s text; empty when every load is zero.
pub fn loads_to_toml_string(loads: &Loads) -> String {
    if loads.is_zero() {
        return String::new();
    }
    let vector = |v: &nalgebra::Vector3<f64>| {
        format!(
            "[{}, {}, {}]",
            toml_float(v.x),
            toml_float(v.y),
            toml_float(v.z)
        )
    };
    let mut out = String::from("\n[loads]\n");
    let zero = nalgebra::Vector3::zeros();
    for (key, v) in [
        ("tip_force", &loads.tip_force),
        ("tip_moment", &loads.tip_moment),
        ("distributed_force", &loads.distributed_force),
        ("gravity", &loads.gravity),
    ] {
        if *v != zero {
            out.push_str(&format!("{key} = {}\n", vector(v)));
        }
    }
    for p in &loads.point_forces {
        out.push_str(&format!(
            "\n[[loads.point_forces]]\ns = {}\nforce = {}\n",
            toml_float(p.s),
            vector(&p.force)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_characters() {
        let text = "a\nbé = c\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 2), (2, 1));
        // 'é' is two bytes; the space after it is column 3.
        assert_eq!(line_column(text, 5), (2, 3));
        assert_eq!(line_column(text, 1000), (3, 1));
    }

    #[test]
    fn floats_are_written_as_toml_floats() {
        assert_eq!(toml_float(1.0), "1.0");
        assert_eq!(toml_float(0.3), "0.3");
        let tiny = toml_float(1e-300);
        assert_eq!(tiny.parse::<f64>().unwrap(), 1e-300);
    }
}
