//! A validated set of nested tubes.

use crate::model::ModelError;
use crate::model::Tube;

/// A set of N ≥ 1 nested tubes, innermost first (tube 1 has the smallest diameter).
/// Serialises as the list of its tubes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(transparent)]
pub struct Robot {
    tubes: Vec<Tube>,
}

impl Robot {
    /// Validates the tubes (finite, positive lengths and stiffness, `curved_length ≤ length`)
    /// and, where diameters are given, that each tube's outer diameter is below the next
    /// tube's inner diameter.
    pub fn new(tubes: Vec<Tube>) -> Result<Self, ModelError> {
        if tubes.is_empty() {
            return Err(ModelError::NoTubes);
        }
        for (i, t) in tubes.iter().enumerate() {
            t.validate(i)?;
        }
        for i in 0..tubes.len().saturating_sub(1) {
            if let (Some(od), Some(id)) = (tubes[i].outer_diameter, tubes[i + 1].inner_diameter) {
                if od >= id {
                    return Err(ModelError::CannotNest {
                        inner: i,
                        outer: i + 1,
                        inner_od: od,
                        outer_id: id,
                    });
                }
            }
        }
        Ok(Robot { tubes })
    }

    /// The tubes, innermost first.
    pub fn tubes(&self) -> &[Tube] {
        &self.tubes
    }

    /// Number of tubes N.
    pub fn len(&self) -> usize {
        self.tubes.len()
    }

    /// Always false: a robot has at least one tube.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bifurcation parameter of eq. 13 for two tubes overlapped over `length`:
    /// `λ = L² κ₁κ₂ E₁I₁E₂I₂(G₁J₁ + G₂J₂) / (G₁J₁G₂J₂(E₁I₁ + E₂I₂))`.
    /// `None` unless the robot has exactly two tubes. No bifurcation occurs for λ < π²/4.
    pub fn bifurcation_parameter(&self, length: f64) -> Option<f64> {
        match self.tubes.as_slice() {
            [a, b] => Some(bifurcation_parameter(a, b, length)),
            _ => None,
        }
    }
}

/// Eq. 13 for tubes `a` and `b` overlapped over `length` (m); uses `|κ₁κ₂|`, the
/// precurvatures of the tubes' constant forms (the largest |u*_x, u*_y| of a tube given in
/// another form, the value that bounds its coupling).
pub fn bifurcation_parameter(a: &Tube, b: &Tube, length: f64) -> f64 {
    let (ei1, ei2) = (a.bending_stiffness, b.bending_stiffness);
    let (gj1, gj2) = (a.torsional_stiffness, b.torsional_stiffness);
    let kappa = |t: &Tube| {
        t.precurvature
            .constant_form()
            .map_or(t.precurvature.max_curvature(), |c| c.curvature)
    };
    length * length * (kappa(a) * kappa(b)).abs() * ei1 * ei2 * (gj1 + gj2)
        / (gj1 * gj2 * (ei1 + ei2))
}
