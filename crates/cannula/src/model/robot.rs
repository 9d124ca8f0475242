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
    /// Validates the tubes (at least one and at most [`crate::model::limits::MAX_TUBES`];
    /// finite, positive lengths and stiffness, `curved_length ≤ length`) and, where diameters
    /// are given, that each tube's outer diameter is below the next tube's inner diameter.
    pub fn new(tubes: Vec<Tube>) -> Result<Self, ModelError> {
        if tubes.is_empty() {
            return Err(ModelError::NoTubes);
        }
        crate::model::limits::check_tube_count(tubes.len())?;
        for (i, t) in tubes.iter().enumerate() {
            t.validate(i)?;
        }
        if tubes.last().is_some_and(|t| t.key.is_some()) {
            return Err(ModelError::Tube {
                index: tubes.len() - 1,
                key: "keyed".into(),
                problem: "the outermost tube cannot be keyed: a tube is keyed to the next tube \
                          out, and there is none"
                    .into(),
            });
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

    /// Whether any tube is keyed to the next one out.
    pub fn is_keyed(&self) -> bool {
        self.tubes.iter().any(|t| t.key.is_some())
    }

    /// The keyed chains (tubes that turn as one), innermost first, each innermost first:
    /// tube i and i + 1 are in one chain when tube i is keyed. An unkeyed tube is a chain of
    /// one.
    pub fn chains(&self) -> Vec<Vec<usize>> {
        let mut out: Vec<Vec<usize>> = Vec::new();
        for i in 0..self.tubes.len() {
            match out.last_mut() {
                Some(chain) if self.tubes[i - 1].key.is_some() => chain.push(i),
                _ => out.push(vec![i]),
            }
        }
        out
    }

    /// ψ_i − ψ_root of tube `i` in its keyed chain (rad), the root being the chain's
    /// outermost tube: the sum of the key angles from tube i out to the root (0 for an
    /// unkeyed tube or a root).
    pub fn key_offset(&self, i: usize) -> f64 {
        let mut offset = 0.0;
        let mut j = i;
        while let Some(angle) = self.tubes.get(j).and_then(|t| t.key) {
            offset += angle;
            j += 1;
        }
        offset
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
