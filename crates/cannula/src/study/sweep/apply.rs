//! A variant of a file: one parameter set to a value, validated as a loaded file is.

use super::error::SweepError;
use super::path::{tube_range, ParamPath};
use super::shape::follow_keys;
use crate::model::Robot;
use crate::study::Scenario;

/// `file` with the parameter `path` set to `value` (every number the path covers), validated as
/// a loaded file is: the tubes (`Robot::new`), the configuration and the deployment. Errors name
/// the path, the value and the problem (with the key the problem is in).
///
/// Setting the `length` of a tube precurved over its whole length (`curved_length` equal to
/// `length`, the file format's default) keeps it so: its `curved_length` follows. Setting a
/// segment's length, or the last profile sample's arc length, sets the tube's length with
/// it. Setting a key angle turns the tubes keyed by it: the `rotation` of every keyed tube
/// in the configuration and the waypoints follows its key (outermost first).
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
    } else if let ParamPath::Shape { .. } | ParamPath::KeyAngle { .. } = *path {
        let mut tubes = file.robot.tubes().to_vec();
        path.visit_tubes(file.robot.tubes(), &mut |i, k| {
            match *path {
                ParamPath::Shape { field, .. } => field.set(&mut tubes[i], k, value),
                _ => tubes[i].key = Some(value),
            }
            Ok(())
        })?;
        out.robot = Robot::new(tubes).map_err(|e| invalid(e.to_string()))?;
        if let ParamPath::KeyAngle { .. } = *path {
            keys_followed(&mut out);
        }
    } else if let ParamPath::Load { key, component } = *path {
        let mut loads = out.model.loads().cloned().unwrap_or_default();
        let v = key.vector(&mut loads);
        match component {
            Some(c) => v[c] = value,
            None => v.fill(value),
        }
        out.model = out
            .model
            .with_loads_replaced(loads)
            .map_err(|e| invalid(e.to_string()))?;
    } else if let ParamPath::Friction { key } = *path {
        let mut friction = out.model.friction().copied().unwrap_or_default();
        *key.value(&mut friction) = value;
        out.model = out
            .model
            .with_friction_replaced(friction)
            .map_err(|e| invalid(e.to_string()))?;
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

/// The rotations of `file`'s configuration and waypoints with the keyed tubes' following
/// their keys ([`follow_keys`]).
fn keys_followed(file: &mut Scenario) {
    if let Some(c) = &mut file.configuration {
        follow_keys(&file.robot, c);
    }
    if let Some(d) = &mut file.deployment {
        for w in &mut d.waypoints {
            follow_keys(&file.robot, &mut w.configuration);
        }
    }
}
