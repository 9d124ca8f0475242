//! A tube's precurvature u*(σ) = [u*_x, u*_y, u*_z] (1/m) in its material frame, as one value
//! with methods: every model, analysis and file reader asks it, and nothing outside `model/`
//! reads the fields of one form.
//!
//! σ is the arc length along the tube from its proximal end (0 … `length`). The forms:
//! - [`Precurvature::Constant`]: straight, then the distal `curved_length` with the constant
//!   u* = [κ, 0, τ] (CONVENTIONS "A tube": τ = 0 a circular arc, τ ≠ 0 a helix).

use nalgebra::Vector3;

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

/// One piece of a precurvature, located by its distance from the tube's distal end (so that
/// its place on the backbone of a tube at extension e is s = e − distance, exactly): u* is
/// constant on it, `u` (1/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Distance of the piece's distal end from the tube's distal end (m).
    pub near: f64,
    /// Distance of the piece's proximal end from the tube's distal end (m), `> near`.
    pub far: f64,
    /// u* on the piece (1/m, material frame).
    pub u: Vector3<f64>,
}

/// A tube's precurvature, in one of the forms of the file format.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Precurvature {
    /// Straight, then the distal `curved_length` with u* = [κ, 0, τ].
    Constant(ConstantCurvature),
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

    /// The constant form, when the precurvature is (a straight part, then one piece of
    /// constant u* = [κ, 0, τ]): the shape of the paper's exact-FTL families (circular arcs
    /// and helices, Sec. V.D), of eq. 13's λ and of `design`'s closed forms. `None` for a
    /// precurvature of another shape.
    pub fn constant_form(&self) -> Option<ConstantCurvature> {
        match self {
            Precurvature::Constant(c) => Some(*c),
        }
    }

    /// The constant form's values to change in place (a sweep, a scaled problem), when the
    /// precurvature is given in that form.
    pub fn constant_form_mut(&mut self) -> Option<&mut ConstantCurvature> {
        match self {
            Precurvature::Constant(c) => Some(c),
        }
    }

    /// The pieces of constant u*, distal first, covering the tube's whole `length`
    /// (zero-length pieces left out).
    pub fn pieces(&self, length: f64) -> Vec<Piece> {
        match self {
            Precurvature::Constant(c) => {
                let mut out = Vec::with_capacity(2);
                if c.curved_length > 0.0 {
                    out.push(Piece {
                        near: 0.0,
                        far: c.curved_length,
                        u: Vector3::new(c.curvature, 0.0, c.torsion),
                    });
                }
                if c.curved_length < length {
                    out.push(Piece {
                        near: c.curved_length,
                        far: length,
                        u: Vector3::zeros(),
                    });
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
            .map_or(Vector3::zeros(), |p| p.u)
    }

    /// Whether u* is zero along the whole tube.
    pub fn is_straight(&self) -> bool {
        match self {
            Precurvature::Constant(c) => {
                c.curved_length == 0.0 || (c.curvature == 0.0 && c.torsion == 0.0)
            }
        }
    }

    /// Whether the tube bends (some u*_x or u*_y is not zero over a piece of positive
    /// length): the tubes the exact-FTL conditions and eq. 13 are about.
    pub fn is_curved(&self) -> bool {
        match self {
            Precurvature::Constant(c) => c.curvature != 0.0,
        }
    }

    /// The largest precurvature |[u*_x, u*_y]| over the tube (1/m).
    pub fn max_curvature(&self) -> f64 {
        match self {
            Precurvature::Constant(c) => c.curvature.abs(),
        }
    }

    /// The largest |u*_z| over the tube (1/m).
    pub fn max_torsion(&self) -> f64 {
        match self {
            Precurvature::Constant(c) => c.torsion.abs(),
        }
    }

    /// Length of the tube's part where u* is not zero (m), for the turn limits of
    /// docs/limits.md.
    pub fn curved_length(&self, length: f64) -> f64 {
        match self {
            Precurvature::Constant(c) => c.curved_length.min(length),
        }
    }

    /// ∫ u*_z dσ over the part of the tube held behind s = 0 at `extension` (rad): the twist
    /// of a held transmission under `actuator_rotation` (CONVENTIONS, "Joint values"); for
    /// the constant form τ·max(0, curved_length − e).
    pub fn held_twist(&self, extension: f64) -> f64 {
        match self {
            Precurvature::Constant(c) => c.torsion * (c.curved_length - extension).max(0.0),
        }
    }

    /// The precurvature with its bending part [u*_x, u*_y] scaled by `factor` (u*_z kept).
    pub fn scale_bending(&mut self, factor: f64) {
        match self {
            Precurvature::Constant(c) => c.curvature *= factor,
        }
    }

    /// Checks that every number is finite and the pieces fit a tube of `length`: `Err((key,
    /// problem))` naming the tube's key.
    pub fn validate(&self, length: f64) -> Result<(), (&'static str, String)> {
        match self {
            Precurvature::Constant(c) => {
                for (key, v) in [
                    ("curved_length", c.curved_length),
                    ("curvature", c.curvature),
                    ("torsion", c.torsion),
                ] {
                    if !v.is_finite() {
                        return Err((key, format!("must be a finite number, got {v}")));
                    }
                }
                if c.curved_length < 0.0 {
                    return Err((
                        "curved_length",
                        format!("must not be negative, got {}", c.curved_length),
                    ));
                }
                if c.curved_length > length {
                    return Err((
                        "curved_length",
                        format!(
                            "{} is longer than the tube's length {length}",
                            c.curved_length
                        ),
                    ));
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_form_pieces_cover_the_tube() {
        let p = Precurvature::constant(0.1, 12.0, 3.0);
        let pieces = p.pieces(0.3);
        assert_eq!(pieces.len(), 2);
        assert_eq!(pieces[0].u, Vector3::new(12.0, 0.0, 3.0));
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
        assert!((p.held_twist(0.05) - 4.0 * 0.05).abs() < 1e-15);
        assert_eq!(p.held_twist(0.2), 0.0);
    }
}
