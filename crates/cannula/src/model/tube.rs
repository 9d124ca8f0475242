//! One precurved tube: geometry, precurvature and stiffness.

use crate::model::{ModelError, Precurvature};

/// A tube of a concentric tube robot.
///
/// Its precurvature u*(σ) in its material frame (Frenet–Serret convention, the `u_ix*`,
/// `u_iz*` of eq. 7) is one value, [`Precurvature`] (by default the constant form: the distal
/// `curved_length` with `u* = [κ, 0, τ]`, the proximal rest straight). Serialises with the
/// keys of the file format's `[[tubes]]` (stiffness given directly; unknown diameters and
/// name left out).
#[derive(Debug, Clone, PartialEq)]
pub struct Tube {
    /// Optional label, used in messages only.
    pub name: Option<String>,
    /// Physical length of the tube (m).
    pub length: f64,
    /// The precurvature u*(σ), σ from the proximal end.
    pub precurvature: Precurvature,
    /// Bending stiffness EI (N·m²).
    pub bending_stiffness: f64,
    /// Torsional stiffness GJ (N·m²).
    pub torsional_stiffness: f64,
    /// Outer diameter (m), when known; used to check that the tubes nest.
    pub outer_diameter: Option<f64>,
    /// Inner diameter (m), when known; used to check that the tubes nest.
    pub inner_diameter: Option<f64>,
    /// Density ρ (kg/m³), when known; gravity loads ρ A g per unit length (`[loads].gravity`).
    pub density: Option<f64>,
    /// `Some(key_angle)` when the tube is keyed to the next tube out (`keyed = true`, the
    /// paper's Sec. V): ψ_i(s) = ψ_{i+1}(s) + key_angle (rad) wherever both are present.
    pub key: Option<f64>,
}

impl serde::Serialize for Tube {
    /// The keys of `[[tubes]]`, in the file format's order (those the tube has).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(None)?;
        if let Some(name) = &self.name {
            map.serialize_entry("name", name)?;
        }
        for field in TubeField::ALL {
            if let Some(v) = field.get(self) {
                map.serialize_entry(field.key(), &v)?;
            }
        }
        if let Some(angle) = self.key {
            map.serialize_entry("keyed", &true)?;
            map.serialize_entry("key_angle", &angle)?;
        }
        map.end()
    }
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
            precurvature: Precurvature::constant(length, curvature, 0.0),
            bending_stiffness,
            torsional_stiffness,
            outer_diameter: None,
            inner_diameter: None,
            density: None,
            key: None,
        }
    }

    /// A tube of `length` with this precurvature and stiffness (diameters included).
    pub fn with_stiffness(
        length: f64,
        precurvature: Precurvature,
        stiffness: &crate::model::Stiffness,
    ) -> Self {
        Tube {
            name: None,
            length,
            precurvature,
            bending_stiffness: stiffness.bending,
            torsional_stiffness: stiffness.torsional,
            outer_diameter: stiffness.outer_diameter,
            inner_diameter: stiffness.inner_diameter,
            density: None,
            key: None,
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

    /// Sets the precurved torsion τ (1/m) of the curved part, making it a helix (a tube of
    /// the constant form; other forms are left as they are).
    pub fn with_torsion(mut self, torsion: f64) -> Self {
        if let Some(c) = self.precurvature.constant_form_mut() {
            c.torsion = torsion;
        }
        self
    }

    /// Sets the length of the distal precurved part; the rest is straight (a tube of the
    /// constant form; other forms are left as they are).
    pub fn with_curved_length(mut self, curved_length: f64) -> Self {
        if let Some(c) = self.precurvature.constant_form_mut() {
            c.curved_length = curved_length;
        }
        self
    }

    /// Sets the precurvature κ (1/m) of the curved part (a tube of the constant form; other
    /// forms are left as they are).
    pub fn with_curvature(mut self, curvature: f64) -> Self {
        if let Some(c) = self.precurvature.constant_form_mut() {
            c.curvature = curvature;
        }
        self
    }

    /// Keys the tube to the next tube out at `key_angle` (rad): ψ_i = ψ_{i+1} + key_angle.
    pub fn with_key(mut self, key_angle: f64) -> Self {
        self.key = Some(key_angle);
        self
    }

    /// Sets the precurvature.
    pub fn with_precurvature(mut self, precurvature: Precurvature) -> Self {
        self.precurvature = precurvature;
        self
    }

    /// Sets the diameters (used for the nesting check only).
    pub fn with_diameters(mut self, outer: f64, inner: f64) -> Self {
        self.outer_diameter = Some(outer);
        self.inner_diameter = Some(inner);
        self
    }

    /// Sets the density ρ (kg/m³), used by gravity loads.
    pub fn with_density(mut self, density: f64) -> Self {
        self.density = Some(density);
        self
    }

    /// Cross-section area π(OD² − ID²)/4 (m²), when both diameters are known.
    pub fn area(&self) -> Option<f64> {
        let (od, id) = (self.outer_diameter?, self.inner_diameter?);
        Some(std::f64::consts::PI * (od * od - id * id) / 4.0)
    }

    /// u*(σ) at arc length σ from the proximal end (1/m, material frame).
    pub fn precurvature_at(&self, sigma: f64) -> nalgebra::Vector3<f64> {
        self.precurvature.at(self.length, sigma)
    }

    /// u* of this tube at backbone arc length `s` when it is extended to `extension` (its
    /// material point σ = length − (extension − s)); zero where it is not present.
    pub fn precurvature_on_backbone(&self, extension: f64, s: f64) -> nalgebra::Vector3<f64> {
        let d = extension - s;
        if s < 0.0 || d < 0.0 || d > self.length {
            return nalgebra::Vector3::zeros();
        }
        self.precurvature
            .pieces(self.length)
            .iter()
            .find(|p| d >= p.near && d <= p.far)
            .map_or(nalgebra::Vector3::zeros(), |p| p.at(d))
    }

    /// Checks that every number is finite and in range, and within the bounds of
    /// [`crate::model::limits`] (what no tube can be). `index` is the tube's 0-based index,
    /// used in the error.
    pub fn validate(&self, index: usize) -> Result<(), ModelError> {
        let bad = |key: &str, problem: String| ModelError::Tube {
            index,
            key: key.into(),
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
        self.precurvature
            .validate(self.length)
            .map_err(|(key, problem)| bad(&key, problem))?;
        if let Some(angle) = self.key.filter(|a| !a.is_finite()) {
            return Err(bad(
                "key_angle",
                format!("must be a finite number, got {angle}"),
            ));
        }
        if let Some(rho) = self.density {
            if rho <= 0.0 {
                return Err(bad("density", format!("must be positive, got {rho}")));
            }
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
        crate::model::limits::check_tube(self, index)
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
    /// `density` ρ (kg/m³), optional; needed with `[loads].gravity`.
    Density,
}

impl TubeField {
    /// Every field, in the order of the file format.
    pub const ALL: [TubeField; 9] = [
        TubeField::Length,
        TubeField::CurvedLength,
        TubeField::Curvature,
        TubeField::Torsion,
        TubeField::BendingStiffness,
        TubeField::TorsionalStiffness,
        TubeField::OuterDiameter,
        TubeField::InnerDiameter,
        TubeField::Density,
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
            TubeField::Density => "density",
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
            TubeField::Density => "kg/m³",
        }
    }

    /// The value in `t` (`None` for a diameter or density that is not known, and for the
    /// constant form's keys on a tube whose precurvature is given in another form).
    pub fn get(self, t: &Tube) -> Option<f64> {
        let constant = t.precurvature.constant_form();
        match self {
            TubeField::Length => Some(t.length),
            TubeField::CurvedLength => constant.map(|c| c.curved_length),
            TubeField::Curvature => constant.map(|c| c.curvature),
            TubeField::Torsion => constant.map(|c| c.torsion),
            TubeField::BendingStiffness => Some(t.bending_stiffness),
            TubeField::TorsionalStiffness => Some(t.torsional_stiffness),
            TubeField::OuterDiameter => t.outer_diameter,
            TubeField::InnerDiameter => t.inner_diameter,
            TubeField::Density => t.density,
        }
    }

    /// Sets the value in `t`; `false` (nothing set) for a constant form's key on a tube
    /// whose precurvature is given in another form. Setting the `length` of a tube of the
    /// constant form precurved over its whole length (the file format's default) keeps it
    /// so: its `curved_length` follows.
    pub fn set(self, t: &mut Tube, value: f64) -> bool {
        let length = t.length;
        let constant = t.precurvature.constant_form_mut();
        match (self, constant) {
            (TubeField::CurvedLength, Some(c)) => c.curved_length = value,
            (TubeField::Curvature, Some(c)) => c.curvature = value,
            (TubeField::Torsion, Some(c)) => c.torsion = value,
            (TubeField::CurvedLength | TubeField::Curvature | TubeField::Torsion, None) => {
                return false
            }
            (TubeField::Length, constant) => {
                if let Some(c) = constant.filter(|c| c.curved_length == length) {
                    c.curved_length = value;
                }
                t.length = value
            }
            (TubeField::BendingStiffness, _) => t.bending_stiffness = value,
            (TubeField::TorsionalStiffness, _) => t.torsional_stiffness = value,
            (TubeField::OuterDiameter, _) => t.outer_diameter = Some(value),
            (TubeField::InnerDiameter, _) => t.inner_diameter = Some(value),
            (TubeField::Density, _) => t.density = Some(value),
        }
        true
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
            TubeField::Density.key(),
        ]);
        keys.extend(["segments", "profile", "keyed", "key_angle"]);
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
