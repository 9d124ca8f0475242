//! Joint values: extensions and one of the two rotation inputs.

use crate::model::ModelError;
use crate::model::Robot;

/// Rotations of keyed tubes may differ from what their key says by this much (rad).
pub const KEY_TOLERANCE: f64 = 1e-9;

/// How the tubes' rotations are given. Serialises as the file format does: one key,
/// `rotation` or `actuator_rotation`, with the angles.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub enum Rotation {
    /// `rotation`: ψ_i(0), the angle of tube i's material frame at s = 0 (rad), as in eq. 8.
    #[serde(rename = "rotation")]
    Base(Vec<f64>),
    /// `actuator_rotation`: α_i, the angle imposed at tube i's proximal end (rad), through the
    /// torsionally compliant straight transmission behind s = 0:
    /// `ψ_i(0) = α_i + d_i·(u_iz(0⁺) − τ_i(0⁺)) + ∫ τ_i ds` over the held part, `d_i = length_i − e_i`.
    #[serde(rename = "actuator_rotation")]
    Actuator(Vec<f64>),
}

impl Rotation {
    /// The angles, whichever input they are.
    pub fn values(&self) -> &[f64] {
        match self {
            Rotation::Base(v) | Rotation::Actuator(v) => v,
        }
    }

    /// The key this input has in files: `rotation` or `actuator_rotation`.
    pub fn key(&self) -> &'static str {
        match self {
            Rotation::Base(_) => "rotation",
            Rotation::Actuator(_) => "actuator_rotation",
        }
    }
}

/// A configuration: per-tube extension e_i (m) and rotation input. Serialises with the keys
/// of the file format's `[configuration]`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Configuration {
    /// `extension` e_i: arc length of tube i's tip beyond s = 0 (m); e_i ≤ 0 is fully retracted.
    pub extension: Vec<f64>,
    /// The rotation input.
    #[serde(flatten)]
    pub rotation: Rotation,
}

impl Configuration {
    /// A configuration with base angles ψ_i(0).
    pub fn with_base_rotation(extension: Vec<f64>, rotation: Vec<f64>) -> Self {
        Configuration {
            extension,
            rotation: Rotation::Base(rotation),
        }
    }

    /// A configuration with actuator angles α_i.
    pub fn with_actuator_rotation(extension: Vec<f64>, actuator_rotation: Vec<f64>) -> Self {
        Configuration {
            extension,
            rotation: Rotation::Actuator(actuator_rotation),
        }
    }

    /// The robot's length L = max(0, max e_i).
    pub fn robot_length(&self) -> f64 {
        self.extension.iter().copied().fold(0.0, f64::max)
    }

    /// Checks array lengths, finiteness and `extension ≤ length` against `robot`.
    /// `prefix` is put before the key in errors (e.g. `configuration.`).
    pub fn validate(&self, robot: &Robot, prefix: &str) -> Result<(), ModelError> {
        let n = robot.len();
        let rot_key = format!("{prefix}{}", self.rotation.key());
        let ext_key = format!("{prefix}extension");
        for (key, v) in [
            (&ext_key, &self.extension[..]),
            (&rot_key, self.rotation.values()),
        ] {
            if v.len() != n {
                return Err(ModelError::JointCount {
                    key: key.clone(),
                    got: v.len(),
                    tubes: n,
                });
            }
            for (i, x) in v.iter().enumerate() {
                if !x.is_finite() {
                    return Err(ModelError::JointValue {
                        key: key.clone(),
                        index: i,
                        problem: format!("must be a finite number, got {x}"),
                    });
                }
            }
        }
        for (i, (e, t)) in self.extension.iter().zip(robot.tubes()).enumerate() {
            if *e > t.length {
                return Err(ModelError::JointValue {
                    key: ext_key.clone(),
                    index: i,
                    problem: format!("{e} is more than the tube's length {}", t.length),
                });
            }
        }
        self.validate_keys(robot, &rot_key)
    }

    /// Rotation inputs of keyed tubes agree with their keys: ψ_i(0) = ψ_{i+1}(0) +
    /// key_angle within [`KEY_TOLERANCE`]; `actuator_rotation` is not defined for keyed
    /// tubes (their transmissions would have to twist together).
    fn validate_keys(&self, robot: &Robot, rot_key: &str) -> Result<(), ModelError> {
        let tubes = robot.tubes();
        let keyed: Vec<usize> = (0..tubes.len())
            .filter(|&i| tubes[i].key.is_some())
            .collect();
        let Some(&first) = keyed.first() else {
            return Ok(());
        };
        let rot = match &self.rotation {
            Rotation::Base(r) => r,
            Rotation::Actuator(_) => {
                return Err(ModelError::Key {
                    key: rot_key.to_owned(),
                    problem: format!(
                        "`actuator_rotation` is not defined for keyed tubes (tubes[{}] is \
                         keyed): give `rotation`, the angles at s = 0",
                        first + 1
                    ),
                })
            }
        };
        for i in keyed {
            let angle = tubes[i].key.unwrap_or(0.0);
            let expected = rot[i + 1] + angle;
            if (rot[i] - expected).abs() > KEY_TOLERANCE {
                return Err(ModelError::Key {
                    key: rot_key.to_owned(),
                    problem: format!(
                        "tubes[{}] is keyed to tubes[{}] at key_angle {angle}, so its rotation \
                         must be {expected} (tubes[{}]'s {} + {angle}), got {}",
                        i + 1,
                        i + 2,
                        i + 2,
                        rot[i + 1],
                        rot[i]
                    ),
                });
            }
        }
        Ok(())
    }
}
