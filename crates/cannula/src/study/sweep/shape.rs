//! Sweep paths into a tube's precurvature segments and profile, and into its key
//! (docs/sweep.md): `tubes[I].segments[K].length`, `tubes[I].segments[K].precurvature[J]`,
//! `tubes[I].profile.arc_length[K]`, `tubes[I].profile.precurvature[K][J]` and
//! `tubes[I].key_angle`.
//!
//! Like the file's reader, a sweep writes the numbers of one form of precurvature; the tube
//! is then validated as a loaded one is (`Robot::new`).

use crate::model::{Configuration, Precurvature, Robot, Rotation, Tube};

/// A number of a tube's `[[tubes.segments]]` or `[tubes.profile]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShapeField {
    /// `segments[K].length` (m). The tube's `length` follows: it stays the sum of its
    /// segments' lengths.
    SegmentLength,
    /// `segments[K].precurvature[J]` (1/m): component J (x, y, z) of the segment's u*,
    /// `None` for all three.
    SegmentPrecurvature {
        /// 0-based component; `None` for every component.
        component: Option<usize>,
    },
    /// `profile.arc_length[K]` (m). Setting the last sample's moves the tube's distal end:
    /// its `length` follows.
    ProfileArcLength,
    /// `profile.precurvature[K][J]` (1/m): component J of sample K's u*, `None` for all
    /// three.
    ProfilePrecurvature {
        /// 0-based component; `None` for every component.
        component: Option<usize>,
    },
}

impl ShapeField {
    /// The table the field is in: `segments` or `profile`.
    pub fn form(self) -> &'static str {
        match self {
            ShapeField::SegmentLength | ShapeField::SegmentPrecurvature { .. } => "segments",
            ShapeField::ProfileArcLength | ShapeField::ProfilePrecurvature { .. } => "profile",
        }
    }

    /// The unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            ShapeField::SegmentLength | ShapeField::ProfileArcLength => "m",
            _ => "1/m",
        }
    }

    /// The path's text after `tubes[I].`, with `entry` the segment's or sample's index text
    /// (`[K]` or empty).
    pub fn text(self, entry: &str) -> String {
        let component = |c: Option<usize>| c.map(|c| format!("[{}]", c + 1)).unwrap_or_default();
        match self {
            ShapeField::SegmentLength => format!("segments{entry}.length"),
            ShapeField::SegmentPrecurvature { component: c } => {
                format!("segments{entry}.precurvature{}", component(c))
            }
            ShapeField::ProfileArcLength => format!("profile.arc_length{entry}"),
            ShapeField::ProfilePrecurvature { component: c } => {
                format!("profile.precurvature{entry}{}", component(c))
            }
        }
    }

    /// The number of entries (segments or samples) of `tube` in this field's form, or the
    /// problem when the tube gives its precurvature in another form.
    pub fn entries(self, tube: &Tube) -> Result<usize, String> {
        match (self.form(), &tube.precurvature) {
            ("segments", Precurvature::Segments(s)) => Ok(s.len()),
            ("profile", Precurvature::Profile(p)) => Ok(p.arc_length.len()),
            (form, other) => Err(format!(
                "gives its precurvature as `{}`, not `{form}`",
                other.key()
            )),
        }
    }

    /// The value(s) of entry `k` of `tube` (one, or three for every component).
    pub fn get(self, tube: &Tube, k: usize) -> Vec<f64> {
        let pick = |v: nalgebra::Vector3<f64>, c: Option<usize>| match c {
            Some(c) => vec![v[c]],
            None => v.iter().copied().collect(),
        };
        match (self, &tube.precurvature) {
            (ShapeField::SegmentLength, Precurvature::Segments(s)) => vec![s[k].length],
            (ShapeField::SegmentPrecurvature { component }, Precurvature::Segments(s)) => {
                pick(s[k].precurvature, component)
            }
            (ShapeField::ProfileArcLength, Precurvature::Profile(p)) => vec![p.arc_length[k]],
            (ShapeField::ProfilePrecurvature { component }, Precurvature::Profile(p)) => {
                pick(p.precurvature[k], component)
            }
            _ => Vec::new(),
        }
    }

    /// Sets entry `k` of `tube` to `value` (the form checked by [`entries`](Self::entries)),
    /// with the tube's length following a segment's length or the last sample's arc length.
    pub fn set(self, tube: &mut Tube, k: usize, value: f64) {
        let put = |v: &mut nalgebra::Vector3<f64>, c: Option<usize>| match c {
            Some(c) => v[c] = value,
            None => v.fill(value),
        };
        match (self, &mut tube.precurvature) {
            (ShapeField::SegmentLength, Precurvature::Segments(s)) => {
                s[k].length = value;
                tube.length = s.iter().map(|s| s.length).sum();
            }
            (ShapeField::SegmentPrecurvature { component }, Precurvature::Segments(s)) => {
                put(&mut s[k].precurvature, component)
            }
            (ShapeField::ProfileArcLength, Precurvature::Profile(p)) => {
                p.arc_length[k] = value;
                if k + 1 == p.arc_length.len() {
                    tube.length = value;
                }
            }
            (ShapeField::ProfilePrecurvature { component }, Precurvature::Profile(p)) => {
                put(&mut p.precurvature[k], component)
            }
            _ => {}
        }
    }
}

/// The rotations of `c` with every keyed tube's following its key, outermost first:
/// ψ_i = ψ_{i+1} + key_angle_i (docs/tubes.md, "Keyed tubes"), so that a swept key angle
/// turns the tubes keyed by it (and those keyed inside them). `actuator_rotation` is left
/// as it is (the configuration's validation refuses it with keyed tubes).
pub fn follow_keys(robot: &Robot, c: &mut Configuration) {
    let Rotation::Base(rotation) = &mut c.rotation else {
        return;
    };
    let tubes = robot.tubes();
    for i in (0..tubes.len().saturating_sub(1)).rev() {
        if let (Some(angle), Some(&outer)) = (tubes[i].key, rotation.get(i + 1)) {
            if let Some(r) = rotation.get_mut(i) {
                *r = outer + angle;
            }
        }
    }
}
