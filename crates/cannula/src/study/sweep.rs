//! Parameter sweeps: one input of an input file varied over a list of values, each variant
//! evaluated (in parallel) for its follow-the-leader error E or its tip position.
//!
//! A parameter is named by a *path* into the file, spelt as the file's keys are and with
//! indices counted from 1, as everywhere in this project's messages:
//!
//! | path | what it sets |
//! | --- | --- |
//! | `tubes[I].FIELD` | a number of tube I: `length`, `curved_length`, `curvature`, `torsion`, `bending_stiffness`, `torsional_stiffness` |
//! | `configuration.KEY[J]` | joint J of the `[configuration]`: `extension`, `rotation`, `actuator_rotation` |
//! | `deployment.waypoints[W].KEY[J]` | joint J of waypoint W of the `[deployment]` (same keys) |
//! | `deployment.waypoints[W].t` | the time of waypoint W |
//! | `loads.KEY[J]` | component J (x, y, z = 1, 2, 3) of a `[loads]` vector: `tip_force`, `tip_moment`, `distributed_force`, `gravity` |
//!
//! A file with non-zero `[loads]` is evaluated with the loaded model (the tip under load, or E
//! of the deployment under load); a load path on a file without `[loads]` starts from zero
//! loads.
//!
//! Leaving an index out sets every one: `tubes.curvature` is the curvature of every tube,
//! `deployment.waypoints.rotation[2]` the rotation of tube 2 in every waypoint (a rotation held
//! fixed through the deployment), `deployment.waypoints[2].extension` the extension of every
//! tube at waypoint 2.
//!
//! Every variant is validated as a loaded file is ([`apply`]); a value that makes the file
//! invalid is an error naming the path, the value and the problem. What is evaluated follows
//! from the path ([`Measure::for_path`]): E (eq. 14) of the deployment for a deployment path, the
//! tip position for a configuration path, and for a tube path E if the file has a
//! `[deployment]`, else the tip position.
//!
//! ```
//! use cannula::study::sweep::{apply, linspace, ParamPath};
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
//! let file = cannula::io::parse_str(text, cannula::io::Format::Toml, "robot.toml").unwrap();
//! let path: ParamPath = "configuration.rotation[1]".parse().unwrap();
//! let turned = apply(&file, &path, 1.5).unwrap();
//! assert_eq!(turned.configuration.unwrap().rotation.values(), &[1.5]);
//! // Tube 1 is 0.3 m long: an extension of 0.4 m makes the file invalid.
//! let err = apply(&file, &"configuration.extension[1]".parse().unwrap(), 0.4).unwrap_err();
//! assert!(err.to_string().starts_with("configuration.extension[1] = 0.4: "));
//! assert_eq!(linspace(0.0, 1.0, 5), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
//! ```

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::numerics::parallel;
use nalgebra::Vector3;
use thiserror::Error;

use crate::analysis::ftl::{ftl_error, run_deployment, DeploymentError, FtlMetric};
use crate::mechanics::{SolveError, SolverOptions};
use crate::model::{Configuration, Loads, Rotation};
use crate::model::{Robot, TubeField};
use crate::study::Scenario;

/// A joint-value array of a configuration or waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKey {
    /// `extension` e_i (m).
    Extension,
    /// `rotation` ψ_i(0) (rad).
    Rotation,
    /// `actuator_rotation` α_i (rad).
    ActuatorRotation,
}

impl JointKey {
    /// The key in files.
    pub fn key(self) -> &'static str {
        match self {
            JointKey::Extension => "extension",
            JointKey::Rotation => "rotation",
            JointKey::ActuatorRotation => "actuator_rotation",
        }
    }

    /// The unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            JointKey::Extension => "m",
            JointKey::Rotation | JointKey::ActuatorRotation => "rad",
        }
    }

    fn parse(s: &str) -> Option<JointKey> {
        match s {
            "extension" => Some(JointKey::Extension),
            "rotation" => Some(JointKey::Rotation),
            "actuator_rotation" => Some(JointKey::ActuatorRotation),
            _ => None,
        }
    }
}

/// A vector of the `[loads]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LoadKey {
    /// `tip_force` (N).
    TipForce,
    /// `tip_moment` (N·m).
    TipMoment,
    /// `distributed_force` (N/m).
    DistributedForce,
    /// `gravity` (m/s²).
    Gravity,
}

impl LoadKey {
    /// Every key, in the file format's order.
    pub const ALL: [LoadKey; 4] = [
        LoadKey::TipForce,
        LoadKey::TipMoment,
        LoadKey::DistributedForce,
        LoadKey::Gravity,
    ];

    /// The key in files.
    pub fn key(self) -> &'static str {
        match self {
            LoadKey::TipForce => "tip_force",
            LoadKey::TipMoment => "tip_moment",
            LoadKey::DistributedForce => "distributed_force",
            LoadKey::Gravity => "gravity",
        }
    }

    /// The unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            LoadKey::TipForce => "N",
            LoadKey::TipMoment => "N·m",
            LoadKey::DistributedForce => "N/m",
            LoadKey::Gravity => "m/s²",
        }
    }

    /// The vector in `loads`.
    pub fn vector(self, loads: &mut Loads) -> &mut Vector3<f64> {
        match self {
            LoadKey::TipForce => &mut loads.tip_force,
            LoadKey::TipMoment => &mut loads.tip_moment,
            LoadKey::DistributedForce => &mut loads.distributed_force,
            LoadKey::Gravity => &mut loads.gravity,
        }
    }

    fn parse(s: &str) -> Option<LoadKey> {
        LoadKey::ALL.into_iter().find(|k| k.key() == s)
    }
}

/// A parameter of an input file. Indices are 0-based here (`None`: every tube or waypoint) and
/// 1-based in the text form ([`FromStr`], [`fmt::Display`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamPath {
    /// `tubes[I].FIELD` or `tubes.FIELD`.
    Tube {
        /// 0-based tube index; `None` for every tube.
        tube: Option<usize>,
        /// The number set.
        field: TubeField,
    },
    /// `configuration.KEY[J]` or `configuration.KEY`.
    Configuration {
        /// The joint array.
        key: JointKey,
        /// 0-based tube index; `None` for every tube.
        tube: Option<usize>,
    },
    /// `deployment.waypoints[W].KEY[J]`, with either index optional.
    Waypoint {
        /// 0-based waypoint index; `None` for every waypoint.
        waypoint: Option<usize>,
        /// The joint array.
        key: JointKey,
        /// 0-based tube index; `None` for every tube.
        tube: Option<usize>,
    },
    /// `deployment.waypoints[W].t`.
    WaypointTime {
        /// 0-based waypoint index.
        waypoint: usize,
    },
    /// `loads.KEY[J]` or `loads.KEY`.
    Load {
        /// The load vector.
        key: LoadKey,
        /// 0-based component (x, y, z); `None` for every component.
        component: Option<usize>,
    },
}

/// The accepted forms of a path, for messages.
pub const VALID_FORMS: &str = "tubes[I].FIELD (FIELD: length, curved_length, curvature, \
torsion, bending_stiffness, torsional_stiffness), configuration.KEY[J] and \
deployment.waypoints[W].KEY[J] (KEY: extension, rotation, actuator_rotation), \
deployment.waypoints[W].t, loads.KEY[J] (KEY: tip_force, tip_moment, distributed_force, \
gravity; J = 1, 2, 3 for x, y, z); indices count from 1, and leaving one out sets every tube or \
waypoint (e.g. tubes.curvature, deployment.waypoints.rotation[2])";

/// Why a sweep could not be set up or run. Every message starts with the path.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The path is not one of the accepted forms, or does not fit the file.
    #[error("{path}: {problem}")]
    Path {
        /// The path as given.
        path: String,
        /// What is wrong (for an unknown path, with the valid forms).
        problem: String,
    },
    /// The value makes the file invalid.
    #[error("{path} = {value}: {problem}")]
    Invalid {
        /// The path.
        path: String,
        /// The value.
        value: f64,
        /// The validation error (naming its own key).
        problem: String,
    },
    /// Solving the variant failed.
    #[error("{path} = {value}: {source}")]
    Evaluate {
        /// The path.
        path: String,
        /// The value.
        value: f64,
        /// The solver's or the deployment's error (boxed: it is large, and rare).
        #[source]
        source: Box<EvaluateError>,
    },
}

/// Why one variant could not be evaluated.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EvaluateError {
    /// The measure needs a table the file does not have (`"deployment"` or `"configuration"`).
    #[error("the file has no [{0}] table")]
    MissingTable(&'static str),
    /// The configuration could not be solved.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The deployment could not be solved.
    #[error(transparent)]
    Deployment(#[from] DeploymentError),
}

/// One `name` or `name[index]` segment of a path (index as written, 1-based).
fn segment(s: &str) -> Result<(&str, Option<usize>), String> {
    let Some(open) = s.find('[') else {
        return Ok((s, None));
    };
    let name = &s[..open];
    let rest = &s[open + 1..];
    let inner = rest
        .strip_suffix(']')
        .ok_or_else(|| format!("`{s}`: an index must be written [N] at the end of the key"))?;
    let i: usize = inner
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: the index `{inner}` is not a whole number"))?;
    if i == 0 {
        return Err(format!("`{s}`: indices count from 1"));
    }
    Ok((name, Some(i)))
}

impl FromStr for ParamPath {
    type Err = SweepError;

    fn from_str(text: &str) -> Result<Self, SweepError> {
        let err = |problem: String| SweepError::Path {
            path: text.to_owned(),
            problem,
        };
        let unknown = || {
            err(format!(
                "unknown parameter path; the valid forms are {VALID_FORMS}"
            ))
        };
        let parts: Vec<&str> = text.trim().split('.').collect();
        let segs = parts
            .iter()
            .map(|p| segment(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        let zero = |i: Option<usize>| i.map(|i| i - 1);
        match segs.as_slice() {
            [("tubes", tube), (field, None)] => {
                let field = TubeField::SWEEPABLE
                    .into_iter()
                    .find(|f| f.key() == *field)
                    .ok_or_else(unknown)?;
                Ok(ParamPath::Tube {
                    tube: zero(*tube),
                    field,
                })
            }
            [("configuration", None), (key, tube)] => Ok(ParamPath::Configuration {
                key: JointKey::parse(key).ok_or_else(unknown)?,
                tube: zero(*tube),
            }),
            [("deployment", None), ("waypoints", Some(w)), ("t", None)] => {
                Ok(ParamPath::WaypointTime { waypoint: w - 1 })
            }
            [("deployment", None), ("waypoints", None), ("t", None)] => Err(err(
                "a waypoint's time needs the waypoint's index, e.g. deployment.waypoints[2].t"
                    .into(),
            )),
            [("deployment", None), ("waypoints", waypoint), (key, tube)] => {
                Ok(ParamPath::Waypoint {
                    waypoint: zero(*waypoint),
                    key: JointKey::parse(key).ok_or_else(unknown)?,
                    tube: zero(*tube),
                })
            }
            [("loads", None), (key, component)] => {
                let key = LoadKey::parse(key).ok_or_else(unknown)?;
                match component {
                    Some(c) if *c > 3 => Err(err(format!(
                        "a load vector has components 1 to 3 (x, y, z), not {c}"
                    ))),
                    _ => Ok(ParamPath::Load {
                        key,
                        component: zero(*component),
                    }),
                }
            }
            _ => Err(unknown()),
        }
    }
}

fn index(i: Option<usize>) -> String {
    i.map(|i| format!("[{}]", i + 1)).unwrap_or_default()
}

impl fmt::Display for ParamPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamPath::Tube { tube, field } => write!(f, "tubes{}.{}", index(tube), field.key()),
            ParamPath::Configuration { key, tube } => {
                write!(f, "configuration.{}{}", key.key(), index(tube))
            }
            ParamPath::Waypoint {
                waypoint,
                key,
                tube,
            } => write!(
                f,
                "deployment.waypoints{}.{}{}",
                index(waypoint),
                key.key(),
                index(tube)
            ),
            ParamPath::WaypointTime { waypoint } => {
                write!(f, "deployment.waypoints[{}].t", waypoint + 1)
            }
            ParamPath::Load { key, component } => {
                write!(f, "loads.{}{}", key.key(), index(component))
            }
        }
    }
}

impl ParamPath {
    /// The unit of the parameter (`m`, `rad`, `1/m`, `N·m²`; empty for a waypoint time).
    pub fn unit(&self) -> &'static str {
        match self {
            ParamPath::Tube { field, .. } => field.unit(),
            ParamPath::Configuration { key, .. } | ParamPath::Waypoint { key, .. } => key.unit(),
            ParamPath::WaypointTime { .. } => "",
            ParamPath::Load { key, .. } => key.unit(),
        }
    }

    /// The current value(s) of the parameter in `file` (one per tube or waypoint it covers);
    /// an error if the path does not fit the file (no such tube, waypoint, table or rotation
    /// input).
    pub fn values_in(&self, file: &Scenario) -> Result<Vec<f64>, SweepError> {
        if let ParamPath::Tube { tube, field } = *self {
            let range = tube_range(file.robot.len(), self, tube)?;
            return Ok(file.robot.tubes()[range]
                .iter()
                .filter_map(|t| field.get(t))
                .collect());
        }
        if let ParamPath::Load { key, component } = *self {
            let mut loads = file.model.loads().cloned().unwrap_or_default();
            let v = *key.vector(&mut loads);
            return Ok(match component {
                Some(c) => vec![v[c]],
                None => v.iter().copied().collect(),
            });
        }
        let mut out = Vec::new();
        self.visit_joints(&mut file.clone(), &mut |x| out.push(*x))?;
        Ok(out)
    }

    /// Calls `f` on every joint value or waypoint time the path covers in `file` (not for tube
    /// paths, which [`apply`] handles).
    fn visit_joints(
        &self,
        file: &mut Scenario,
        f: &mut dyn FnMut(&mut f64),
    ) -> Result<(), SweepError> {
        let err = |problem: String| SweepError::Path {
            path: self.to_string(),
            problem,
        };
        let n = file.robot.len();
        let joints = |c: &mut Configuration,
                      key: JointKey,
                      tube: Option<usize>,
                      table: &str,
                      f: &mut dyn FnMut(&mut f64)|
         -> Result<(), SweepError> {
            let range = tube_range(n, self, tube)?;
            let values: &mut Vec<f64> = match (key, &mut c.rotation) {
                (JointKey::Extension, _) => &mut c.extension,
                (JointKey::Rotation, Rotation::Base(v))
                | (JointKey::ActuatorRotation, Rotation::Actuator(v)) => v,
                (_, r) => return Err(err(format!("{table} `{}`, not `{}`", r.key(), key.key()))),
            };
            for j in range {
                if let Some(x) = values.get_mut(j) {
                    f(x);
                }
            }
            Ok(())
        };
        let no_waypoint = |w: usize, count: usize| {
            err(format!(
                "there is no waypoint {}: the deployment has {count}",
                w + 1
            ))
        };
        match *self {
            ParamPath::Tube { .. } | ParamPath::Load { .. } => Ok(()),
            ParamPath::Configuration { key, tube } => {
                let c = file
                    .configuration
                    .as_mut()
                    .ok_or_else(|| err("the file has no [configuration] table".into()))?;
                joints(c, key, tube, "the file's [configuration] gives", f)
            }
            ParamPath::Waypoint {
                waypoint,
                key,
                tube,
            } => {
                let d = file
                    .deployment
                    .as_mut()
                    .ok_or_else(|| err("the file has no [deployment] table".into()))?;
                let count = d.waypoints.len();
                let range = match waypoint {
                    None => 0..count,
                    Some(w) if w < count => w..w + 1,
                    Some(w) => return Err(no_waypoint(w, count)),
                };
                for w in &mut d.waypoints[range] {
                    joints(
                        &mut w.configuration,
                        key,
                        tube,
                        "the deployment's waypoints give",
                        f,
                    )?;
                }
                Ok(())
            }
            ParamPath::WaypointTime { waypoint } => {
                let d = file
                    .deployment
                    .as_mut()
                    .ok_or_else(|| err("the file has no [deployment] table".into()))?;
                let count = d.waypoints.len();
                let w = d
                    .waypoints
                    .get_mut(waypoint)
                    .ok_or_else(|| no_waypoint(waypoint, count))?;
                f(&mut w.t);
                Ok(())
            }
        }
    }
}

/// The tubes (0-based) an index covers: all for `None`; an error naming `path` if out of range.
fn tube_range(
    n: usize,
    path: &ParamPath,
    tube: Option<usize>,
) -> Result<std::ops::Range<usize>, SweepError> {
    match tube {
        None => Ok(0..n),
        Some(i) if i < n => Ok(i..i + 1),
        Some(i) => Err(SweepError::Path {
            path: path.to_string(),
            problem: format!(
                "there is no tube {}: the file has {n} tube{}",
                i + 1,
                if n == 1 { "" } else { "s" }
            ),
        }),
    }
}

/// `file` with the parameter `path` set to `value` (every number the path covers), validated as
/// a loaded file is: the tubes (`Robot::new`), the configuration and the deployment. Errors name
/// the path, the value and the problem (with the key the problem is in).
///
/// Setting the `length` of a tube precurved over its whole length (`curved_length` equal to
/// `length`, the file format's default) keeps it so: its `curved_length` follows.
pub fn apply(file: &Scenario, path: &ParamPath, value: f64) -> Result<Scenario, SweepError> {
    let invalid = |problem: String| SweepError::Invalid {
        path: path.to_string(),
        value,
        problem,
    };
    if !value.is_finite() {
        return Err(invalid("the value must be a finite number".into()));
    }
    let mut out = file.clone();
    if let ParamPath::Tube { tube, field } = *path {
        let range = tube_range(file.robot.len(), path, tube)?;
        let mut tubes = file.robot.tubes().to_vec();
        for (i, t) in tubes[range.clone()].iter_mut().enumerate() {
            if !field.set(t, value) {
                return Err(invalid(format!(
                    "tubes[{}] gives its precurvature in another form than `curved_length`, \
                     `curvature` and `torsion`",
                    range.start + i + 1
                )));
            }
        }
        out.robot = Robot::new(tubes).map_err(|e| invalid(e.to_string()))?;
    } else if let ParamPath::Load { key, component } = *path {
        let mut loads = out.model.loads().cloned().unwrap_or_default();
        let v = key.vector(&mut loads);
        match component {
            Some(c) => v[c] = value,
            None => v.fill(value),
        }
        out.model = out.model.with_loads_replaced(loads);
    } else {
        path.visit_joints(&mut out, &mut |x| *x = value)?;
    }
    if let Some(c) = &out.configuration {
        c.validate(&out.robot, "configuration.")
            .map_err(|e| invalid(e.to_string()))?;
    }
    if let Some(d) = &out.deployment {
        d.validate(&out.robot, "deployment.")
            .map_err(|e| invalid(e.to_string()))?;
    }
    out.model
        .validate(&out.robot)
        .map_err(|e| invalid(e.to_string()))?;
    if let Some(loads) = out.model.loads() {
        if let (Some(c), None) = (&out.configuration, &out.deployment) {
            loads
                .check_length(c.robot_length().max(0.0))
                .map_err(|e| invalid(e.to_string()))?;
        }
    }
    Ok(out)
}

/// `count` evenly spaced values from `from` to `to`, ends included exactly (`[from]` for a count
/// of 1, empty for 0).
pub fn linspace(from: f64, to: f64, count: usize) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..count)
            .map(|i| {
                if i + 1 == count {
                    to
                } else {
                    from + (to - from) * i as f64 / (count - 1) as f64
                }
            })
            .collect(),
    }
}

/// What is computed for each variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Measure {
    /// E of eq. 14 over the file's `[deployment]`.
    FtlError,
    /// The tip position of the file's `[configuration]`.
    TipPosition,
}

impl Measure {
    /// The measure for `path` in `file`: E for a deployment path, the tip for a configuration
    /// path; for a tube path, E if the file has a `[deployment]`, else the tip. An error if the
    /// file lacks the table the measure needs.
    pub fn for_path(file: &Scenario, path: &ParamPath) -> Result<Measure, SweepError> {
        let err = |problem: &str| SweepError::Path {
            path: path.to_string(),
            problem: problem.to_owned(),
        };
        match path {
            ParamPath::Waypoint { .. } | ParamPath::WaypointTime { .. } => {
                if file.deployment.is_some() {
                    Ok(Measure::FtlError)
                } else {
                    Err(err("the file has no [deployment] table"))
                }
            }
            ParamPath::Configuration { .. } => {
                if file.configuration.is_some() {
                    Ok(Measure::TipPosition)
                } else {
                    Err(err("the file has no [configuration] table"))
                }
            }
            ParamPath::Tube { .. } | ParamPath::Load { .. } => match (
                &file.deployment,
                &file.configuration,
            ) {
                (Some(_), _) => Ok(Measure::FtlError),
                (None, Some(_)) => Ok(Measure::TipPosition),
                (None, None) => Err(err(
                    "the file has neither a [configuration] nor a [deployment] table, so there \
                     is nothing to evaluate",
                )),
            },
        }
    }
}

/// The result of evaluating one variant.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// E of the deployment, with where it is reached and the profile d(t_k).
    Ftl(FtlMetric),
    /// The tip position p(L) (m).
    Tip(Vector3<f64>),
}

impl Outcome {
    /// E (m), for [`Outcome::Ftl`].
    pub fn ftl_error(&self) -> Option<f64> {
        match self {
            Outcome::Ftl(e) => Some(e.value),
            Outcome::Tip(_) => None,
        }
    }

    /// The tip position, for [`Outcome::Tip`].
    pub fn tip(&self) -> Option<Vector3<f64>> {
        match self {
            Outcome::Tip(p) => Some(*p),
            Outcome::Ftl(_) => None,
        }
    }
}

/// One evaluated variant.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The parameter's value.
    pub value: f64,
    /// What was computed.
    pub outcome: Outcome,
    /// Snaps (jumps to another equilibrium branch) found along the deployment; 0 for a tip.
    pub snaps: usize,
    /// Whether the shape (every step's shape, for a deployment) is stable by the Jacobi test
    /// (docs/stability.md); `None` for a model without the test (the loaded model).
    pub stable: Option<bool>,
}

/// Evaluates `file` for `measure` under its model: solves every step of the deployment (each
/// warm-started from the previous one, [`run_deployment`]) and computes E ([`ftl_error`]),
/// or solves the configuration and takes its tip. Returns the point for `value`.
pub fn evaluate(
    file: &Scenario,
    measure: Measure,
    value: f64,
    options: &SolverOptions,
) -> Result<SweepPoint, EvaluateError> {
    let (outcome, snaps, stable) = match measure {
        Measure::FtlError => {
            let d = file
                .deployment
                .as_ref()
                .ok_or(EvaluateError::MissingTable("deployment"))?;
            let run = run_deployment(&file.robot, d, &file.model, options)?;
            let error = ftl_error(&run.solutions, &run.times, d.samples);
            let stable = run.stability.map(|st| st.unstable_steps.is_empty());
            (Outcome::Ftl(error), run.snaps.len(), stable)
        }
        Measure::TipPosition => {
            let c = file
                .configuration
                .as_ref()
                .ok_or(EvaluateError::MissingTable("configuration"))?;
            let sol = file.model.solve(&file.robot, c, options)?;
            let stable = sol.stability().map(|st| st.stable);
            (Outcome::Tip(sol.tip_position()), 0, stable)
        }
    };
    Ok(SweepPoint {
        value,
        outcome,
        snaps,
        stable,
    })
}

/// A sweep: a base file, a parameter and its values. Every variant is built and validated by
/// [`Sweep::new`], so a sweep that exists can be run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The file varied.
    pub base: Scenario,
    /// The parameter varied.
    pub path: ParamPath,
    /// The values, in order.
    pub values: Vec<f64>,
    /// What is computed for each value.
    pub measure: Measure,
    variants: Vec<Scenario>,
}

impl Sweep {
    /// Builds and validates every variant of `base` with `path` set to each of `values`.
    pub fn new(base: Scenario, path: ParamPath, values: Vec<f64>) -> Result<Self, SweepError> {
        let measure = Measure::for_path(&base, &path)?;
        path.values_in(&base)?;
        let variants = values
            .iter()
            .map(|&v| apply(&base, &path, v))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Sweep {
            base,
            path,
            values,
            measure,
            variants,
        })
    }

    /// The variants, one per value.
    pub fn variants(&self) -> &[Scenario] {
        &self.variants
    }
}

/// Progress of a run: variants done and in all.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Runs one sweep in parallel; see [`run_sweeps`].
pub fn run_sweep(
    sweep: &Sweep,
    options: &SolverOptions,
    progress: Progress<'_>,
) -> Result<Vec<SweepPoint>, SweepError> {
    let mut all = run_sweeps(std::slice::from_ref(sweep), options, progress)?;
    Ok(all.pop().expect("one sweep"))
}

/// Runs several sweeps at once: every variant of every sweep is an independent job, and the
/// jobs run in parallel (rayon; E's metric is parallel too, and rayon shares the cores between
/// the two levels). Identical variants (the same file and measure, e.g. a point two sweeps
/// share) are evaluated once. `progress(done, total)` is called after each job, from any
/// thread. Returns the points of each sweep in the order of its values; the first error (in
/// sweep and value order) if any variant fails.
pub fn run_sweeps(
    sweeps: &[Sweep],
    options: &SolverOptions,
    progress: Progress<'_>,
) -> Result<Vec<Vec<SweepPoint>>, SweepError> {
    // Distinct jobs, and for every (sweep, value) the job it needs.
    let mut jobs: Vec<(&Scenario, Measure, f64)> = Vec::new();
    let mut job_of: Vec<Vec<usize>> = Vec::with_capacity(sweeps.len());
    for s in sweeps {
        let mut ids = Vec::with_capacity(s.variants.len());
        for (v, &value) in s.variants.iter().zip(&s.values) {
            let id = match jobs.iter().position(|(f, m, _)| *m == s.measure && *f == v) {
                Some(id) => id,
                None => {
                    jobs.push((v, s.measure, value));
                    jobs.len() - 1
                }
            };
            ids.push(id);
        }
        job_of.push(ids);
    }
    let total = jobs.len();
    let done = AtomicUsize::new(0);
    progress(0, total);
    let results: Vec<Result<SweepPoint, EvaluateError>> =
        parallel::map_each(&jobs, |&(file, measure, value)| {
            let r = evaluate(file, measure, value, options);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        });
    sweeps
        .iter()
        .zip(&job_of)
        .map(|(s, ids)| {
            s.values
                .iter()
                .zip(ids)
                .map(|(&value, &id)| match &results[id] {
                    Ok(point) => Ok(SweepPoint {
                        value,
                        ..point.clone()
                    }),
                    Err(source) => Err(SweepError::Evaluate {
                        path: s.path.to_string(),
                        value,
                        source: Box::new(source.clone()),
                    }),
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip() {
        for p in [
            "tubes[1].curvature",
            "tubes.bending_stiffness",
            "configuration.rotation[2]",
            "configuration.extension",
            "deployment.waypoints[2].rotation[2]",
            "deployment.waypoints.rotation[2]",
            "deployment.waypoints[2].extension",
            "deployment.waypoints[3].t",
        ] {
            let path: ParamPath = p.parse().unwrap();
            assert_eq!(path.to_string(), p);
        }
    }

    #[test]
    fn bad_paths_are_named() {
        for p in [
            "tubes[1].colour",
            "configuration",
            "foo.bar",
            "tubes[0].curvature",
            "tubes[x].curvature",
            "deployment.waypoints.t",
            "deployment.steps",
        ] {
            let e = p.parse::<ParamPath>().unwrap_err().to_string();
            assert!(e.starts_with(p), "{e}");
        }
        let e = "foo".parse::<ParamPath>().unwrap_err().to_string();
        assert!(e.contains("tubes[I].FIELD"), "{e}");
    }

    fn file(deployment: bool) -> Scenario {
        let mut text = String::from(
            "[[tubes]]\nlength = 0.3\ncurvature = 12\nbending_stiffness = 1\n\
             torsional_stiffness = 0.77\n\n[[tubes]]\nlength = 0.3\ncurvature = 12\n\
             bending_stiffness = 1\ntorsional_stiffness = 0.77\n\n[configuration]\n\
             extension = [0.1, 0.1]\nrotation = [0.0, 2.0]\n",
        );
        if deployment {
            text.push_str(
                "\n[deployment]\nsteps = 10\nsamples = 20\n[[deployment.waypoints]]\nt = 0\n\
                 extension = [0, 0]\nrotation = [0, 2.0]\n[[deployment.waypoints]]\nt = 1\n\
                 extension = [0.1, 0.1]\nrotation = [0, 2.0]\n",
            );
        }
        crate::io::parse_str(&text, crate::io::Format::Toml, "f.toml").unwrap()
    }

    #[test]
    fn apply_sets_and_validates() {
        let f = file(true);
        let p: ParamPath = "deployment.waypoints.rotation[2]".parse().unwrap();
        let g = apply(&f, &p, 1.0).unwrap();
        assert_eq!(p.values_in(&g).unwrap(), vec![1.0, 1.0]);
        assert_eq!(g.configuration, f.configuration);

        let p: ParamPath = "tubes.curvature".parse().unwrap();
        let g = apply(&f, &p, 5.0).unwrap();
        assert!(g
            .robot
            .tubes()
            .iter()
            .all(|t| t.precurvature.constant_form().unwrap().curvature == 5.0));

        // A whole-length precurved tube stays so when its length changes.
        let p: ParamPath = "tubes[1].length".parse().unwrap();
        let g = apply(&f, &p, 0.2).unwrap();
        assert_eq!(
            g.robot.tubes()[0]
                .precurvature
                .constant_form()
                .unwrap()
                .curved_length,
            0.2
        );

        // Too short for its extension: the problem and its key are named.
        let p: ParamPath = "tubes[2].length".parse().unwrap();
        let e = apply(&f, &p, 0.05).unwrap_err().to_string();
        assert!(e.starts_with("tubes[2].length = 0.05: "), "{e}");
        assert!(e.contains("configuration.extension[2]"), "{e}");
        let e = apply(&f, &p, -1.0).unwrap_err().to_string();
        assert!(e.contains("must be positive"), "{e}");

        let p: ParamPath = "deployment.waypoints[2].t".parse().unwrap();
        let e = apply(&f, &p, 0.5).unwrap_err().to_string();
        assert!(e.contains("t = 1"), "{e}");

        // Paths that do not fit the file.
        for (path, problem) in [
            ("tubes[3].curvature", "there is no tube 3"),
            ("configuration.actuator_rotation[1]", "gives `rotation`"),
            (
                "deployment.waypoints[5].extension",
                "there is no waypoint 5",
            ),
        ] {
            let p: ParamPath = path.parse().unwrap();
            let e = apply(&f, &p, 0.1).unwrap_err().to_string();
            assert!(e.starts_with(path) && e.contains(problem), "{e}");
        }
        let p: ParamPath = "deployment.waypoints[1].extension".parse().unwrap();
        assert!(Sweep::new(file(false), p, vec![0.0]).is_err());
    }

    #[test]
    fn measures_follow_the_path() {
        let f = file(true);
        let m = |p: &str| Measure::for_path(&f, &p.parse().unwrap()).unwrap();
        assert_eq!(m("tubes.curvature"), Measure::FtlError);
        assert_eq!(m("configuration.rotation[2]"), Measure::TipPosition);
        assert_eq!(m("deployment.waypoints.rotation[2]"), Measure::FtlError);
        let g = file(false);
        let p: ParamPath = "tubes.curvature".parse().unwrap();
        assert_eq!(Measure::for_path(&g, &p).unwrap(), Measure::TipPosition);
    }

    #[test]
    fn sweeps_run_in_order_and_share_points() {
        let f = file(true);
        let a = Sweep::new(
            f.clone(),
            "configuration.rotation[2]".parse().unwrap(),
            linspace(0.0, 3.0, 4),
        )
        .unwrap();
        let b = Sweep::new(
            f,
            "deployment.waypoints.rotation[2]".parse().unwrap(),
            vec![0.0, 2.0, 2.0],
        )
        .unwrap();
        let calls = AtomicUsize::new(0);
        let out = run_sweeps(&[a, b], &SolverOptions::default(), &|_, total| {
            calls.fetch_add(1, Ordering::Relaxed);
            assert_eq!(total, 4 + 2);
        })
        .unwrap();
        assert_eq!(calls.load(Ordering::Relaxed), 7);
        let tips: Vec<Vector3<f64>> = out[0].iter().map(|p| p.outcome.tip().unwrap()).collect();
        assert_eq!(
            out[0].iter().map(|p| p.value).collect::<Vec<_>>(),
            linspace(0.0, 3.0, 4)
        );
        assert!((tips[0] - tips[3]).norm() > 1e-3);
        let e: Vec<f64> = out[1]
            .iter()
            .map(|p| p.outcome.ftl_error().unwrap())
            .collect();
        assert!(e[0] < 1e-9 && e[1] > 1e-5, "{e:?}");
        assert_eq!(out[1][1], out[1][2]);
    }
}
