//! Friction between tubes (`[friction]`, docs/friction.md): validated data.
//!
//! The model that uses it is [`crate::mechanics::friction`]; with every bound zero it is the
//! frictionless torsion model, bit for bit.

use crate::model::ModelError;

/// The state a frictional robot starts from (`friction.initial`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionInitial {
    /// `"frictionless"`: the frictionless equilibrium of the first configuration, every pair
    /// stuck with no friction torque (as if the tubes had settled before friction took hold).
    #[default]
    Frictionless,
    /// `"assembled"`: the tubes inserted untwisted at their relative angles
    /// (ψ_i(s) = ψ_i(0) + ∫₀ˢ u*_iz), then released: the equilibrium one quasi-static step
    /// reaches from there, held where friction can hold it.
    Assembled,
}

impl FrictionInitial {
    /// Every key `initial` may take, in the file format's order.
    pub const KEYS: [&'static str; 2] = ["frictionless", "assembled"];

    /// The state named by `key` (`"frictionless"` or `"assembled"`), `None` for any other.
    pub fn from_key(key: &str) -> Option<Self> {
        match key {
            "frictionless" => Some(FrictionInitial::Frictionless),
            "assembled" => Some(FrictionInitial::Assembled),
            _ => None,
        }
    }

    /// The key in files.
    pub fn key(self) -> &'static str {
        match self {
            FrictionInitial::Frictionless => "frictionless",
            FrictionInitial::Assembled => "assembled",
        }
    }
}

/// The `[friction]` table: Coulomb friction between adjacent tubes (docs/friction.md).
///
/// Between tubes i and i+1 (adjacent where both are present) a friction torque per length
/// f_i with |f_i| ≤ τ acts along their common length (eq. 7 of tube i gains −f_i + f_{i−1}),
/// and where a tube's bending moment jumps a point friction torque bounded by μ_c times the
/// jump of the bending moment the pair exchanges there (Lock & Dupont's form).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Friction {
    /// `torque_per_length` τ (N·m/m): bound of the Coulomb friction torque per unit length
    /// between adjacent tubes, along their common length. τ ≥ 0.
    pub torque_per_length: f64,
    /// `moment_jump_coefficient` μ_c (dimensionless): a point friction torque bounded by
    /// μ_c·|jump of the bending moment| where it jumps (s = 0, precurvature steps, tube
    /// ends). μ_c ≥ 0.
    pub moment_jump_coefficient: f64,
    /// `initial`: the state at the first configuration.
    pub initial: FrictionInitial,
}

fn friction_error(key: &str, problem: String) -> ModelError {
    ModelError::Friction {
        key: format!("friction.{key}"),
        problem,
    }
}

impl Friction {
    /// Friction of bound `torque_per_length` (τ, N·m/m) along the common lengths, no point
    /// friction, starting from the frictionless equilibrium.
    pub fn new(torque_per_length: f64) -> Self {
        Friction {
            torque_per_length,
            ..Friction::default()
        }
    }

    /// Sets μ_c, the coefficient of the point friction where bending moments jump.
    pub fn with_moment_jump_coefficient(mut self, coefficient: f64) -> Self {
        self.moment_jump_coefficient = coefficient;
        self
    }

    /// Sets the initial state.
    pub fn with_initial(mut self, initial: FrictionInitial) -> Self {
        self.initial = initial;
        self
    }

    /// Whether both bounds are exactly zero: the frictionless models apply, bit for bit.
    pub fn is_zero(&self) -> bool {
        self.torque_per_length == 0.0 && self.moment_jump_coefficient == 0.0
    }

    /// Checks that τ and μ_c are finite and not negative; errors name `friction.KEY`.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (key, v) in [
            ("torque_per_length", self.torque_per_length),
            ("moment_jump_coefficient", self.moment_jump_coefficient),
        ] {
            if !v.is_finite() {
                return Err(friction_error(
                    key,
                    format!("must be a finite number, got {v}"),
                ));
            }
            if v < 0.0 {
                return Err(friction_error(
                    key,
                    format!("must not be negative (a bound of the friction torque), got {v}"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_round_trip() {
        for key in FrictionInitial::KEYS {
            assert_eq!(FrictionInitial::from_key(key).unwrap().key(), key);
        }
        assert_eq!(FrictionInitial::from_key("Assembled"), None);
        assert_eq!(FrictionInitial::from_key(""), None);
    }

    #[test]
    fn zero_and_validation() {
        assert!(Friction::default().is_zero());
        assert!(Friction::default().validate().is_ok());
        assert!(!Friction::new(1e-300).is_zero());
        assert!(!Friction::new(0.0)
            .with_moment_jump_coefficient(0.1)
            .is_zero());
        // -0.0 is zero: no friction, and not negative.
        assert!(Friction::new(-0.0).is_zero());
        assert!(Friction::new(-0.0).validate().is_ok());
        let cases = [
            (
                Friction::new(-1.0),
                "friction.torque_per_length",
                "negative",
            ),
            (
                Friction::new(f64::NAN),
                "friction.torque_per_length",
                "finite",
            ),
            (
                Friction::new(f64::INFINITY),
                "friction.torque_per_length",
                "finite",
            ),
            (
                Friction::new(1.0).with_moment_jump_coefficient(-0.5),
                "friction.moment_jump_coefficient",
                "negative",
            ),
            (
                Friction::new(1.0).with_moment_jump_coefficient(f64::NEG_INFINITY),
                "friction.moment_jump_coefficient",
                "finite",
            ),
        ];
        for (f, key, word) in cases {
            let e = f.validate().unwrap_err();
            let msg = e.to_string();
            assert!(msg.starts_with(key), "{msg}");
            assert!(msg.contains(word), "{msg}");
            assert!(matches!(e, ModelError::Friction { .. }));
        }
    }
}
