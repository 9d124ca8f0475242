//! A tube's stiffness from the keys a file or a caller gives: directly (EI, GJ) or from the
//! material and the annular cross-section (E, ν or G, OD, ID). The one place where the rules
//! of the file format's stiffness keys are checked; the file reader and the Python package
//! both call it.

use crate::model::tube::{annulus_second_moment, shear_modulus};

/// The stiffness keys of a `[[tubes]]` table (or of `cannula.Tube(...)`), as given.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StiffnessKeys {
    /// `bending_stiffness` EI (N·m²).
    pub bending_stiffness: Option<f64>,
    /// `torsional_stiffness` GJ (N·m²).
    pub torsional_stiffness: Option<f64>,
    /// `youngs_modulus` E (Pa).
    pub youngs_modulus: Option<f64>,
    /// `poisson_ratio` ν.
    pub poisson_ratio: Option<f64>,
    /// `shear_modulus` G (Pa).
    pub shear_modulus: Option<f64>,
    /// `outer_diameter` (m).
    pub outer_diameter: Option<f64>,
    /// `inner_diameter` (m).
    pub inner_diameter: Option<f64>,
}

/// A tube's stiffness and cross-section, resolved from its [`StiffnessKeys`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stiffness {
    /// Bending stiffness EI (N·m²).
    pub bending: f64,
    /// Torsional stiffness GJ (N·m²).
    pub torsional: f64,
    /// Outer diameter (m), when given.
    pub outer_diameter: Option<f64>,
    /// Inner diameter (m), when given.
    pub inner_diameter: Option<f64>,
}

/// Why stiffness keys do not make a tube's stiffness. [`StiffnessError::key`] says which key
/// a message belongs to (`None`: the table as a whole).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StiffnessError {
    /// Both ways of giving the stiffness at once.
    #[error(
        "give the stiffness either directly (`bending_stiffness`, `torsional_stiffness`) or from \
         the material (`youngs_modulus`, `poisson_ratio` or `shear_modulus`, `outer_diameter`, \
         `inner_diameter`), not both; found `{direct}` and `{material}`"
    )]
    Both {
        /// The first direct key given.
        direct: &'static str,
        /// The first material key given.
        material: &'static str,
    },
    /// Neither way.
    #[error(
        "missing stiffness: give `bending_stiffness` and `torsional_stiffness`, or \
         `youngs_modulus`, `poisson_ratio` (or `shear_modulus`), `outer_diameter` and \
         `inner_diameter`"
    )]
    Neither,
    /// A key the chosen way needs.
    #[error("missing key `{key}`{}", .with.map(|w| format!(" (needed with `{w}`)")).unwrap_or_default())]
    Missing {
        /// The missing key.
        key: &'static str,
        /// The key given that needs it, for the material keys.
        with: Option<&'static str>,
    },
    /// Both `poisson_ratio` and `shear_modulus`.
    #[error("give `poisson_ratio` or `shear_modulus`, not both")]
    PoissonAndShear,
    /// Neither `poisson_ratio` nor `shear_modulus` with `youngs_modulus`.
    #[error("missing key `poisson_ratio` (or `shear_modulus`), needed with `youngs_modulus`")]
    NoPoissonOrShear,
    /// A value out of range.
    #[error("{problem}")]
    Value {
        /// The key.
        key: &'static str,
        /// What is wrong with its value.
        problem: String,
    },
}

impl StiffnessError {
    /// The key a message is about, `None` for the table as a whole.
    pub fn key(&self) -> Option<&'static str> {
        match self {
            StiffnessError::Value { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The keyword a caller should change: the key of a bad value or a missing key
    /// (`poisson_ratio` when neither it nor `shear_modulus` is given), `None` when two ways
    /// are mixed or none is given.
    pub fn keyword(&self) -> Option<&'static str> {
        match self {
            StiffnessError::Value { key, .. } | StiffnessError::Missing { key, .. } => Some(key),
            StiffnessError::NoPoissonOrShear => Some("poisson_ratio"),
            _ => None,
        }
    }
}

fn value(key: &'static str, problem: String) -> StiffnessError {
    StiffnessError::Value { key, problem }
}

fn finite(key: &'static str, v: Option<f64>) -> Result<Option<f64>, StiffnessError> {
    match v {
        Some(x) if !x.is_finite() => Err(value(key, format!("must be a finite number, got {x}"))),
        _ => Ok(v),
    }
}

fn positive(key: &'static str, x: f64) -> Result<f64, StiffnessError> {
    match x > 0.0 {
        true => Ok(x),
        false => Err(value(key, format!("must be positive, got {x}"))),
    }
}

impl StiffnessKeys {
    /// The stiffness: EI and GJ as given (with the diameters, if any), or from the material:
    /// `I = π(OD⁴ − ID⁴)/64`, `J = 2I`, `EI = E·I`, `GJ = G·J` with `G = E / (2(1 + ν))`
    /// when ν is given. Every value is checked: finite, E, G and OD positive, ν in (−1, 0.5],
    /// 0 ≤ ID < OD.
    pub fn resolve(&self) -> Result<Stiffness, StiffnessError> {
        let k = self.checked()?;
        let direct = [
            ("bending_stiffness", k.bending_stiffness),
            ("torsional_stiffness", k.torsional_stiffness),
        ];
        let material = [
            ("youngs_modulus", k.youngs_modulus),
            ("poisson_ratio", k.poisson_ratio),
            ("shear_modulus", k.shear_modulus),
        ];
        let first = |keys: &[(&'static str, Option<f64>)]| {
            keys.iter().find(|(_, v)| v.is_some()).map(|(key, _)| *key)
        };
        match (first(&direct), first(&material)) {
            (Some(direct), Some(material)) => Err(StiffnessError::Both { direct, material }),
            (None, None) => Err(StiffnessError::Neither),
            (Some(_), None) => {
                let needed =
                    |key, v: Option<f64>| v.ok_or(StiffnessError::Missing { key, with: None });
                Ok(Stiffness {
                    bending: needed("bending_stiffness", k.bending_stiffness)?,
                    torsional: needed("torsional_stiffness", k.torsional_stiffness)?,
                    outer_diameter: k.outer_diameter,
                    inner_diameter: k.inner_diameter,
                })
            }
            (None, Some(first)) => k.material(first),
        }
    }

    /// The keys with every given value finite.
    fn checked(&self) -> Result<StiffnessKeys, StiffnessError> {
        Ok(StiffnessKeys {
            bending_stiffness: finite("bending_stiffness", self.bending_stiffness)?,
            torsional_stiffness: finite("torsional_stiffness", self.torsional_stiffness)?,
            youngs_modulus: finite("youngs_modulus", self.youngs_modulus)?,
            poisson_ratio: finite("poisson_ratio", self.poisson_ratio)?,
            shear_modulus: finite("shear_modulus", self.shear_modulus)?,
            outer_diameter: finite("outer_diameter", self.outer_diameter)?,
            inner_diameter: finite("inner_diameter", self.inner_diameter)?,
        })
    }

    /// The stiffness from the material and cross-section (`first`: the first material key
    /// given, for messages).
    fn material(&self, first: &'static str) -> Result<Stiffness, StiffnessError> {
        let needed = |key, v: Option<f64>| {
            v.ok_or(StiffnessError::Missing {
                key,
                with: Some(first),
            })
        };
        let e = positive(
            "youngs_modulus",
            needed("youngs_modulus", self.youngs_modulus)?,
        )?;
        let g = match (self.poisson_ratio, self.shear_modulus) {
            (Some(_), Some(_)) => return Err(StiffnessError::PoissonAndShear),
            (None, None) => return Err(StiffnessError::NoPoissonOrShear),
            (Some(nu), None) if !(nu > -1.0 && nu <= 0.5) => {
                return Err(value(
                    "poisson_ratio",
                    format!("must be in (-1, 0.5], got {nu}"),
                ))
            }
            (Some(nu), None) => shear_modulus(e, nu),
            (None, Some(g)) => positive("shear_modulus", g)?,
        };
        let od = positive(
            "outer_diameter",
            needed("outer_diameter", self.outer_diameter)?,
        )?;
        let id = needed("inner_diameter", self.inner_diameter)?;
        if id < 0.0 {
            return Err(value(
                "inner_diameter",
                format!("must not be negative, got {id}"),
            ));
        }
        if id >= od {
            return Err(value(
                "inner_diameter",
                format!("{id} is not below the outer diameter {od}"),
            ));
        }
        let i = annulus_second_moment(od, id);
        Ok(Stiffness {
            bending: e * i,
            torsional: g * 2.0 * i,
            outer_diameter: Some(od),
            inner_diameter: Some(id),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn material_gives_the_annulus_formulas() {
        let keys = StiffnessKeys {
            youngs_modulus: Some(50e9),
            poisson_ratio: Some(0.33),
            outer_diameter: Some(2e-3),
            inner_diameter: Some(1.6e-3),
            ..Default::default()
        };
        let s = keys.resolve().unwrap();
        let i = std::f64::consts::PI * (2e-3f64.powi(4) - 1.6e-3f64.powi(4)) / 64.0;
        assert!((s.bending - 50e9 * i).abs() <= 1e-15 * s.bending);
        assert!((s.torsional - 50e9 / 2.66 * 2.0 * i).abs() <= 1e-15 * s.torsional);
    }

    #[test]
    fn every_rule_has_its_error() {
        let both = StiffnessKeys {
            bending_stiffness: Some(1.0),
            youngs_modulus: Some(1.0),
            ..Default::default()
        };
        assert!(matches!(both.resolve(), Err(StiffnessError::Both { .. })));
        assert_eq!(
            StiffnessKeys::default().resolve(),
            Err(StiffnessError::Neither)
        );
        let half = StiffnessKeys {
            bending_stiffness: Some(1.0),
            ..Default::default()
        };
        assert_eq!(
            half.resolve().unwrap_err().to_string(),
            "missing key `torsional_stiffness`"
        );
        let nan = StiffnessKeys {
            bending_stiffness: Some(f64::NAN),
            torsional_stiffness: Some(1.0),
            ..Default::default()
        };
        assert_eq!(nan.resolve().unwrap_err().key(), Some("bending_stiffness"));
    }
}
