//! The ways a deployment can break the exact follow-the-leader conditions (Sec. IV–V), as
//! typed values; their `Display` is the sentence `cannula ftl` prints.

use std::f64::consts::PI;
use std::fmt;

/// A tube named in a verdict: its 0-based index and its label, if it has one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TubeRef {
    /// 0-based index, innermost first (printed 1-based).
    pub index: usize,
    /// The tube's `name`, if given.
    pub name: Option<String>,
}

impl fmt::Display for TubeRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.name {
            Some(n) => write!(f, "{} (\"{n}\")", self.index + 1),
            None => write!(f, "{}", self.index + 1),
        }
    }
}

/// One broken exact-FTL condition. Steps are 1-based (step k ends at t_k = k/steps); a
/// condition broken on the deployment's path between two shapes is reported at the first
/// step after it starts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Violation {
    /// Two precurved tubes of unequal torsion (Sec. V.B).
    UnequalTorsion {
        /// The first precurved tube.
        a: TubeRef,
        /// The other one.
        b: TubeRef,
        /// τ of `a` (1/m).
        torsion_a: f64,
        /// τ of `b` (1/m).
        torsion_b: f64,
    },
    /// Two precurved tubes of equal torsion whose curvatures are not in one plane:
    /// ψ_b(0) − ψ_a(0) is not a multiple of π where they first overlap (Sec. V.D).
    NotCoplanar {
        /// The first tube.
        a: TubeRef,
        /// The other one.
        b: TubeRef,
        /// ψ_b(0) − ψ_a(0) (rad).
        angle: f64,
        /// Whether the tubes are helices (else circular).
        helical: bool,
    },
    /// A tube is pulled back (Sec. V.E: every tube advances or stays).
    Retracted {
        /// The tube.
        tube: TubeRef,
        /// The step where it shows.
        step: usize,
        /// t_k of that step.
        t: f64,
    },
    /// A tube comes out at s = 0 while the robot is already longer than zero: it appears
    /// behind the tip (Sec. V.E: a tube behind the tip must have stopped).
    AppearsBehindTip {
        /// The tube.
        tube: TubeRef,
        /// The step where it shows.
        step: usize,
        /// The path time at which it comes out.
        t: f64,
        /// The robot's length L then (m).
        robot_length: f64,
    },
    /// A present tube moves while its tip is behind the robot's tip (Sec. V.E).
    MovesBehindTip {
        /// The tube.
        tube: TubeRef,
        /// The step where it shows.
        step: usize,
        /// t_k of that step.
        t: f64,
        /// How far its tip is behind the robot's tip (m).
        behind: f64,
    },
    /// Tubes at the tip advance by different lengths (Sec. V.E).
    UnequalAdvance {
        /// The first moving tube.
        a: TubeRef,
        /// One that moves by another length.
        b: TubeRef,
        /// The step where it shows.
        step: usize,
    },
    /// A straight-then-curved tube advances with its transition inside [0, L] (Sec. V.E).
    TransitionEnters {
        /// The tube.
        tube: TubeRef,
        /// The step where it shows.
        step: usize,
        /// Arc length of the transition at that step (m).
        s: f64,
    },
    /// A moving tube whose exposed precurvature varies along it (a sampled profile): the
    /// curvature at a given s changes as it advances (Sec. IV, u̇* ≠ 0 in eq. 10).
    PrecurvatureVaries {
        /// The tube.
        tube: TubeRef,
        /// The step where it shows.
        step: usize,
    },
    /// A keyed chain holding a precurved tube coupled to a precurved tube outside it: not one
    /// of the cases of Sec. V–VI, so exact follow-the-leader is not established.
    KeyedCoupled {
        /// A precurved tube of a keyed chain.
        keyed: TubeRef,
        /// A precurved tube outside that chain.
        other: TubeRef,
    },
    /// A precurved tube's base angle ψ_i(0) changes (Sec. V.E).
    BaseAngleChanges {
        /// The tube.
        tube: TubeRef,
        /// The largest change (rad).
        change: f64,
        /// Its torsion τ_i (1/m), for the hint on the actuator turn a helix needs.
        torsion: f64,
    },
    /// Two opposed tubes with λ ≥ π²/4 (eq. 13, Sec. V.C): the configuration can snap.
    Bifurcation {
        /// λ of eq. 13 over the largest overlapped precurved length.
        lambda: f64,
    },
    /// Opposed tubes (N > 2) whose shooting Jacobian's determinant changes sign.
    LosesStability,
}

/// Angle between the curvature directions of two tubes, in degrees in [0, 180], for reading.
fn apart(delta: f64) -> String {
    let d = delta.cos().clamp(-1.0, 1.0).acos().to_degrees();
    let whole = format!("{d:.0}");
    if whole == "0" || whole == "180" {
        format!("{d:.4}°")
    } else {
        format!("{whole}°")
    }
}

fn torsion_problem(torsion_a: f64, torsion_b: f64) -> String {
    if torsion_a == 0.0 || torsion_b == 0.0 {
        "one is circular and the other helical".to_string()
    } else {
        format!("they are helices of unequal torsion ({torsion_a} and {torsion_b} 1/m)")
    }
}

fn actuator_hint(torsion: f64) -> String {
    if torsion != 0.0 {
        format!("; a helical tube's actuator must turn by τ = {torsion} rad per metre of insertion to hold it")
    } else {
        String::new()
    }
}

impl Violation {
    fn write_sequence(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const NOT: &str = "cannot follow the leader";
        match self {
            Violation::Retracted { tube, step, t } => write!(
                f,
                "{NOT}: tube {tube} is retracted at step {step} (t = {t:.4}); every tube must advance or stay"
            ),
            Violation::AppearsBehindTip { tube, step, t, robot_length } => write!(
                f,
                "{NOT}: tube {tube} comes out at s = 0 at t = {t:.4} (step {step}) while the robot is already {:.1} mm long, so it appears behind the tip; a tube may only come out with the tip, and once a tube is behind the tip it must stay (Sec. V.E)",
                robot_length * 1e3
            ),
            Violation::MovesBehindTip { tube, step, t, behind } => write!(
                f,
                "{NOT}: tube {tube} moves at step {step} (t = {t:.4}) while its tip is inside the robot, {:.1} mm behind the tip; once a tube has stopped behind the tip it must stay (Sec. V.E)",
                behind * 1e3
            ),
            Violation::UnequalAdvance { a, b, step } => write!(
                f,
                "{NOT}: tubes {a} and {b} advance by different lengths at step {step}; tubes at the tip must advance together"
            ),
            Violation::PrecurvatureVaries { tube, step } => write!(
                f,
                "{NOT}: tube {tube} advances at step {step} with a precurvature that varies along its exposed part (a sampled profile), so the curvature at each arc length changes as it moves; only constant precurvature can (Sec. IV, eq. 10)"
            ),
            Violation::TransitionEnters { tube, step, s } => write!(
                f,
                "{NOT}: tube {tube} advances with the start of its precurved part inside the robot (at s = {:.1} mm at step {step}); a step change of precurvature must not enter the exposed length (Sec. V.E)",
                s * 1e3
            ),
            _ => Ok(()),
        }
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const NOT: &str = "cannot follow the leader";
        match self {
            Violation::UnequalTorsion { a, b, torsion_a, torsion_b } => write!(
                f,
                "{NOT}: tubes {a} and {b} are precurved but {}; only equal torsions can (Sec. V.B)",
                torsion_problem(*torsion_a, *torsion_b)
            ),
            Violation::NotCoplanar { a, b, angle, helical } => write!(
                f,
                "{NOT}: tubes {a} and {b} are {} but {} apart; only 0° or 180° can",
                if *helical { "helical with equal torsion" } else { "circular" },
                apart(*angle)
            ),
            Violation::BaseAngleChanges { tube, change, torsion } => write!(
                f,
                "{NOT}: tube {tube}'s angle at s = 0 changes by {:.3}° during the deployment; it must stay fixed{}",
                change.to_degrees(),
                actuator_hint(*torsion)
            ),
            Violation::Bifurcation { lambda } => write!(
                f,
                "{NOT} reliably: the tubes are opposed (180°) and λ = {lambda:.3} is not below π²/4 = {:.3}, so that configuration can snap (Sec. V.C)",
                PI * PI / 4.0
            ),
            Violation::KeyedCoupled { keyed, other } => write!(
                f,
                "not established: tube {keyed} is keyed into a chain and tube {other}, precurved too, is outside it; a keyed chain turns against the other tubes as one, which no case of Sec. V–VI covers"
            ),
            Violation::LosesStability => write!(
                f,
                "{NOT} reliably: some tubes are opposed and the solution loses stability along the deployment (the shooting Jacobian's determinant changes sign)"
            ),
            other => other.write_sequence(f),
        }
    }
}
