//! Deployments: piecewise-linear paths through waypoints in joint space.

use crate::model::ModelError;
use crate::model::Robot;
use crate::model::{Configuration, Rotation};

/// One waypoint of a deployment: joint values at time `t`. Serialises with the keys of the
/// file format's `[[deployment.waypoints]]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Waypoint {
    /// Time in [0, 1].
    pub t: f64,
    /// The joint values at `t`.
    #[serde(flatten)]
    pub configuration: Configuration,
}

/// A deployment (docs/file-format.md): joint values move linearly between waypoints; shapes are
/// taken at t_k = k/steps, k = 1..steps, each sampled at `samples` evenly spaced arc lengths.
/// Serialises with the keys of the file format's `[deployment]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Deployment {
    /// Number of shapes taken along the deployment.
    pub steps: usize,
    /// Samples per shape, ends included.
    pub samples: usize,
    /// Waypoints, `t` strictly increasing from 0 to 1; all with the same rotation input.
    pub waypoints: Vec<Waypoint>,
}

impl Deployment {
    /// Checks the deployment against `robot`; keys in errors start with `prefix`
    /// (e.g. `deployment.`).
    pub fn validate(&self, robot: &Robot, prefix: &str) -> Result<(), ModelError> {
        let bad = |key: String, problem: String| Err(ModelError::Deployment { key, problem });
        if self.steps == 0 {
            return bad(format!("{prefix}steps"), "must be at least 1".into());
        }
        if self.samples < 2 {
            return bad(
                format!("{prefix}samples"),
                format!("must be at least 2, got {}", self.samples),
            );
        }
        self.check_sizes(prefix)?;
        if self.waypoints.len() < 2 {
            return bad(
                format!("{prefix}waypoints"),
                format!(
                    "needs at least two waypoints (t = 0 and t = 1), got {}",
                    self.waypoints.len()
                ),
            );
        }
        let first_kind = std::mem::discriminant(&self.waypoints[0].configuration.rotation);
        for (i, w) in self.waypoints.iter().enumerate() {
            let key = format!("{prefix}waypoints[{}]", i + 1);
            if !w.t.is_finite() || !(0.0..=1.0).contains(&w.t) {
                return bad(
                    format!("{key}.t"),
                    format!("must be a number in [0, 1], got {}", w.t),
                );
            }
            if i == 0 && w.t != 0.0 {
                return bad(
                    format!("{key}.t"),
                    format!("the first waypoint must be at t = 0, got {}", w.t),
                );
            }
            if i > 0 && w.t <= self.waypoints[i - 1].t {
                return bad(
                    format!("{key}.t"),
                    format!(
                        "{} does not come after the previous waypoint's t = {}",
                        w.t,
                        self.waypoints[i - 1].t
                    ),
                );
            }
            if i + 1 == self.waypoints.len() && w.t != 1.0 {
                return bad(
                    format!("{key}.t"),
                    format!("the last waypoint must be at t = 1, got {}", w.t),
                );
            }
            if std::mem::discriminant(&w.configuration.rotation) != first_kind {
                return bad(
                    format!("{key}.{}", w.configuration.rotation.key()),
                    format!(
                        "every waypoint must give the same rotation input; waypoints[1] gives `{}`",
                        self.waypoints[0].configuration.rotation.key()
                    ),
                );
            }
            w.configuration.validate(robot, &format!("{key}."))?;
        }
        Ok(())
    }

    /// Checks `steps`, `samples`, their product and the number of waypoints against the
    /// maxima of [`crate::model::limits`], naming the key and the memory it would need.
    pub(crate) fn check_sizes(&self, prefix: &str) -> Result<(), ModelError> {
        use crate::model::limits::*;
        let bad = |key: &str, problem: String| {
            Err(ModelError::Deployment {
                key: format!("{prefix}{key}"),
                problem,
            })
        };
        // A shape is at least its time, joint values and a solution of a few hundred bytes.
        let checks = [
            ("steps", self.steps, MAX_DEPLOYMENT_STEPS, 512.0, "steps"),
            ("samples", self.samples, MAX_SAMPLES, 24.0, "samples"),
            (
                "waypoints",
                self.waypoints.len(),
                MAX_WAYPOINTS,
                64.0,
                "waypoints",
            ),
        ];
        for (key, count, max, bytes, what) in checks {
            if let Err(problem) = check_count(count, max, bytes, what) {
                return bad(key, problem);
            }
        }
        let points = self.steps.saturating_mul(self.samples);
        if points > MAX_DEPLOYMENT_POINTS {
            return bad(
                "samples",
                format!(
                    "{} steps × {} samples = {points} sampled points, more than the maximum of {MAX_DEPLOYMENT_POINTS} (it would need about {} of memory; docs/limits.md)",
                    self.steps,
                    self.samples,
                    memory(points as f64, 24.0)
                ),
            );
        }
        Ok(())
    }

    /// The times of the shapes, t_k = k/steps for k = 1..steps.
    pub fn times(&self) -> Vec<f64> {
        (1..=self.steps)
            .map(|k| k as f64 / self.steps as f64)
            .collect()
    }

    /// Joint values at time `t` (linear between waypoints; clamped to [0, 1]).
    pub fn configuration_at(&self, t: f64) -> Configuration {
        let w = &self.waypoints;
        let t = t.clamp(0.0, 1.0);
        let i = w.partition_point(|p| p.t <= t).clamp(1, w.len() - 1);
        let (a, b) = (&w[i - 1], &w[i]);
        let f = if b.t > a.t {
            ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let lerp = |x: &[f64], y: &[f64]| -> Vec<f64> {
            x.iter()
                .zip(y)
                .map(|(p, q)| if f == 1.0 { *q } else { p + f * (q - p) })
                .collect()
        };
        let extension = lerp(&a.configuration.extension, &b.configuration.extension);
        let values = lerp(
            a.configuration.rotation.values(),
            b.configuration.rotation.values(),
        );
        let rotation = match a.configuration.rotation {
            Rotation::Base(_) => Rotation::Base(values),
            Rotation::Actuator(_) => Rotation::Actuator(values),
        };
        Configuration {
            extension,
            rotation,
        }
    }
}
