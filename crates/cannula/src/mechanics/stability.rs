//! The stability of an equilibrium, as judged by the Jacobi (conjugate point) test
//! (docs/stability.md).

/// Whether an equilibrium is a strict local minimum of the elastic energy, and how far it is
/// from losing that (docs/stability.md, "Stability").
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stability {
    /// No conjugate point on the robot (nor in the straight transmissions under
    /// `actuator_rotation`): the second variation of the energy is positive definite.
    pub stable: bool,
    /// Where det Z(s) = 0, sorted (m): arc lengths 0 ≤ s ≤ L on the robot, and −x for a
    /// point x metres behind s = 0 in the transmissions. Empty when stable.
    pub conjugate_points: Vec<f64>,
    /// The stability measure: ±σ_min(∂r/∂x), the smallest singular value of the
    /// (dimensionless) map from tip-angle differences to input-angle differences, positive
    /// when stable and negative (or 0) when not. 1 for uncoupled tubes and for a single tube;
    /// 0 at a fold, where a small change of the input moves the tip by an unbounded amount
    /// (1/measure bounds that amplification).
    pub measure: f64,
}

impl Stability {
    /// The stability of a system without coupled unknowns (zero or one tube present).
    pub fn trivial() -> Self {
        Stability {
            stable: true,
            conjugate_points: Vec::new(),
            measure: 1.0,
        }
    }

    /// The number of conjugate points.
    pub fn count(&self) -> usize {
        self.conjugate_points.len()
    }
}
