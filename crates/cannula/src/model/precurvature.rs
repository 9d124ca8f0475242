//! A tube's precurvature u*(σ) = [u*_x, u*_y, u*_z] (1/m) in its material frame, as one value
//! with methods: every model, analysis and file reader asks it, and nothing outside `model/`
//! reads the fields of one form.
//!
//! σ is the arc length along the tube from its proximal end (0 … `length`). The forms
//! (docs/tubes.md):
//! - [`Precurvature::Constant`]: straight, then the distal `curved_length` with the constant
//!   u* = [κ, 0, τ] (τ = 0 a circular arc, τ ≠ 0 a helix);
//! - [`Precurvature::Segments`]: piecewise constant u*, proximal first (`[[tubes.segments]]`);
//! - [`Precurvature::Profile`]: samples of u* at increasing σ from 0 to the length, linear in
//!   between (`[tubes.profile]`, e.g. a measured tube).
//!
//! Every form is given to the models as [`Piece`]s located by their distance from the tube's
//! distal end, so that a tube at extension e has a piece's ends at s = e − distance exactly.

use nalgebra::Vector3;

/// Segment lengths must add up to the tube's length within this (m).
pub const LENGTH_TOLERANCE: f64 = 1e-12;

/// The constant form of a tube's precurvature: a straight proximal part, then the distal
/// `curved_length` with u* = [κ, 0, τ].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantCurvature {
    /// Length of the distal precurved part (m), `0 ≤ curved_length ≤ length`.
    pub curved_length: f64,
    /// Precurvature κ of the curved part (1/m).
    pub curvature: f64,
    /// Precurved torsion τ of the curved part (1/m); 0 is a circular arc, non-zero a helix.
    pub torsion: f64,
}

/// One piece of constant u* of a [`Precurvature::Segments`] tube, proximal first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Its length along the tube (m), positive.
    pub length: f64,
    /// u* = [u*_x, u*_y, u*_z] on it (1/m, material frame).
    pub precurvature: Vector3<f64>,
}

/// A sampled precurvature: u* at arc lengths σ from the proximal end, linear in between.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// σ of each sample (m): strictly increasing, from 0 to the tube's length.
    pub arc_length: Vec<f64>,
    /// u* at each sample (1/m, material frame).
    pub precurvature: Vec<Vector3<f64>>,
}

/// One piece of a precurvature, located by its distance from the tube's distal end: u* runs
/// linearly from `u_near` at the distal end of the piece (distance `near`) to `u_far` at its
/// proximal end (distance `far`); equal for a piece of constant u*.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Distance of the piece's distal end from the tube's distal end (m).
    pub near: f64,
    /// Distance of the piece's proximal end from the tube's distal end (m), `> near`.
    pub far: f64,
    /// u* at the distal end of the piece (1/m, material frame).
    pub u_near: Vector3<f64>,
    /// u* at the proximal end of the piece (1/m, material frame).
    pub u_far: Vector3<f64>,
}

impl Piece {
    /// A piece of constant u*.
    fn constant(near: f64, far: f64, u: Vector3<f64>) -> Piece {
        Piece {
            near,
            far,
            u_near: u,
            u_far: u,
        }
    }

    /// Whether u* is constant on the piece.
    pub fn is_constant(&self) -> bool {
        self.u_near == self.u_far
    }

    /// u* at distance `d` from the tube's distal end (clamped to the piece).
    pub fn at(&self, d: f64) -> Vector3<f64> {
        if self.is_constant() {
            return self.u_near;
        }
        let t = ((d - self.near) / (self.far - self.near)).clamp(0.0, 1.0);
        self.u_near + (self.u_far - self.u_near) * t
    }

    /// du*/dd, the rate of change of u* with the distance from the distal end (1/m²).
    pub fn slope(&self) -> Vector3<f64> {
        if self.is_constant() {
            return Vector3::zeros();
        }
        (self.u_far - self.u_near) / (self.far - self.near)
    }
}

/// A tube's precurvature, in one of the forms of the file format.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Precurvature {
    /// Straight, then the distal `curved_length` with u* = [κ, 0, τ].
    Constant(ConstantCurvature),
    /// Piecewise constant u*, proximal first.
    Segments(Vec<Segment>),
    /// Samples along the tube, linear in between.
    Profile(Profile),
}

impl Precurvature {
    /// The constant form precurved over its distal `curved_length` with curvature κ and
    /// torsion τ.
    pub fn constant(curved_length: f64, curvature: f64, torsion: f64) -> Self {
        Precurvature::Constant(ConstantCurvature {
            curved_length,
            curvature,
            torsion,
        })
    }

    /// The key the form is given with in files: `curvature`, `segments`, `profile`.
    pub fn key(&self) -> &'static str {
        match self {
            Precurvature::Constant(_) => "curvature",
            Precurvature::Segments(_) => "segments",
            Precurvature::Profile(_) => "profile",
        }
    }

    /// The constant form, when the precurvature is given in it: the shape of the paper's
    /// exact-FTL families (circular arcs and helices, Sec. V.D), of eq. 13's λ and of
    /// `design`'s closed forms. `None` for a precurvature given in another form (see
    /// [`Precurvature::uniform_distal`] for the shape of any form).
    pub fn constant_form(&self) -> Option<ConstantCurvature> {
        match self {
            Precurvature::Constant(c) => Some(*c),
            _ => None,
        }
    }

    /// The constant form's values to change in place (a sweep, a scaled problem), when the
    /// precurvature is given in that form.
    pub fn constant_form_mut(&mut self) -> Option<&mut ConstantCurvature> {
        match self {
            Precurvature::Constant(c) => Some(c),
            _ => None,
        }
    }

    /// The precurvature as the constant form's shape, whatever form it is given in: a
    /// straight proximal part (u* = 0) then one distal piece of constant u* = [κ, 0, τ]
    /// (u*_y zero), or straight throughout. `None` for any other shape.
    pub fn uniform_distal(&self, length: f64) -> Option<ConstantCurvature> {
        if let Some(c) = self.constant_form() {
            return Some(c);
        }
        let pieces = self.pieces(length);
        let zero = |u: &Vector3<f64>| *u == Vector3::zeros();
        let straight = |p: &Piece| p.is_constant() && zero(&p.u_near);
        let curved = pieces.iter().take_while(|p| !straight(p)).count();
        let rest_straight = pieces[curved..].iter().all(straight);
        match curved {
            0 if rest_straight => Some(ConstantCurvature {
                curved_length: 0.0,
                curvature: 0.0,
                torsion: 0.0,
            }),
            1 if rest_straight && pieces[0].is_constant() && pieces[0].u_near.y == 0.0 => {
                Some(ConstantCurvature {
                    curved_length: pieces[0].far,
                    curvature: pieces[0].u_near.x,
                    torsion: pieces[0].u_near.z,
                })
            }
            _ => None,
        }
    }

    /// The pieces, distal first, covering the tube's whole `length` without gap (zero-length
    /// pieces left out); the last one ends at `length` exactly.
    pub fn pieces(&self, length: f64) -> Vec<Piece> {
        match self {
            Precurvature::Constant(c) => {
                let mut out = Vec::with_capacity(2);
                if c.curved_length > 0.0 {
                    let u = Vector3::new(c.curvature, 0.0, c.torsion);
                    out.push(Piece::constant(0.0, c.curved_length, u));
                }
                if c.curved_length < length {
                    out.push(Piece::constant(c.curved_length, length, Vector3::zeros()));
                }
                out
            }
            Precurvature::Segments(segments) => {
                let mut out = Vec::with_capacity(segments.len());
                let mut near = 0.0;
                for (k, seg) in segments.iter().enumerate().rev() {
                    let far = if k == 0 { length } else { near + seg.length };
                    if far > near {
                        out.push(Piece::constant(near, far, seg.precurvature));
                    }
                    near = far;
                }
                out
            }
            Precurvature::Profile(p) => {
                let k = p.arc_length.len();
                let mut out = Vec::with_capacity(k.saturating_sub(1));
                for i in (0..k.saturating_sub(1)).rev() {
                    let near = if i + 2 == k {
                        0.0
                    } else {
                        length - p.arc_length[i + 1]
                    };
                    let far = if i == 0 {
                        length
                    } else {
                        length - p.arc_length[i]
                    };
                    if far > near {
                        out.push(Piece {
                            near,
                            far,
                            u_near: p.precurvature[i + 1],
                            u_far: p.precurvature[i],
                        });
                    }
                }
                out
            }
        }
    }

    /// u*(σ) at arc length σ from the proximal end of a tube of `length` (at a break
    /// between pieces, the distal piece's value).
    pub fn at(&self, length: f64, sigma: f64) -> Vector3<f64> {
        let d = length - sigma;
        self.pieces(length)
            .iter()
            .find(|p| d >= p.near && d <= p.far)
            .map_or(Vector3::zeros(), |p| p.at(d))
    }

    /// Every u* value the precurvature takes at a piece's end.
    fn values(&self) -> Vec<Vector3<f64>> {
        match self {
            Precurvature::Constant(c) => vec![Vector3::new(c.curvature, 0.0, c.torsion)],
            Precurvature::Segments(s) => s.iter().map(|s| s.precurvature).collect(),
            Precurvature::Profile(p) => p.precurvature.clone(),
        }
    }

    /// Whether u* is zero along the whole tube.
    pub fn is_straight(&self) -> bool {
        match self {
            Precurvature::Constant(c) => {
                c.curved_length == 0.0 || (c.curvature == 0.0 && c.torsion == 0.0)
            }
            _ => self.values().iter().all(|u| *u == Vector3::zeros()),
        }
    }

    /// Whether the tube bends (some u*_x or u*_y is not zero): the tubes the exact-FTL
    /// conditions and eq. 13 are about.
    pub fn is_curved(&self) -> bool {
        match self {
            Precurvature::Constant(c) => c.curvature != 0.0,
            _ => self.values().iter().any(|u| u.x != 0.0 || u.y != 0.0),
        }
    }

    /// Whether u* is constant over the tube's precurved part and planar (u*_y = 0): the
    /// constant form, or segments of that shape.
    pub fn is_constant_form(&self, length: f64) -> bool {
        self.uniform_distal(length).is_some()
    }

    /// The largest precurvature |[u*_x, u*_y]| over the tube (1/m).
    pub fn max_curvature(&self) -> f64 {
        match self {
            Precurvature::Constant(c) => c.curvature.abs(),
            _ => self
                .values()
                .iter()
                .map(|u| u.x.hypot(u.y))
                .fold(0.0, f64::max),
        }
    }

    /// The largest |u*_z| over the tube (1/m).
    pub fn max_torsion(&self) -> f64 {
        match self {
            Precurvature::Constant(c) => c.torsion.abs(),
            _ => self.values().iter().map(|u| u.z.abs()).fold(0.0, f64::max),
        }
    }

    /// Length of the tube's part where u* is not zero (m), for the turn limits of
    /// docs/limits.md.
    pub fn curved_length(&self, length: f64) -> f64 {
        match self {
            Precurvature::Constant(c) => c.curved_length.min(length),
            _ => self
                .pieces(length)
                .iter()
                .filter(|p| p.u_near != Vector3::zeros() || p.u_far != Vector3::zeros())
                .map(|p| p.far - p.near)
                .sum(),
        }
    }

    /// ∫ u*_z dσ over the part of a tube of `length` held behind s = 0 at `extension` (rad):
    /// the twist of a held transmission under `actuator_rotation` (docs/file-format.md,
    /// "Joint values"); for the constant form τ·max(0, curved_length − e).
    pub fn held_twist(&self, length: f64, extension: f64) -> f64 {
        match self {
            Precurvature::Constant(c) => c.torsion * (c.curved_length - extension).max(0.0),
            _ => {
                // The held part is at distances [e, length] from the distal end.
                let lo = extension.max(0.0);
                self.pieces(length)
                    .iter()
                    .filter(|p| p.far > lo)
                    .map(|p| {
                        let a = p.near.max(lo);
                        0.5 * (p.at(a).z + p.at(p.far).z) * (p.far - a)
                    })
                    .sum()
            }
        }
    }

    /// The precurvature with its bending part [u*_x, u*_y] scaled by `factor` (u*_z kept).
    pub fn scale_bending(&mut self, factor: f64) {
        let scale = |u: &mut Vector3<f64>| {
            u.x *= factor;
            u.y *= factor;
        };
        match self {
            Precurvature::Constant(c) => c.curvature *= factor,
            Precurvature::Segments(s) => s.iter_mut().for_each(|s| scale(&mut s.precurvature)),
            Precurvature::Profile(p) => p.precurvature.iter_mut().for_each(scale),
        }
    }

    /// Checks that every number is finite and the pieces fit a tube of `length`: `Err((key,
    /// problem))` naming the tube's key (`segments[2].length`, `profile.arc_length[3]`).
    pub fn validate(&self, length: f64) -> Result<(), (String, String)> {
        match self {
            Precurvature::Constant(c) => validate_constant(c, length),
            Precurvature::Segments(s) => validate_segments(s, length),
            Precurvature::Profile(p) => validate_profile(p, length),
        }
    }
}

fn finite3(key: String, u: &Vector3<f64>) -> Result<(), (String, String)> {
    match u.iter().position(|x| !x.is_finite()) {
        Some(i) => Err((
            format!("{key}[{}]", i + 1),
            format!("must be a finite number, got {}", u[i]),
        )),
        None => Ok(()),
    }
}

fn validate_constant(c: &ConstantCurvature, length: f64) -> Result<(), (String, String)> {
    for (key, v) in [
        ("curved_length", c.curved_length),
        ("curvature", c.curvature),
        ("torsion", c.torsion),
    ] {
        if !v.is_finite() {
            return Err((key.into(), format!("must be a finite number, got {v}")));
        }
    }
    if c.curved_length < 0.0 {
        return Err((
            "curved_length".into(),
            format!("must not be negative, got {}", c.curved_length),
        ));
    }
    if c.curved_length > length {
        return Err((
            "curved_length".into(),
            format!(
                "{} is longer than the tube's length {length}",
                c.curved_length
            ),
        ));
    }
    Ok(())
}

fn validate_segments(segments: &[Segment], length: f64) -> Result<(), (String, String)> {
    if segments.is_empty() {
        return Err(("segments".into(), "must have at least one segment".into()));
    }
    let mut total = 0.0;
    for (i, s) in segments.iter().enumerate() {
        let key = format!("segments[{}]", i + 1);
        if !(s.length.is_finite() && s.length > 0.0) {
            return Err((
                format!("{key}.length"),
                format!("must be a positive length, got {}", s.length),
            ));
        }
        finite3(format!("{key}.precurvature"), &s.precurvature)?;
        total += s.length;
    }
    if (total - length).abs() > LENGTH_TOLERANCE {
        return Err((
            "segments".into(),
            format!(
                "the segments' lengths add up to {total} m, not to the tube's length {length} m"
            ),
        ));
    }
    Ok(())
}

fn validate_profile(p: &Profile, length: f64) -> Result<(), (String, String)> {
    let k = p.arc_length.len();
    if k < 2 {
        return Err((
            "profile.arc_length".into(),
            format!("needs at least 2 samples (the tube's two ends), got {k}"),
        ));
    }
    if p.precurvature.len() != k {
        return Err((
            "profile.precurvature".into(),
            format!(
                "has {} rows but `arc_length` has {k} samples",
                p.precurvature.len()
            ),
        ));
    }
    for (i, &s) in p.arc_length.iter().enumerate() {
        let key = format!("profile.arc_length[{}]", i + 1);
        if !s.is_finite() {
            return Err((key, format!("must be a finite number, got {s}")));
        }
        if i > 0 && s <= p.arc_length[i - 1] {
            return Err((
                key,
                format!(
                    "{s} does not come after the previous sample's {} (strictly increasing)",
                    p.arc_length[i - 1]
                ),
            ));
        }
    }
    if p.arc_length[0] != 0.0 {
        return Err((
            "profile.arc_length[1]".into(),
            format!(
                "the first sample must be at σ = 0 (the proximal end), got {}",
                p.arc_length[0]
            ),
        ));
    }
    if (p.arc_length[k - 1] - length).abs() > LENGTH_TOLERANCE {
        return Err((
            format!("profile.arc_length[{k}]"),
            format!(
                "the last sample must be at the tube's length {length}, got {}",
                p.arc_length[k - 1]
            ),
        ));
    }
    for (i, u) in p.precurvature.iter().enumerate() {
        finite3(format!("profile.precurvature[{}]", i + 1), u)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_form_pieces_cover_the_tube() {
        let p = Precurvature::constant(0.1, 12.0, 3.0);
        let pieces = p.pieces(0.3);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0].u_near, Vector3::new(12.0, 0.0, 3.0));
        assert_eq!((pieces[0].near, pieces[0].far), (0.0, 0.1));
        assert_eq!((pieces[1].near, pieces[1].far), (0.1, 0.3));
        assert_eq!(p.at(0.3, 0.25), Vector3::new(12.0, 0.0, 3.0));
        assert_eq!(p.at(0.3, 0.1), Vector3::zeros());
        assert!(p.is_curved() && !p.is_straight());
        // Over its whole length: one piece.
        assert_eq!(Precurvature::constant(0.3, 12.0, 0.0).pieces(0.3).len(), 1);
        assert!(Precurvature::constant(0.0, 12.0, 0.0).is_straight());
    }

    #[test]
    fn held_twist_of_a_helix() {
        // Distal 0.1 m helical, extended 0.05 m: 0.05 m of helix held behind s = 0.
        let p = Precurvature::constant(0.1, 12.0, 4.0);
        assert!((p.held_twist(0.3, 0.05) - 4.0 * 0.05).abs() < 1e-15);
        assert_eq!(p.held_twist(0.3, 0.2), 0.0);
        // The same tube as segments: the same twist.
        let s = Precurvature::Segments(vec![
            Segment {
                length: 0.2,
                precurvature: Vector3::zeros(),
            },
            Segment {
                length: 0.1,
                precurvature: Vector3::new(12.0, 0.0, 4.0),
            },
        ]);
        assert!((s.held_twist(0.3, 0.05) - 4.0 * 0.05).abs() < 1e-15);
        assert_eq!(s.uniform_distal(0.3), p.constant_form());
    }

    #[test]
    fn segments_and_profiles_give_distal_first_pieces() {
        let s = Precurvature::Segments(vec![
            Segment {
                length: 0.2,
                precurvature: Vector3::zeros(),
            },
            Segment {
                length: 0.06,
                precurvature: Vector3::new(10.0, 0.0, 0.0),
            },
            Segment {
                length: 0.04,
                precurvature: Vector3::new(3.0, -8.0, 20.0),
            },
        ]);
        let pieces = s.pieces(0.3);
        assert_eq!(pieces.len(), 3);
        assert_eq!((pieces[0].near, pieces[0].far), (0.0, 0.04));
        assert_eq!(pieces[2].far, 0.3);
        assert!(s.validate(0.3).is_ok());
        assert!(s.uniform_distal(0.3).is_none());
        let p = Precurvature::Profile(Profile {
            arc_length: vec![0.0, 0.28, 0.34, 0.40],
            precurvature: vec![
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::new(8.0, 0.0, 0.0),
                Vector3::new(20.0, 3.0, 0.0),
            ],
        });
        assert!(p.validate(0.4).is_ok());
        let pieces = p.pieces(0.4);
        assert_eq!(pieces.len(), 3);
        assert_eq!(pieces[0].near, 0.0);
        assert_eq!(pieces[0].u_near, Vector3::new(20.0, 3.0, 0.0));
        // Halfway between σ = 0.34 and 0.40: the mean of the two samples.
        let mid = p.at(0.4, 0.37);
        assert!((mid - Vector3::new(14.0, 1.5, 0.0)).norm() < 1e-12);
        assert_eq!(pieces[2].far, 0.4);
    }

    #[test]
    fn bad_forms_name_their_key() {
        let short = Precurvature::Segments(vec![Segment {
            length: 0.2,
            precurvature: Vector3::zeros(),
        }]);
        assert_eq!(short.validate(0.3).unwrap_err().0, "segments");
        let back = Precurvature::Profile(Profile {
            arc_length: vec![0.0, 0.2, 0.1, 0.3],
            precurvature: vec![Vector3::zeros(); 4],
        });
        assert_eq!(back.validate(0.3).unwrap_err().0, "profile.arc_length[3]");
        let rows = Precurvature::Profile(Profile {
            arc_length: vec![0.0, 0.3],
            precurvature: vec![Vector3::zeros()],
        });
        assert_eq!(rows.validate(0.3).unwrap_err().0, "profile.precurvature");
    }
}
