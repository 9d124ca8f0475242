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

    /// The bending number Θ of each non-zero load at these extensions (docs/limits.md
    /// "Loads"), with its key: the angle (rad) by which the load alone would turn the tip of
    /// the straight robot in linear (small-deflection) theory,
    ///
    /// Θ = ∫₀ᴸ m(s) / EI(s) ds,
    ///
    /// where EI(s) = Σ E_iI_i over the tubes present at s (e_i > s), L = max e_i, and m(s) is
    /// the size of the load's moment about the point s of the straight robot: |M| for the tip
    /// moment, |F|(L − s) for the tip force, |P|(s_P − s)⁺ for a point force at s_P ≤ L (one
    /// beyond the tip is left out), |f|(L − s)²/2 for the distributed force and
    /// |g| Σ_j ρ_jA_j (e_j − s)⁺²/2 for gravity. On one tube these are the classical
    /// M L/EI, F L²/2EI and f L³/6EI: the dimensionless load numbers. Pieces of constant
    /// EI are integrated in closed form. `extension` has one value per tube of `robot`.
    pub fn bending_numbers(&self, robot: &Robot, extension: &[f64]) -> Vec<(String, f64)> {
        let pieces = pieces(robot, extension);
        let l = extension.iter().copied().fold(0.0, f64::max);
        // ∫ (c − s)^p / EI(s) ds over [0, c], c ≤ L.
        let moment_integral = |c: f64, p: i32| -> f64 {
            pieces
                .iter()
                .filter(|piece| piece.0 < c)
                .map(|&(a, b, ei)| {
                    let b = b.min(c);
                    ((c - a).powi(p + 1) - (c - b).powi(p + 1)) / f64::from(p + 1) / ei
                })
                .sum()
        };
        let mut out = Vec::new();
        let mut push = |key: String, value: f64| {
            if value > 0.0 {
                out.push((key, value));
            }
        };
        push(
            "loads.tip_force".into(),
            size(&self.tip_force) * moment_integral(l, 1),
        );
        push(
            "loads.tip_moment".into(),
            size(&self.tip_moment) * moment_integral(l, 0),
        );
        push(
            "loads.distributed_force".into(),
            0.5 * size(&self.distributed_force) * moment_integral(l, 2),
        );
        let g = size(&self.gravity);
        if g > 0.0 {
            let weight: f64 = robot
                .tubes()
                .iter()
                .zip(extension)
                .filter(|(_, &e)| e > 0.0)
                .map(|(t, &e)| {
                    let w = t.density.unwrap_or(0.0) * t.area().unwrap_or(0.0);
                    w * moment_integral(e, 2)
                })
                .sum();
            push("loads.gravity".into(), 0.5 * g * weight);
        }
        for (i, p) in self.point_forces.iter().enumerate() {
            if p.s <= l * (1.0 + 1e-12) {
                let at = p.s.min(l);
                push(
                    format!("loads.point_forces[{}].force", i + 1),
                    size(&p.force) * moment_integral(at, 1),
                );
            }
        }
        out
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

/// The pieces [a, b] of [0, L] on which the same tubes are present (e_i > s), with their
/// Σ E_iI_i, in increasing s.
fn pieces(robot: &Robot, extension: &[f64]) -> Vec<(f64, f64, f64)> {
    let mut ends: Vec<f64> = extension.iter().copied().filter(|&e| e > 0.0).collect();
    ends.sort_by(f64::total_cmp);
    ends.dedup();
    let mut out = Vec::with_capacity(ends.len());
    let mut a = 0.0;
    for &b in &ends {
        let ei: f64 = robot
            .tubes()
            .iter()
            .zip(extension)
            .filter(|(_, &e)| e >= b)
            .map(|(t, _)| t.bending_stiffness)
            .sum();
        out.push((a, b, ei));
        a = b;
    }
    out
}

/// |v|, without overflow for a finite v whose squares overflow (|F| = 1e300 N is 1e300).
fn size(v: &Vector3<f64>) -> f64 {
    v.x.hypot(v.y).hypot(v.z)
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
