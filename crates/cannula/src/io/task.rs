//! Design task files (TOML or JSON, docs/design.md "Design tasks"): `[[catalog]]`,
//! `[target]`, `[[obstacles]]`, `[lumen]`, `[design]`. Unknown keys are errors; every error
//! names the file and the key, as for input files, and catalog tubes are read by the same
//! code as `[[tubes]]`.
//!
//! ```
//! use cannula::io::{parse_task_str, Format};
//! let text = r#"
//! [[catalog]]
//! name = "a"
//! length = 0.3
//! curvature = 10
//! bending_stiffness = 1
//! torsional_stiffness = 0.77
//!
//! [target]
//! point = [0.0, -0.05, 0.08]
//! "#;
//! let task = parse_task_str(text, Format::Toml, "task.toml").unwrap();
//! assert_eq!(task.target.tolerance, 1e-3);
//! let err = parse_task_str("[target]\npoint = [0, 0]\n", Format::Toml, "task.toml").unwrap_err();
//! assert_eq!(err.to_string(), "task.toml: missing key `catalog`");
//! ```

use std::path::Path;

use nalgebra::Vector3;

use crate::io::error::InputError;
use crate::io::format::{parse_tree, read_text, Format};
use crate::io::schema;
use crate::io::tree::Node;
use crate::io::units::Loaded;
use crate::io::walker::{kind, show, Table, Walker};
use crate::model::{Deployment, Friction, ModelError, Tube};
use crate::study::design::task::{
    DesignOptions, DesignTask, Lumen, Obstacle, Target, DEFAULT_DIRECTION_TOLERANCE,
    DEFAULT_TOLERANCE,
};

/// The top-level keys of a design task file (docs/design.md "Design tasks").
pub const TASK_TOP_KEYS: &[&str] = &[
    "catalog",
    "target",
    "obstacles",
    "lumen",
    "design",
    "units",
    "friction",
];
pub(crate) const TARGET_KEYS: &[&str] = &["point", "tolerance", "direction", "direction_tolerance"];
pub(crate) const OBSTACLE_KEYS: &[&str] = &["center", "radius"];
pub(crate) const LUMEN_KEYS: &[&str] = &["centreline", "radius"];
pub(crate) const DESIGN_KEYS: &[&str] = &[
    "clearance",
    "max_tubes",
    "stability_margin",
    "steps",
    "samples",
];

/// Whether `path` holds a design task rather than an input file: its text parses (in the
/// format of [`load_task`]) to a table with a top-level `catalog` key, the one key of a task
/// that no input file has. `false` when it cannot be read or parsed (the loader then says
/// why).
pub fn is_task(path: &Path) -> bool {
    let Ok((text, format, _)) = read_text(path) else {
        return false;
    };
    matches!(
        parse_tree(&text, format, "", schema::top_level_only),
        Ok(Node::Table(keys)) if keys.iter().any(|(k, _)| k == "catalog")
    )
}

/// Reads and validates a design task file; the format follows the extension, else the
/// content. Errors are labelled with `path` as given. [`read_task`] also gives the file's
/// units and warnings.
pub fn load_task(path: &Path) -> Result<DesignTask, InputError> {
    read_task(path).map(|task| task.value)
}

/// Parses and validates the text of a design task; `file_label` starts every error message.
pub fn parse_task_str(
    text: &str,
    format: Format,
    file_label: &str,
) -> Result<DesignTask, InputError> {
    read_task_str(text, format, file_label).map(|task| task.value)
}

/// [`load_task`], with the file's `[units]` and the warnings raised while reading it.
pub fn read_task(path: &Path) -> Result<Loaded<DesignTask>, InputError> {
    let (text, format, label) = read_text(path)?;
    read_task_str(&text, format, &label)
}

/// [`parse_task_str`], with the file's `[units]` and warnings.
pub fn read_task_str(
    text: &str,
    format: Format,
    file_label: &str,
) -> Result<Loaded<DesignTask>, InputError> {
    let root = parse_tree(text, format, file_label, schema::task_keys)?;
    let w = Walker::for_document(file_label, format, &root)?;
    let task = task(&w, &root)?;
    Ok(w.finish(task))
}

fn task(w: &Walker, root: &Node) -> Result<DesignTask, InputError> {
    let top = w.table(root, String::new(), "a table of keys")?;
    w.check_keys(&top, TASK_TOP_KEYS)?;
    let catalog = catalog(w, w.required(&top, "catalog")?)?;
    let target = target(w, w.required(&top, "target")?)?;
    let obstacles = match top.get("obstacles") {
        Some(node) => array_of_tables(w, node, "obstacles")?
            .iter()
            .enumerate()
            .map(|(i, n)| obstacle(w, n, i))
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    let lumen = top.get("lumen").map(|n| lumen(w, n)).transpose()?;
    let design = match top.get("design") {
        Some(node) => design(w, node)?,
        None => DesignOptions::default(),
    };
    let friction = match top.get("friction") {
        Some(node) => w.friction(node)?,
        None => Friction::default(),
    };
    if !friction.is_zero() {
        refuse_keyed_under_friction(w, &catalog)?;
    }
    Ok(DesignTask {
        catalog,
        target,
        obstacles,
        lumen,
        design,
        friction,
    })
}

/// The friction model takes unkeyed tubes (docs/friction.md, "Limits"): a keyed catalog
/// tube under `[friction]` is refused, naming it, rather than left out of the search.
fn refuse_keyed_under_friction(w: &Walker, catalog: &[Tube]) -> Result<(), InputError> {
    match catalog.iter().position(|t| t.key.is_some()) {
        Some(i) => Err(w.invalid(
            "friction",
            format!(
                "the friction model takes unkeyed tubes so far, and catalog[{}] (`{}`) is \
                 keyed: remove `keyed` from it or the [friction] table (docs/friction.md)",
                i + 1,
                catalog[i].name.as_deref().unwrap_or("")
            ),
        )),
        None => Ok(()),
    }
}

fn array_of_tables<'a>(w: &Walker, node: &'a Node, key: &str) -> Result<&'a [Node], InputError> {
    match node {
        Node::Array(items) => Ok(items),
        other => Err(w.invalid(
            key,
            format!(
                "must be an array of tables ([[{key}]]), got {}",
                kind(other)
            ),
        )),
    }
}

fn catalog(w: &Walker, node: &Node) -> Result<Vec<Tube>, InputError> {
    let items = array_of_tables(w, node, "catalog")?;
    if items.is_empty() {
        return Err(w.invalid("catalog", "must list at least one tube"));
    }
    let mut tubes: Vec<Tube> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let tube = w.tube_in(item, "catalog", i)?;
        let path = format!("catalog[{}]", i + 1);
        let name = match &tube.name {
            Some(n) if !n.trim().is_empty() => n.clone(),
            Some(_) => return Err(w.invalid(format!("{path}.name"), "must not be empty")),
            None => {
                return Err(w.invalid(
                    path,
                    "missing key `name` (every catalog tube needs a unique name)",
                ))
            }
        };
        if let Some(j) = tubes.iter().position(|t| t.name.as_deref() == Some(&name)) {
            return Err(w.invalid(
                format!("{path}.name"),
                format!("`{name}` is already the name of catalog[{}]", j + 1),
            ));
        }
        if tube.precurvature.constant_form().is_none() {
            return Err(w.invalid(
                format!("{path}.{}", tube.precurvature.key()),
                "`design` takes catalog tubes of the constant form (`curvature`, \
                 `curved_length`, `torsion`): its closed forms are chains of arcs and helices \
                 (docs/design.md)",
            ));
        }
        tube.validate(i).map_err(|e| match e {
            ModelError::Tube { key, problem, .. } => w.invalid(format!("{path}.{key}"), problem),
            other => InputError::Model {
                file: w.file.to_owned(),
                source: other,
            },
        })?;
        tubes.push(tube);
    }
    Ok(tubes)
}

fn vector(w: &Walker, t: &Table, key: &str) -> Result<Vector3<f64>, InputError> {
    let path = t.key(key);
    let v = w.number_array(w.required(t, key)?, &path)?;
    match v.as_slice() {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(w.invalid(
            path,
            format!(
                "must be an array of three numbers [x, y, z], got {}",
                v.len()
            ),
        )),
    }
}

fn positive_or(w: &Walker, t: &Table, key: &str, default: f64) -> Result<f64, InputError> {
    match w.opt_number(t, key)? {
        Some(x) => w.positive(t, key, x),
        None => Ok(default),
    }
}

fn target(w: &Walker, node: &Node) -> Result<Target, InputError> {
    let t = w.table(node, "target".into(), "a table ([target])")?;
    w.check_keys(&t, TARGET_KEYS)?;
    let point = vector(w, &t, "point")?;
    let tolerance = positive_or(w, &t, "tolerance", DEFAULT_TOLERANCE)?;
    let direction = match t.get("direction") {
        Some(_) => {
            let d = vector(w, &t, "direction")?;
            let n = d.norm();
            if n == 0.0 || !n.is_finite() {
                return Err(w.invalid(t.key("direction"), "must not be the zero vector"));
            }
            Some(d / n)
        }
        None => None,
    };
    // An angle: positive as written, then in radians.
    let direction_tolerance = match w.opt_number(&t, "direction_tolerance")? {
        Some(x) => {
            let x = w.positive(&t, "direction_tolerance", x)?;
            w.angle_value(x, &t.key("direction_tolerance"))
        }
        None => DEFAULT_DIRECTION_TOLERANCE,
    };
    if t.get("direction_tolerance").is_some() && direction.is_none() {
        return Err(w.invalid(t.key("direction_tolerance"), "is given without `direction`"));
    }
    Ok(Target {
        point,
        tolerance,
        direction,
        direction_tolerance,
    })
}

fn obstacle(w: &Walker, node: &Node, index: usize) -> Result<Obstacle, InputError> {
    let t = w.table(
        node,
        format!("obstacles[{}]", index + 1),
        "a table ([[obstacles]])",
    )?;
    w.check_keys(&t, OBSTACLE_KEYS)?;
    let center = vector(w, &t, "center")?;
    let radius = w.req_number(&t, "radius")?;
    let radius = w.positive(&t, "radius", radius)?;
    Ok(Obstacle { center, radius })
}

fn lumen(w: &Walker, node: &Node) -> Result<Lumen, InputError> {
    let t = w.table(node, "lumen".into(), "a table ([lumen])")?;
    w.check_keys(&t, LUMEN_KEYS)?;
    let key = t.key("centreline");
    let points = match w.required(&t, "centreline")? {
        Node::Array(items) => items,
        other => {
            return Err(w.invalid(
                key,
                format!("must be an array of [x, y, z] points, got {}", kind(other)),
            ))
        }
    };
    if points.len() < 2 {
        return Err(w.invalid(
            key,
            format!("needs at least two points, got {}", points.len()),
        ));
    }
    let mut centreline = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let k = format!("{key}[{}]", i + 1);
        let v = w.number_array(p, &k)?;
        match v.as_slice() {
            [x, y, z] => centreline.push(Vector3::new(*x, *y, *z)),
            _ => {
                return Err(w.invalid(
                    k,
                    format!("must be a point [x, y, z], got {} numbers", v.len()),
                ))
            }
        }
    }
    let radius = w.req_number(&t, "radius")?;
    let radius = w.positive(&t, "radius", radius)?;
    Ok(Lumen { centreline, radius })
}

fn design(w: &Walker, node: &Node) -> Result<DesignOptions, InputError> {
    let t = w.table(node, "design".into(), "a table ([design])")?;
    w.check_keys(&t, DESIGN_KEYS)?;
    let mut d = DesignOptions::default();
    if let Some(c) = w.opt_number(&t, "clearance")? {
        if c < 0.0 {
            return Err(w.invalid(
                t.key("clearance"),
                format!("must not be negative, got {}", show(c)),
            ));
        }
        d.clearance = c;
    }
    if t.get("max_tubes").is_some() {
        let n = w.positive_integer(&t, "max_tubes")?;
        if n > crate::study::design::MAX_SET {
            return Err(w.invalid(
                t.key("max_tubes"),
                format!("must be 1, 2, 3 or 4 (4 for keyed sets only), got {n}"),
            ));
        }
        d.max_tubes = n;
    }
    if let Some(m) = w.opt_number(&t, "stability_margin")? {
        let limit = std::f64::consts::PI.powi(2) / 4.0;
        if !(0.0..limit).contains(&m) {
            return Err(w.invalid(
                t.key("stability_margin"),
                format!("must be in [0, π²/4 = {limit:.4}), got {}", show(m)),
            ));
        }
        d.stability_margin = m;
    }
    if t.get("steps").is_some() {
        d.steps = w.positive_integer(&t, "steps")?;
    }
    if t.get("samples").is_some() {
        d.samples = w.positive_integer(&t, "samples")?;
        if d.samples < 2 {
            return Err(w.invalid(t.key("samples"), "must be at least 2, got 1"));
        }
    }
    // The designs' deployments have these steps and samples: the bounds of `[deployment]`.
    let sizes = Deployment {
        steps: d.steps,
        samples: d.samples,
        waypoints: Vec::new(),
    };
    sizes.check_sizes("design.").map_err(|e| w.model(e))?;
    Ok(d)
}
