//! One precurved tube: geometry, precurvature and stiffness.

use crate::model::ModelError;

/// A tube of a concentric tube robot.
///
/// The distal `curved_length` of the tube carries the constant precurvature
/// `u* = [κ, 0, τ]` in its material frame (Frenet–Serret convention, the `u_ix*`, `u_iz*`
/// of eq. 7); the proximal rest is straight (`u* = 0`). Serialises with the keys of the file
/// format's `[[tubes]]` (stiffness given directly; unknown diameters and name left out).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Tube {
    /// Optional label, used in messages only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Physical length of the tube (m).
    pub length: f64,
    /// Length of the distal precurved part (m), `0 ≤ curved_length ≤ length`.
    pub curved_length: f64,
    /// Precurvature κ of the curved part (1/m).
    pub curvature: f64,
    /// Precurved torsion τ of the curved part (1/m); 0 is a circular arc, non-zero a helix.
    pub torsion: f64,
    /// Bending stiffness EI (N·m²).
    pub bending_stiffness: f64,
    /// Torsional stiffness GJ (N·m²).
    pub torsional_stiffness: f64,
    /// Outer diameter (m), when known; used to check that the tubes nest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outer_diameter: Option<f64>,
    /// Inner diameter (m), when known; used to check that the tubes nest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inner_diameter: Option<f64>,
}

impl Tube {
    /// A circular tube, precurved over its whole length, with stiffness given directly.
    pub fn new(
        length: f64,
        curvature: f64,
        bending_stiffness: f64,
        torsional_stiffness: f64,
    ) -> Self {
        Tube {
            name: None,
            length,
            curved_length: length,
            curvature,
            torsion: 0.0,
            bending_stiffness,
            torsional_stiffness,
            outer_diameter: None,
            inner_diameter: None,
        }
    }

    /// A tube whose stiffness follows from Young's modulus `e`, shear modulus `g` and the
    /// annular cross-section: `I = π(OD⁴ − ID⁴)/64`, `J = 2I`, `EI = E·I`, `GJ = G·J`.
    pub fn from_material(
        length: f64,
        curvature: f64,
        youngs_modulus: f64,
        shear_modulus: f64,
        outer_diameter: f64,
        inner_diameter: f64,
    ) -> Self {
        let i = annulus_second_moment(outer_diameter, inner_diameter);
        let mut t = Tube::new(
            length,
            curvature,
            youngs_modulus * i,
            shear_modulus * 2.0 * i,
        );
        t.outer_diameter = Some(outer_diameter);
        t.inner_diameter = Some(inner_diameter);
        t
    }

    /// Sets the label.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = Some(name.into());
        self
    }

    /// Sets the precurved torsion τ (1/m) of the curved part, making it a helix.
    pub fn with_torsion(mut self, torsion: f64) -> Self {
        self.torsion = torsion;
        self
    }

    /// Sets the length of the distal precurved part; the rest is straight.
    pub fn with_curved_length(mut self, curved_length: f64) -> Self {
        self.curved_length = curved_length;
        self
    }

    /// Sets the diameters (used for the nesting check only).
    pub fn with_diameters(mut self, outer: f64, inner: f64) -> Self {
        self.outer_diameter = Some(outer);
        self.inner_diameter = Some(inner);
        self
    }

    /// Length of the straight proximal part (m).
    pub fn straight_length(&self) -> f64 {
        self.length - self.curved_length
    }

    /// Checks that every number is finite and in range. `index` is the tube's 0-based index,
    /// used in the error.
    pub fn validate(&self, index: usize) -> Result<(), ModelError> {
        let bad = |key: &'static str, problem: String| ModelError::Tube {
            index,
            key,
            problem,
        };
        for field in TubeField::ALL {
            if let Some(v) = field.get(self) {
                if !v.is_finite() {
                    return Err(bad(
                        field.key(),
                        format!("must be a finite number, got {v}"),
                    ));
                }
            }
        }
        for (key, v) in [
            ("length", self.length),
            ("bending_stiffness", self.bending_stiffness),
            ("torsional_stiffness", self.torsional_stiffness),
        ] {
            if v <= 0.0 {
                return Err(bad(key, format!("must be positive, got {v}")));
            }
        }
        if self.curved_length < 0.0 {
            return Err(bad(
                "curved_length",
                format!("must not be negative, got {}", self.curved_length),
            ));
        }
        if self.curved_length > self.length {
            return Err(bad(
                "curved_length",
                format!(
                    "{} is longer than the tube's length {}",
                    self.curved_length, self.length
                ),
            ));
        }
        if let Some(od) = self.outer_diameter {
            if od <= 0.0 {
                return Err(bad("outer_diameter", format!("must be positive, got {od}")));
            }
        }
        if let (Some(od), Some(id)) = (self.outer_diameter, self.inner_diameter) {
            if id < 0.0 {
                return Err(bad(
                    "inner_diameter",
                    format!("must not be negative, got {id}"),
                ));
            }
            if id >= od {
                return Err(bad(
                    "inner_diameter",
                    format!("{id} is not below the outer diameter {od}"),
                ));
            }
        }
        Ok(())
    }
}

/// A number stored in a [`Tube`]: the one table of tube keys, used by parsing, writing,
/// validation and sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TubeField {
    /// `length` (m).
    Length,
    /// `curved_length` (m).
    CurvedLength,
    /// `curvature` κ (1/m).
    Curvature,
    /// `torsion` τ (1/m).
    Torsion,
    /// `bending_stiffness` EI (N·m²).
    BendingStiffness,
    /// `torsional_stiffness` GJ (N·m²).
    TorsionalStiffness,
    /// `outer_diameter` (m), optional.
    OuterDiameter,
    /// `inner_diameter` (m), optional.
    InnerDiameter,
}

impl TubeField {
    /// Every field, in the order of the file format.
    pub const ALL: [TubeField; 8] = [
        TubeField::Length,
        TubeField::CurvedLength,
        TubeField::Curvature,
        TubeField::Torsion,
        TubeField::BendingStiffness,
        TubeField::TorsionalStiffness,
        TubeField::OuterDiameter,
        TubeField::InnerDiameter,
    ];

    /// The fields every tube has (the diameters are optional); these a sweep can set.
    pub const SWEEPABLE: [TubeField; 6] = [
        TubeField::Length,
        TubeField::CurvedLength,
        TubeField::Curvature,
        TubeField::Torsion,
        TubeField::BendingStiffness,
        TubeField::TorsionalStiffness,
    ];

    /// Keys that input files may give instead of the stiffnesses (the material and its
    /// cross-section with the diameters), in the file format's order.
    pub const MATERIAL_KEYS: [&'static str; 3] =
        ["youngs_modulus", "poisson_ratio", "shear_modulus"];

    /// The key in files.
    pub fn key(self) -> &'static str {
        match self {
            TubeField::Length => "length",
            TubeField::CurvedLength => "curved_length",
            TubeField::Curvature => "curvature",
            TubeField::Torsion => "torsion",
            TubeField::BendingStiffness => "bending_stiffness",
            TubeField::TorsionalStiffness => "torsional_stiffness",
            TubeField::OuterDiameter => "outer_diameter",
            TubeField::InnerDiameter => "inner_diameter",
        }
    }

    /// The unit, for labels.
    pub fn unit(self) -> &'static str {
        match self {
            TubeField::Length
            | TubeField::CurvedLength
            | TubeField::OuterDiameter
            | TubeField::InnerDiameter => "m",
            TubeField::Curvature | TubeField::Torsion => "1/m",
            TubeField::BendingStiffness | TubeField::TorsionalStiffness => "N·m²",
        }
    }

    /// The value in `t` (`None` for a diameter that is not known).
    pub fn get(self, t: &Tube) -> Option<f64> {
        match self {
            TubeField::Length => Some(t.length),
            TubeField::CurvedLength => Some(t.curved_length),
            TubeField::Curvature => Some(t.curvature),
            TubeField::Torsion => Some(t.torsion),
            TubeField::BendingStiffness => Some(t.bending_stiffness),
            TubeField::TorsionalStiffness => Some(t.torsional_stiffness),
            TubeField::OuterDiameter => t.outer_diameter,
            TubeField::InnerDiameter => t.inner_diameter,
        }
    }

    /// Sets the value in `t`.
    pub fn set(self, t: &mut Tube, value: f64) {
        match self {
            TubeField::Length => t.length = value,
            TubeField::CurvedLength => t.curved_length = value,
            TubeField::Curvature => t.curvature = value,
            TubeField::Torsion => t.torsion = value,
            TubeField::BendingStiffness => t.bending_stiffness = value,
            TubeField::TorsionalStiffness => t.torsional_stiffness = value,
            TubeField::OuterDiameter => t.outer_diameter = Some(value),
            TubeField::InnerDiameter => t.inner_diameter = Some(value),
        }
    }

    /// Every key a `[[tubes]]` table may have, in the file format's order: `name`, the
    /// fields every tube has, the material keys, the diameters.
    pub fn input_keys() -> Vec<&'static str> {
        let mut keys = vec!["name"];
        keys.extend(Self::SWEEPABLE.iter().map(|f| f.key()));
        keys.extend(Self::MATERIAL_KEYS);
        keys.extend([
            TubeField::OuterDiameter.key(),
            TubeField::InnerDiameter.key(),
        ]);
        keys
    }
}

/// Second moment of area of an annulus about a diameter, `I = π(OD⁴ − ID⁴)/64` (m⁴).
pub fn annulus_second_moment(outer_diameter: f64, inner_diameter: f64) -> f64 {
    std::f64::consts::PI * (outer_diameter.powi(4) - inner_diameter.powi(4)) / 64.0
}

/// Shear modulus from Young's modulus and Poisson's ratio, `G = E / (2(1 + ν))`.
pub fn shear_modulus(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    youngs_modulus / (2.0 * (1.0 + poisson_ratio))
}
