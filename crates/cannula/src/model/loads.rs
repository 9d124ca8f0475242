//! External loads on the robot (`[loads]`, docs/loads.md "External loads"): validated data.
//!
//! Every vector is in the base frame (p(0) = 0, the robot leaving along +z).

use nalgebra::Vector3;

use crate::model::{ModelError, Robot};

/// A concentrated force at an arc length of the backbone.
#[derive(Debug, Clone, PartialEq)]
pub struct PointForce {
    /// Arc length s (m), 0 < s ≤ L.
    pub s: f64,
    /// The force (N), base frame.
    pub force: Vector3<f64>,
}

/// The external loads of docs/loads.md: a tip force and moment, a uniform distributed force,
/// gravity (ρ_i A_i g per unit length for each tube present) and point forces.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Loads {
    /// Force at the tip (N): the tip condition n(L) = F.
    pub tip_force: Vector3<f64>,
    /// Moment at the tip (N·m): the tip condition m(L) = M.
    pub tip_moment: Vector3<f64>,
    /// Force per unit length (N/m), uniform on [0, L].
    pub distributed_force: Vector3<f64>,
    /// Gravitational acceleration (m/s²); needs every tube's density and diameters when non-zero.
    pub gravity: Vector3<f64>,
    /// Point forces, where n jumps by −F (n(s⁺) = n(s⁻) − F).
    pub point_forces: Vec<PointForce>,
}

fn load_error(key: impl Into<String>, problem: impl Into<String>) -> ModelError {
    ModelError::Load {
        key: key.into(),
        problem: problem.into(),
    }
}

impl Loads {
    /// Whether every load is exactly zero (the torsion-only model then applies).
    pub fn is_zero(&self) -> bool {
        self.tip_force == Vector3::zeros()
            && self.tip_moment == Vector3::zeros()
            && self.distributed_force == Vector3::zeros()
            && self.gravity == Vector3::zeros()
            && self
                .point_forces
                .iter()
                .all(|p| p.force == Vector3::zeros())
    }

    /// Checks finiteness, point-force arc lengths (s > 0) and, when gravity is non-zero, that
    /// every tube has a density and both diameters. Keys are named `loads.…`, tubes 1-based.
    pub fn validate(&self, robot: &Robot) -> Result<(), ModelError> {
        let vectors = [
            ("loads.tip_force", &self.tip_force),
            ("loads.tip_moment", &self.tip_moment),
            ("loads.distributed_force", &self.distributed_force),
            ("loads.gravity", &self.gravity),
        ];
        for (key, v) in vectors {
            finite(key, v)?;
        }
        for (i, p) in self.point_forces.iter().enumerate() {
            let key = format!("loads.point_forces[{}]", i + 1);
            finite(&format!("{key}.force"), &p.force)?;
            if !p.s.is_finite() || p.s <= 0.0 {
                return Err(load_error(
                    format!("{key}.s"),
                    format!("must be a positive arc length (0 < s ≤ L), got {}", p.s),
                ));
            }
        }
        if self.gravity != Vector3::zeros() {
            for (i, t) in robot.tubes().iter().enumerate() {
                let missing = if t.density.is_none() {
                    Some("density")
                } else if t.outer_diameter.is_none() {
                    Some("outer_diameter")
                } else if t.inner_diameter.is_none() {
                    Some("inner_diameter")
                } else {
                    None
                };
                if let Some(key) = missing {
                    return Err(load_error(
                        "loads.gravity",
                        format!(
                            "needs `{key}` of every tube (tubes[{}] has none) to weigh the tubes",
                            i + 1
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Checks that every point force lies on a robot of length `length`: s ≤ L.
    pub fn check_length(&self, length: f64) -> Result<(), ModelError> {
        for (i, p) in self.point_forces.iter().enumerate() {
            if p.s > length * (1.0 + 1e-12) {
                return Err(load_error(
                    format!("loads.point_forces[{}].s", i + 1),
                    format!("{} is beyond the tip of the robot (L = {length})", p.s),
                ));
            }
        }
        Ok(())
    }

    /// Force per unit length on the backbone where the tubes `present` are (N/m):
    /// the distributed force plus Σ ρ_i A_i g over them.
    pub fn line_force<'a>(
        &self,
        present: impl Iterator<Item = &'a crate::model::Tube>,
    ) -> Vector3<f64> {
        let mut f = self.distributed_force;
        if self.gravity != Vector3::zeros() {
            for t in present {
                let w = t.density.unwrap_or(0.0) * t.area().unwrap_or(0.0);
                f += self.gravity * w;
            }
        }
        f
    }
}

fn finite(key: &str, v: &Vector3<f64>) -> Result<(), ModelError> {
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(load_error(
                format!("{key}[{}]", i + 1),
                format!("must be a finite number, got {x}"),
            ));
        }
    }
    Ok(())
}
