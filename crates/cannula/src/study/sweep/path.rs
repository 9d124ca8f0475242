//! Parameter paths: what a sweep varies, spelt as the file's keys are (module documentation
//! of [`sweep`](super)), their text form and the values they cover in a file.

use std::fmt;
use std::str::FromStr;

use nalgebra::Vector3;

use super::error::{missing_table, SweepError};
use super::shape::ShapeField;
use crate::model::{Configuration, Deployment, Friction, Loads, Rotation, TubeField};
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

/// A number of the `[friction]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FrictionKey {
    /// `torque_per_length` τ (N·m/m).
    TorquePerLength,
    /// `moment_jump_coefficient` μ_c (dimensionless).
    MomentJumpCoefficient,
}

impl FrictionKey {
    /// Every key, in the file format's order.
    pub const ALL: [FrictionKey; 2] = [
        FrictionKey::TorquePerLength,
        FrictionKey::MomentJumpCoefficient,
    ];

    /// The key in files.
    pub fn key(self) -> &'static str {
        match self {
            FrictionKey::TorquePerLength => "torque_per_length",
            FrictionKey::MomentJumpCoefficient => "moment_jump_coefficient",
        }
    }

    /// The unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            FrictionKey::TorquePerLength => "N·m/m",
            FrictionKey::MomentJumpCoefficient => "",
        }
    }

    /// The number in `friction`.
    pub fn value(self, friction: &mut Friction) -> &mut f64 {
        match self {
            FrictionKey::TorquePerLength => &mut friction.torque_per_length,
            FrictionKey::MomentJumpCoefficient => &mut friction.moment_jump_coefficient,
        }
    }

    fn parse(s: &str) -> Option<FrictionKey> {
        FrictionKey::ALL.into_iter().find(|k| k.key() == s)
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
    /// `tubes[I].segments[K].FIELD` or `tubes[I].profile.FIELD[K]`, with either index
    /// optional: a number of a tube's precurvature segments or profile.
    Shape {
        /// 0-based tube index; `None` for every tube.
        tube: Option<usize>,
        /// 0-based segment or sample index; `None` for every one.
        entry: Option<usize>,
        /// The number set.
        field: ShapeField,
    },
    /// `tubes[I].key_angle` or `tubes.key_angle` (rad): the key angle of a keyed tube; the
    /// rotations of the tubes it keys follow it.
    KeyAngle {
        /// 0-based tube index; `None` for every keyed tube.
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
    /// `friction.KEY`.
    Friction {
        /// The number of `[friction]`.
        key: FrictionKey,
    },
}

/// The accepted forms of a path, for messages.
pub const VALID_FORMS: &str = "tubes[I].FIELD (FIELD: length, curved_length, curvature, \
torsion, bending_stiffness, torsional_stiffness, key_angle), tubes[I].segments[K].length, \
tubes[I].segments[K].precurvature[J], tubes[I].profile.arc_length[K], \
tubes[I].profile.precurvature[K][J] (J = 1, 2, 3 for x, y, z), configuration.KEY[J] and \
deployment.waypoints[W].KEY[J] (KEY: extension, rotation, actuator_rotation), \
deployment.waypoints[W].t, loads.KEY[J] (KEY: tip_force, tip_moment, distributed_force, \
gravity; J = 1, 2, 3 for x, y, z), friction.KEY (KEY: torque_per_length, \
moment_jump_coefficient); indices count from 1, and leaving one out sets every tube or \
waypoint (e.g. tubes.curvature, deployment.waypoints.rotation[2])";

/// One `name`, `name[index]` or `name[index][index]` segment of a path (indices as
/// written, 1-based).
type Segment<'a> = (&'a str, Option<usize>, Option<usize>);

/// Parses one segment of a path ([`Segment`]).
fn segment(s: &str) -> Result<Segment<'_>, String> {
    let Some(open) = s.find('[') else {
        return Ok((s, None, None));
    };
    let name = &s[..open];
    let rest = s[open + 1..]
        .strip_suffix(']')
        .ok_or_else(|| format!("`{s}`: an index must be written [N] at the end of the key"))?;
    let mut indices = Vec::new();
    for inner in rest.split("][") {
        let i: usize = inner
            .trim()
            .parse()
            .map_err(|_| format!("`{s}`: the index `{inner}` is not a whole number"))?;
        if i == 0 {
            return Err(format!("`{s}`: indices count from 1"));
        }
        indices.push(i);
    }
    match indices[..] {
        [i] => Ok((name, Some(i), None)),
        [i, j] => Ok((name, Some(i), Some(j))),
        _ => Err(format!("`{s}`: a key takes at most two indices")),
    }
}

/// A component index (1-based, as written) checked to be 1 to 3, 0-based.
fn component(j: Option<usize>) -> Result<Option<usize>, String> {
    match j {
        Some(j) if j > 3 => Err(format!(
            "a precurvature has components 1 to 3 (x, y, z), not {j}"
        )),
        j => Ok(j.map(|j| j - 1)),
    }
}

/// The paths into a tube's segments, profile or key ([`ParamPath::Shape`],
/// [`ParamPath::KeyAngle`]), or `None` for any other path.
fn shape_path(segs: &[Segment]) -> Option<Result<ParamPath, String>> {
    let zero = |i: Option<usize>| i.map(|i| i - 1);
    let shape = |tube: &Option<usize>, entry: Option<usize>, field| ParamPath::Shape {
        tube: zero(*tube),
        entry: zero(entry),
        field,
    };
    Some(match segs {
        [("tubes", tube, None), ("key_angle", None, None)] => {
            Ok(ParamPath::KeyAngle { tube: zero(*tube) })
        }
        [("tubes", t, None), ("segments", k, None), ("length", None, None)] => {
            Ok(shape(t, *k, ShapeField::SegmentLength))
        }
        [("tubes", t, None), ("segments", k, None), ("precurvature", j, None)] => {
            component(*j).map(|c| shape(t, *k, ShapeField::SegmentPrecurvature { component: c }))
        }
        [("tubes", t, None), ("profile", None, None), ("arc_length", k, None)] => {
            Ok(shape(t, *k, ShapeField::ProfileArcLength))
        }
        [("tubes", t, None), ("profile", None, None), ("precurvature", k, j)] => {
            component(*j).map(|c| shape(t, *k, ShapeField::ProfilePrecurvature { component: c }))
        }
        _ => return None,
    })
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
        let raw = parts
            .iter()
            .map(|p| segment(p))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        if let Some(path) = shape_path(&raw) {
            return path.map_err(err);
        }
        if raw.iter().any(|s| s.2.is_some()) {
            return Err(unknown());
        }
        let segs: Vec<(&str, Option<usize>)> = raw.iter().map(|s| (s.0, s.1)).collect();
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
            [("friction", None), (key, None)] => Ok(ParamPath::Friction {
                key: FrictionKey::parse(key).ok_or_else(unknown)?,
            }),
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
            ParamPath::Shape { tube, entry, field } => {
                write!(f, "tubes{}.{}", index(tube), field.text(&index(entry)))
            }
            ParamPath::KeyAngle { tube } => write!(f, "tubes{}.key_angle", index(tube)),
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
            ParamPath::Friction { key } => write!(f, "friction.{}", key.key()),
        }
    }
}

impl ParamPath {
    /// The unit of the parameter (`m`, `rad`, `1/m`, `N·m²`; empty for a waypoint time).
    pub fn unit(&self) -> &'static str {
        match self {
            ParamPath::Tube { field, .. } => field.unit(),
            ParamPath::Shape { field, .. } => field.unit(),
            ParamPath::KeyAngle { .. } => "rad",
            ParamPath::Configuration { key, .. } | ParamPath::Waypoint { key, .. } => key.unit(),
            ParamPath::WaypointTime { .. } => "",
            ParamPath::Load { key, .. } => key.unit(),
            ParamPath::Friction { key } => key.unit(),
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
        if let ParamPath::Shape { .. } | ParamPath::KeyAngle { .. } = *self {
            let mut out = Vec::new();
            let tubes = file.robot.tubes();
            self.visit_tubes(tubes, &mut |i, k| {
                out.extend(self.tube_values(&tubes[i], k));
                Ok(())
            })?;
            return Ok(out);
        }
        if let ParamPath::Load { key, component } = *self {
            let mut loads = file.model.loads().cloned().unwrap_or_default();
            let v = *key.vector(&mut loads);
            return Ok(match component {
                Some(c) => vec![v[c]],
                None => v.iter().copied().collect(),
            });
        }
        if let ParamPath::Friction { key } = *self {
            let mut friction = file.model.friction().copied().unwrap_or_default();
            return Ok(vec![*key.value(&mut friction)]);
        }
        let mut out = Vec::new();
        self.visit_joints(&mut file.clone(), &mut |x| out.push(*x))?;
        Ok(out)
    }

    /// Calls `f` on every joint value or waypoint time the path covers in `file` (not for tube
    /// paths, which [`apply`](super::apply) handles).
    pub(super) fn visit_joints(
        &self,
        file: &mut Scenario,
        f: &mut dyn FnMut(&mut f64),
    ) -> Result<(), SweepError> {
        let n = file.robot.len();
        match *self {
            ParamPath::Tube { .. }
            | ParamPath::Shape { .. }
            | ParamPath::KeyAngle { .. }
            | ParamPath::Load { .. }
            | ParamPath::Friction { .. } => Ok(()),
            ParamPath::Configuration { key, tube } => {
                let c = file
                    .configuration
                    .as_mut()
                    .ok_or_else(|| self.error(missing_table("configuration")))?;
                self.visit(c, n, key, tube, "the file's [configuration] gives", f)
            }
            ParamPath::Waypoint {
                waypoint,
                key,
                tube,
            } => {
                let d = self.deployment_of(file)?;
                let count = d.waypoints.len();
                let range = match waypoint {
                    None => 0..count,
                    Some(w) if w < count => w..w + 1,
                    Some(w) => return Err(self.no_waypoint(w, count)),
                };
                for w in &mut d.waypoints[range] {
                    let c = &mut w.configuration;
                    self.visit(c, n, key, tube, "the deployment's waypoints give", f)?;
                }
                Ok(())
            }
            ParamPath::WaypointTime { waypoint } => {
                let d = self.deployment_of(file)?;
                let count = d.waypoints.len();
                let w = d
                    .waypoints
                    .get_mut(waypoint)
                    .ok_or_else(|| self.no_waypoint(waypoint, count))?;
                f(&mut w.t);
                Ok(())
            }
        }
    }

    /// Calls `f` on the values of joint array `key` of tubes `tube` (of `n`) in `c`; an error
    /// if `c` gives another rotation input (`table` says who gives it in the message).
    fn visit(
        &self,
        c: &mut Configuration,
        n: usize,
        key: JointKey,
        tube: Option<usize>,
        table: &str,
        f: &mut dyn FnMut(&mut f64),
    ) -> Result<(), SweepError> {
        let range = tube_range(n, self, tube)?;
        let values: &mut Vec<f64> = match (key, &mut c.rotation) {
            (JointKey::Extension, _) => &mut c.extension,
            (JointKey::Rotation, Rotation::Base(v))
            | (JointKey::ActuatorRotation, Rotation::Actuator(v)) => v,
            (_, r) => {
                let problem = format!("{table} `{}`, not `{}`", r.key(), key.key());
                return Err(self.error(problem));
            }
        };
        for j in range {
            if let Some(x) = values.get_mut(j) {
                f(x);
            }
        }
        Ok(())
    }

    /// Calls `f(tube index, entry)` for every tube (0-based) and segment or sample a
    /// [`ParamPath::Shape`] or [`ParamPath::KeyAngle`] path covers in `tubes` (entry 0 for a
    /// key); an error naming the path if it covers none, or names a tube or entry that is
    /// not there or a tube without that form or key.
    pub(super) fn visit_tubes(
        &self,
        tubes: &[crate::Tube],
        f: &mut dyn FnMut(usize, usize) -> Result<(), SweepError>,
    ) -> Result<(), SweepError> {
        let (tube, entry, field) = match *self {
            ParamPath::Shape { tube, entry, field } => (tube, entry, Some(field)),
            ParamPath::KeyAngle { tube } => (tube, None, None),
            _ => return Ok(()),
        };
        let mut covered = 0;
        for i in tube_range(tubes.len(), self, tube)? {
            let entries = match field {
                Some(field) => field.entries(&tubes[i]),
                None if tubes[i].key.is_some() => Ok(1),
                None => Err("is not keyed (`keyed = true`)".to_owned()),
            };
            let entries = match (entries, tube) {
                (Ok(n), _) => n,
                (Err(_), None) => continue,
                (Err(problem), Some(_)) => {
                    return Err(self.error(format!("tubes[{}] {problem}", i + 1)))
                }
            };
            let range = match entry {
                None => 0..entries,
                Some(k) if k < entries => k..k + 1,
                Some(k) => return Err(self.no_entry(i, k, entries, field)),
            };
            for k in range {
                f(i, k)?;
                covered += 1;
            }
        }
        if covered == 0 {
            let what = field.map_or("are keyed".to_owned(), |f| format!("have `{}`", f.form()));
            return Err(self.error(format!("no tube the path covers {what}")));
        }
        Ok(())
    }

    /// The value(s) of tube `i`'s entry `k` for a [`ParamPath::Shape`] or
    /// [`ParamPath::KeyAngle`] path.
    fn tube_values(&self, tube: &crate::Tube, k: usize) -> Vec<f64> {
        match *self {
            ParamPath::Shape { field, .. } => field.get(tube, k),
            ParamPath::KeyAngle { .. } => tube.key.into_iter().collect(),
            _ => Vec::new(),
        }
    }

    /// The error for entry `k` (0-based) of tube `i`, which has `count`.
    fn no_entry(&self, i: usize, k: usize, count: usize, field: Option<ShapeField>) -> SweepError {
        let what = match field.map(ShapeField::form) {
            Some("segments") => "segment",
            _ => "sample",
        };
        self.error(format!(
            "there is no {what} {}: tubes[{}] has {count}",
            k + 1,
            i + 1
        ))
    }

    /// The file's `[deployment]`, or an error naming the path.
    fn deployment_of<'f>(&self, file: &'f mut Scenario) -> Result<&'f mut Deployment, SweepError> {
        file.deployment
            .as_mut()
            .ok_or_else(|| self.error(missing_table("deployment")))
    }

    /// The error for waypoint `w` (0-based) of a deployment of `count`.
    fn no_waypoint(&self, w: usize, count: usize) -> SweepError {
        self.error(format!(
            "there is no waypoint {}: the deployment has {count}",
            w + 1
        ))
    }

    /// An error about this path.
    fn error(&self, problem: String) -> SweepError {
        SweepError::Path {
            path: self.to_string(),
            problem,
        }
    }
}

/// The tubes (0-based) an index covers: all for `None`; an error naming `path` if out of range.
pub(super) fn tube_range(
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
