//! Input files (TOML or JSON): tubes, a model (`[loads]`), a configuration, a deployment
//! and `[optimize]` settings, read into a [`Scenario`].
//!
//! The structure is documented in docs/file-format.md: a top-level array of tables `tubes` (innermost
//! first), an optional table `configuration` and an optional table `deployment` (and
//! `loads`, `optimize`, `units`: [`TOP_KEYS`]). Unknown keys are errors; a file with a
//! `catalog` is a design task ([`InputError::DesignTask`]). Every error names the file, the key (tubes and waypoints numbered from 1) and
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

use std::path::Path;

use crate::io::error::InputError;
use crate::io::format::{parse_tree, read_text, Format};
use crate::io::schema;
use crate::io::tree::Node;
use crate::io::units::Loaded;
use crate::io::walker::{kind, show, Table, Walker};
use crate::mechanics::Model;
use crate::model::Robot;
use crate::model::{Configuration, Rotation};
use crate::model::{Deployment, Waypoint};
use crate::model::{Friction, FrictionInitial, Loads, PointForce};
pub use crate::study::Scenario;

/// The contents of an input file, validated: a [`Scenario`], the studies' view of it.
pub type InputFile = Scenario;

/// Reads and validates an input file. The format follows the extension (`.toml`, `.json`);
/// for any other extension it is guessed from the content (JSON if it starts with `{`).
/// Errors are labelled with `path` as given. [`read`] also gives the file's units and
/// warnings.
pub fn load(path: &Path) -> Result<InputFile, InputError> {
    read(path).map(|file| file.value)
}

/// Parses and validates the text of an input file; `file_label` starts every error message.
pub fn parse_str(text: &str, format: Format, file_label: &str) -> Result<InputFile, InputError> {
    read_str(text, format, file_label).map(|file| file.value)
}

/// [`load`], with the file's `[units]` and the warnings raised while reading it (angles in
/// radians above a turn: docs/file-format.md "Units").
pub fn read(path: &Path) -> Result<Loaded<InputFile>, InputError> {
    let (text, format, label) = read_text(path)?;
    read_str(&text, format, &label)
}

/// [`parse_str`], with the file's `[units]` and warnings.
pub fn read_str(
    text: &str,
    format: Format,
    file_label: &str,
) -> Result<Loaded<InputFile>, InputError> {
    let root = parse_tree(text, format, file_label, schema::input_keys)?;
    let walker = Walker::for_document(file_label, format, &root)?;
    let file = walker.input_file(&root)?;
    Ok(walker.finish(file))
}

/// The top-level keys of an input file (docs/file-format.md "Top level").
pub const TOP_KEYS: &[&str] = &[
    "tubes",
    "configuration",
    "deployment",
    "loads",
    "friction",
    "optimize",
    "units",
];
pub(crate) const LOADS_KEYS: &[&str] = &[
    "tip_force",
    "tip_moment",
    "distributed_force",
    "gravity",
    "point_forces",
];
pub(crate) const FRICTION_KEYS: &[&str] =
    &["torque_per_length", "moment_jump_coefficient", "initial"];
pub(crate) const CONFIGURATION_KEYS: &[&str] = &["extension", "rotation", "actuator_rotation"];
pub(crate) const DEPLOYMENT_KEYS: &[&str] = &["steps", "samples", "waypoints"];
pub(crate) const WAYPOINT_KEYS: &[&str] = &["t", "extension", "rotation", "actuator_rotation"];
pub(crate) const POINT_FORCE_KEYS: &[&str] = &["s", "force"];

impl Walker<'_> {
    fn input_file(&self, root: &Node) -> Result<InputFile, InputError> {
        let top = self.table(root, String::new(), "a table of keys")?;
        if top.get("catalog").is_some() {
            return Err(InputError::DesignTask {
                file: self.file.to_owned(),
            });
        }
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
        let friction = match top.get("friction") {
            Some(node) => Some(self.friction(node)?),
            None => None,
        };
        let model = Model::of_file(loads, friction).map_err(|e| self.model(e))?;
        let optimize = match top.get("optimize") {
            Some(node) => Some(self.optimize(node, &robot)?),
            None => None,
        };
        Ok(InputFile {
            robot,
            configuration,
            deployment,
            model,
            optimize,
        })
    }

    /// Extension and exactly one rotation input from a configuration or waypoint table.
    fn joints(&self, t: &Table) -> Result<Configuration, InputError> {
        let extension = self.number_array(self.required(t, "extension")?, &t.key("extension"))?;
        let both = "give exactly one of `rotation` and `actuator_rotation`, not both";
        let neither = "give exactly one of `rotation` and `actuator_rotation`; neither is given";
        let rotation = match self.one_of(t, ["rotation", "actuator_rotation"], both, neither)? {
            (0, r) => Rotation::Base(self.angle_array(r, &t.key("rotation"))?),
            (_, a) => Rotation::Actuator(self.angle_array(a, &t.key("actuator_rotation"))?),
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
            let w = self.waypoint(item, i, items.len(), &waypoints, robot)?;
            waypoints.push(w);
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

    /// Waypoint `i` (0-based) of `count`, after the waypoints `before` it.
    fn waypoint(
        &self,
        item: &Node,
        i: usize,
        count: usize,
        before: &[Waypoint],
        robot: &Robot,
    ) -> Result<Waypoint, InputError> {
        let w = self.table(
            item,
            format!("deployment.waypoints[{}]", i + 1),
            "a table ([[deployment.waypoints]])",
        )?;
        self.check_keys(&w, WAYPOINT_KEYS)?;
        let time = self.waypoint_time(&w, i, count, before.last())?;
        let c = self.joints(&w)?;
        if let Some(first) = before.first() {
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
        Ok(Waypoint {
            t: time,
            configuration: c,
        })
    }

    /// The `t` of waypoint `i` (0-based) of `count`: in [0, 1], after the previous
    /// waypoint's, 0 for the first and 1 for the last.
    fn waypoint_time(
        &self,
        w: &Table,
        i: usize,
        count: usize,
        prev: Option<&Waypoint>,
    ) -> Result<f64, InputError> {
        let tkey = w.key("t");
        let time = self.req_number(w, "t")?;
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
        if let Some(prev) = prev {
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
        if i + 1 == count && i > 0 && time != 1.0 {
            return Err(self.invalid(
                tkey,
                format!("the last waypoint must be at t = 1, got {}", show(time)),
            ));
        }
        Ok(time)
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
                self.check_keys(&pt, POINT_FORCE_KEYS)?;
                let s = self.req_number(&pt, "s")?;
                let force = self.vector3(self.required(&pt, "force")?, &pt.key("force"))?;
                loads.point_forces.push(PointForce { s, force });
            }
        }
        loads.validate(robot).map_err(|e| self.model(e))?;
        Ok(loads)
    }

    /// The `[friction]` table (docs/friction.md): τ and μ_c default to 0, `initial` to
    /// `"frictionless"`.
    pub(crate) fn friction(&self, node: &Node) -> Result<Friction, InputError> {
        let t = self.table(node, "friction".into(), "a table ([friction])")?;
        self.check_keys(&t, FRICTION_KEYS)?;
        let mut friction = Friction::default();
        if let Some(x) = self.opt_number(&t, "torque_per_length")? {
            friction.torque_per_length = x;
        }
        if let Some(x) = self.opt_number(&t, "moment_jump_coefficient")? {
            friction.moment_jump_coefficient = x;
        }
        if let Some(n) = t.get("initial") {
            let known = FrictionInitial::KEYS
                .map(|k| format!("\"{k}\""))
                .join(" or ");
            friction.initial = match n {
                Node::Str(s) => FrictionInitial::from_key(s).ok_or_else(|| {
                    self.invalid(t.key("initial"), format!("must be {known}, got \"{s}\""))
                })?,
                other => {
                    return Err(self.invalid(
                        t.key("initial"),
                        format!("must be {known}, got {}", kind(other)),
                    ))
                }
            };
        }
        friction.validate().map_err(|e| self.model(e))?;
        Ok(friction)
    }
}
