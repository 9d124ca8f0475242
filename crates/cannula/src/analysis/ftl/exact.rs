//! The exact follow-the-leader conditions (Sec. IV–V): the constraints of eq. 10 along a
//! deployment, the tube-set cases of Sec. V.D and the deployment sequence of Sec. V.E.
//!
//! The verdict is judged from these conditions, not from the error metric E:
//!
//! 1. **Sequence (Sec. V.E).** Judged on the deployment's path (its waypoints, joined by
//!    straight legs), not on the sampled steps, so that nothing between two steps is missed.
//!    No tube retracts; the tubes that move are exactly tubes whose tips are at the robot's
//!    tip, and they move together by the same length (so all tubes advance overlapped, then
//!    stop one after another, and a tube that has stopped never moves again); a tube comes
//!    out at s = 0 only while the robot has zero length (else it appears behind the tip); no
//!    step change of precurvature moves inside the exposed length [0, L] (a straight-then-
//!    curved tube advancing with its transition beyond s = 0); every precurved tube keeps
//!    its base angle ψ_i(0) (with `actuator_rotation` a helical tube's actuator must turn by
//!    τ_i per unit of insertion for that).
//! 2. **Tube set (Sec. V.D, extended to N tubes as in Sec. VI).** At most one precurved tube;
//!    or precurved tubes of equal torsion (all circular, or helices of equal torsion) whose
//!    curvatures lie in one plane, ψ_j(0) − ψ_i(0) = nπ, for every pair that overlaps.
//! 3. **Stability (Sec. V.C).** For two tubes in the opposed (odd n) configuration, λ of eq. 13
//!    over their largest overlapped precurved length on the path must stay below π²/4. For
//!    more tubes the paper gives no criterion; the sign of the shooting Jacobian's
//!    determinant along the deployment is used (it changes where the solution loses
//!    stability).
//!
//! The paper's footnote 2 case — every tube precurved alike (equal curvature, aligned, no
//! straight part exposed), where a tube ending inside the robot may move without changing
//! the curve — relaxes the "only tubes at the tip move" rule.
//!
//! Every broken condition is a [`Violation`]; the verdict lists them in the order above
//! (sequence by time) and its `reason` is the first one's sentence.

use nalgebra::Vector2;
use std::f64::consts::PI;
use std::fmt;

use crate::analysis::ftl::run::DeploymentRun;
use crate::analysis::ftl::violation::{TubeRef, Violation};
use crate::mechanics::Equilibrium;
use crate::model::Tube;
use crate::model::{bifurcation_parameter, Robot, Rotation};
use crate::model::{ConstantCurvature, Deployment, Piece};

/// Lengths (m) closer than this are equal.
const LENGTH_EPS: f64 = 1e-12;
/// Angles (rad) closer than this are equal.
const ANGLE_EPS: f64 = 1e-9;

/// The Sec. V.D case a tube set falls in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ExactCase {
    /// No tube, or one tube, is precurved (Sec. V.D case 1).
    OneCurved,
    /// Circular precurvatures in one plane (case 2); `opposed` for odd n.
    CoplanarCircular {
        /// Whether some pair is opposed (ψ_j − ψ_i an odd multiple of π).
        opposed: bool,
    },
    /// Helices of equal torsion in one plane (case 3); `opposed` for odd n.
    EqualTorsionHelices {
        /// Whether some pair is opposed.
        opposed: bool,
    },
    /// Every precurved tube in one chain of keyed tubes (Sec. VI, "key the tubes together"):
    /// the chain turns as one, so no tube twists against another (ψ̇ = 0 for constant
    /// precurvatures) at any key angles.
    KeyedChain,
}

impl ExactCase {
    /// A stable name, as in `cannula ftl --json`'s `exact.case`.
    pub fn name(self) -> &'static str {
        match self {
            ExactCase::OneCurved => "one_curved",
            ExactCase::CoplanarCircular { opposed: false } => "coplanar_circular_aligned",
            ExactCase::CoplanarCircular { opposed: true } => "coplanar_circular_opposed",
            ExactCase::EqualTorsionHelices { opposed: false } => "equal_torsion_helices_aligned",
            ExactCase::EqualTorsionHelices { opposed: true } => "equal_torsion_helices_opposed",
            ExactCase::KeyedChain => "keyed_chain",
        }
    }

    fn opposed(self) -> bool {
        matches!(
            self,
            ExactCase::CoplanarCircular { opposed: true }
                | ExactCase::EqualTorsionHelices { opposed: true }
        )
    }
}

/// The outcome of the exact-FTL check of a deployment.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactVerdict {
    /// Whether this deployment of this tube set meets the exact-FTL conditions
    /// (`violations` is empty).
    pub possible: bool,
    /// A plain sentence saying why: the first violation's, or what makes it exact.
    pub reason: String,
    /// Every broken condition, tube set first, then the sequence in the order of the path,
    /// then base angles and stability. Empty when `possible`.
    pub violations: Vec<Violation>,
    /// The Sec. V.D case of the tube set, where it is one.
    pub case: Option<ExactCase>,
    /// Largest |eq. 10| along the deployment, divided by Σ E_jI_j: the rate of change of the
    /// bending curvature at fixed arc length not explained by a frame rotation (eq. 6), in
    /// 1/m per unit of deployment time t. Zero (to finite-difference error) for exact FTL.
    pub eq10_residual: f64,
    /// For two tubes, λ of eq. 13 over their largest overlapped precurved length.
    pub bifurcation_parameter: Option<f64>,
    /// π²/4 − λ, where λ applies.
    pub bifurcation_margin: Option<f64>,
}

impl fmt::Display for ExactVerdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.reason)
    }
}

fn tube_ref(robot: &Robot, i: usize) -> TubeRef {
    TubeRef {
        index: i,
        name: robot.tubes()[i].name.clone(),
    }
}

/// What the conditions see of tube `t`: its distal piece of precurvature as the constant
/// form, u* = [κ, 0, τ] turned by φ about the tube's axis (κ = |u*_xy| and φ its direction,
/// [`phase`]; for u*_y = 0, κ = u*_x and φ = 0 exactly), with `curved_length` the length
/// from the tip over which u*_xy keeps that value. The exposed length of a tube that follows
/// the leader never reaches beyond it ([`transitions`]). `curvature` is 0 for a tube whose
/// distal piece is straight.
fn form(t: &Tube) -> ConstantCurvature {
    if let Some(c) = t.precurvature.constant_form() {
        return c;
    }
    let pieces = t.precurvature.pieces(t.length);
    let Some(first) = pieces.first() else {
        return ConstantCurvature {
            curved_length: 0.0,
            curvature: 0.0,
            torsion: 0.0,
        };
    };
    let u = first.u_near;
    let same = |p: &Piece| p.u_near.xy() == u.xy() && p.u_far.xy() == u.xy();
    let end = pieces
        .iter()
        .find(|p| !same(p))
        .map_or(t.length, |p| p.near);
    let kappa = if u.y == 0.0 { u.x } else { u.x.hypot(u.y) };
    ConstantCurvature {
        curved_length: end,
        curvature: kappa,
        torsion: u.z,
    }
}

/// The length from tube `t`'s tip to the proximal end of its bent part (m): where u*_xy ≠ 0
/// anywhere, for the overlap of λ (eq. 13). For the constant form its `curved_length`; for
/// segments and profiles it reaches past pieces of other curvature, and λ then takes the
/// tubes' largest |u*_xy| ([`bifurcation_parameter`]): an upper bound, since eq. 13 holds
/// for constant curvature only.
fn precurved_extent(t: &Tube) -> f64 {
    if let Some(c) = t.precurvature.constant_form() {
        return c.curved_length.min(t.length);
    }
    t.precurvature
        .pieces(t.length)
        .iter()
        .filter(|p| p.u_near.xy() != Vector2::zeros() || p.u_far.xy() != Vector2::zeros())
        .map(|p| p.far)
        .fold(0.0, f64::max)
}

/// The direction φ of tube `t`'s distal precurvature about its axis (0 for u*_y = 0).
fn phase(t: &Tube) -> f64 {
    match t.precurvature.pieces(t.length).first() {
        Some(p) if p.u_near.y != 0.0 => p.u_near.y.atan2(p.u_near.x),
        _ => 0.0,
    }
}

/// u*_xy of tube `t` at extension `e`, at arc length `s`, as (x, y) (0 where absent).
fn u_xy_at(t: &Tube, e: f64, s: f64) -> (f64, f64) {
    let u = t.precurvature_on_backbone(e, s);
    (u.x, u.y)
}

/// Whether tube `t`'s distal piece of precurvature varies along it (a sampled profile).
fn varies_at_tip(t: &Tube) -> bool {
    t.precurvature
        .pieces(t.length)
        .first()
        .is_some_and(|p| !p.is_constant())
}

/// Precurvature of tube `t` at extension `e`, at arc length `s` (0 where straight or absent).
fn kappa_at(t: &Tube, e: f64, s: f64) -> f64 {
    let c = form(t);
    if s <= e && s >= e - c.curved_length {
        c.curvature
    } else {
        0.0
    }
}

/// Checks the exact-FTL conditions of `deployment` of `robot`, using its solved steps `run`
/// for the angles, eq. 10 and stability, and the deployment's path for the sequence.
pub fn exact_conditions(
    robot: &Robot,
    deployment: &Deployment,
    run: &DeploymentRun,
) -> ExactVerdict {
    let curved: Vec<usize> = (0..robot.len())
        .filter(|&i| form(&robot.tubes()[i]).curvature != 0.0)
        .collect();
    let lambda = (robot.len() == 2).then(|| {
        let t = robot.tubes();
        bifurcation_parameter(&t[0], &t[1], largest_overlap(robot, deployment, run))
    });
    let margin = lambda.map(|l| PI * PI / 4.0 - l);
    let (case, mut violations) = tube_set(robot, run, &curved);
    let identical = footnote_two(robot, deployment, case);
    violations.extend(sequence(robot, deployment, &run.times, identical));
    violations.extend(base_angles(robot, deployment, run, &curved));
    if case.is_some_and(ExactCase::opposed) {
        violations.extend(stability(run, lambda));
    }
    let reason = match violations.first() {
        Some(v) => v.to_string(),
        None => success(robot, &curved, case, lambda, margin),
    };
    ExactVerdict {
        possible: violations.is_empty(),
        reason,
        violations,
        case,
        eq10_residual: eq10_residual(robot, run),
        bifurcation_parameter: lambda,
        bifurcation_margin: margin,
    }
}

/// The sentence of an exact deployment.
fn success(
    robot: &Robot,
    curved: &[usize],
    case: Option<ExactCase>,
    lambda: Option<f64>,
    margin: Option<f64>,
) -> String {
    let side = |opposed: bool| if opposed { "opposed" } else { "aligned" };
    let what = match case {
        Some(ExactCase::OneCurved) if curved.is_empty() => "no tube is precurved".to_string(),
        Some(ExactCase::OneCurved) => {
            format!("only tube {} is precurved", tube_ref(robot, curved[0]))
        }
        Some(ExactCase::CoplanarCircular { opposed }) => {
            format!("the circular tubes lie in one plane ({})", side(opposed))
        }
        Some(ExactCase::EqualTorsionHelices { opposed }) => format!(
            "the helices have equal torsion and lie in one plane ({})",
            side(opposed)
        ),
        Some(ExactCase::KeyedChain) => {
            "every precurved tube is keyed into one chain, which turns as one".to_string()
        }
        None => String::new(),
    };
    let stab = match (case, margin) {
        (Some(c), Some(m)) if c.opposed() => {
            format!("; λ = {:.3} is {m:.3} below π²/4", lambda.unwrap_or(0.0))
        }
        _ => String::new(),
    };
    format!("follows the leader exactly: {what} and the deployment keeps the sequence of Sec. V.E{stab}")
}

// ---------------------------------------------------------------------------------------
// Tube set (Sec. V.D).

/// The Sec. V.D case of the precurved tubes `curved`, or why they have none.
fn tube_set(
    robot: &Robot,
    run: &DeploymentRun,
    curved: &[usize],
) -> (Option<ExactCase>, Vec<Violation>) {
    if curved.len() <= 1 {
        return (Some(ExactCase::OneCurved), Vec::new());
    }
    if robot.is_keyed() {
        if let Some(keyed) = keyed_set(robot, curved) {
            return keyed;
        }
    }
    let tubes = robot.tubes();
    let phases: Vec<f64> = tubes.iter().map(phase).collect();
    let tau0 = form(&tubes[curved[0]]).torsion;
    if let Some(&j) = curved[1..]
        .iter()
        .find(|&&j| form(&tubes[j]).torsion != tau0)
    {
        let v = Violation::UnequalTorsion {
            a: tube_ref(robot, curved[0]),
            b: tube_ref(robot, j),
            torsion_a: tau0,
            torsion_b: form(&tubes[j]).torsion,
        };
        return (None, vec![v]);
    }
    let mut opposed = false;
    for (ai, &a) in curved.iter().enumerate() {
        for &b in &curved[ai + 1..] {
            match pair_angle(run, &phases, a, b) {
                Some(Ok(odd)) => opposed |= odd,
                Some(Err(angle)) => {
                    let v = Violation::NotCoplanar {
                        a: tube_ref(robot, a),
                        b: tube_ref(robot, b),
                        angle,
                        helical: tau0 != 0.0,
                    };
                    return (None, vec![v]);
                }
                None => {}
            }
        }
    }
    let case = if tau0 == 0.0 {
        ExactCase::CoplanarCircular { opposed }
    } else {
        ExactCase::EqualTorsionHelices { opposed }
    };
    (Some(case), Vec::new())
}

/// The case of a keyed robot's precurved tubes `curved` (two or more): one chain holds them
/// all ([`ExactCase::KeyedChain`]), or a keyed chain with a precurved tube meets another
/// precurved tube outside it (not one of the cases of Sec. V–VI); `None` when no chain of
/// two or more tubes holds a precurved one (the unkeyed cases apply).
fn keyed_set(robot: &Robot, curved: &[usize]) -> Option<(Option<ExactCase>, Vec<Violation>)> {
    let chains = robot.chains();
    let chain_of = |i: usize| chains.iter().position(|c| c.contains(&i)).unwrap_or(0);
    let first = chain_of(curved[0]);
    if curved.iter().all(|&i| chain_of(i) == first) {
        return Some((Some(ExactCase::KeyedChain), Vec::new()));
    }
    let keyed = curved.iter().find(|&&i| chains[chain_of(i)].len() > 1)?;
    let other = curved
        .iter()
        .find(|&&i| chain_of(i) != chain_of(*keyed))
        .copied()
        .unwrap_or(curved[0]);
    let v = Violation::KeyedCoupled {
        keyed: tube_ref(robot, *keyed),
        other: tube_ref(robot, other),
    };
    Some((None, vec![v]))
}

/// ψ_b(0) − ψ_a(0) where tubes `a` and `b` are first both present: `Ok(odd)` for a
/// multiple nπ (odd n: opposed), `Err(angle)` otherwise; `None` if they never are.
/// That the angles then stay is checked by [`base_angles`].
fn pair_angle(
    run: &DeploymentRun,
    phases: &[f64],
    a: usize,
    b: usize,
) -> Option<Result<bool, f64>> {
    let (pa, pb) = run
        .solutions
        .iter()
        .find_map(|s| Some((s.psi(a, 0.0)?, s.psi(b, 0.0)?)))?;
    let (fa, fb) = (phases[a], phases[b]);
    let delta = (pb + fb) - (pa + fa);
    let turns = delta / PI;
    if (turns - turns.round()).abs() * PI > ANGLE_EPS {
        return Some(Err(delta));
    }
    Some(Ok((turns.round() as i64).rem_euclid(2) == 1))
}

/// Footnote 2: every tube precurved with the same curvature, aligned, and no straight part
/// ever exposed; then a tube inside the robot may move without changing the curve.
fn footnote_two(robot: &Robot, deployment: &Deployment, case: Option<ExactCase>) -> bool {
    let tubes = robot.tubes();
    let aligned = matches!(
        case,
        Some(ExactCase::CoplanarCircular { opposed: false })
            | Some(ExactCase::EqualTorsionHelices { opposed: false })
    );
    let all_curved_alike = tubes.len() >= 2
        && tubes
            .iter()
            .all(|t| form(t).curvature != 0.0 && form(t).curvature == form(&tubes[0]).curvature);
    let never_straight = deployment.waypoints.iter().all(|w| {
        let e = &w.configuration.extension;
        tubes
            .iter()
            .zip(e)
            .all(|(t, &e)| e - form(t).curved_length <= LENGTH_EPS)
    });
    aligned && all_curved_alike && never_straight
}

// ---------------------------------------------------------------------------------------
// Sequence (Sec. V.E), on the path.

/// One straight leg of the path: extensions `a` at `t0` to `b` at `t1`.
struct Leg<'a> {
    t0: f64,
    t1: f64,
    a: &'a [f64],
    b: &'a [f64],
}

impl Leg<'_> {
    /// Extensions at fraction `f` ∈ [0, 1] of the leg.
    fn at(&self, f: f64) -> Vec<f64> {
        self.a
            .iter()
            .zip(self.b)
            .map(|(p, q)| p + f * (q - p))
            .collect()
    }
    fn time(&self, f: f64) -> f64 {
        self.t0 + f * (self.t1 - self.t0)
    }
    /// Fraction of the leg at which tube `i`'s extension reaches `level` (clamped to [0, 1]).
    fn reaches(&self, i: usize, level: f64) -> f64 {
        let de = self.b[i] - self.a[i];
        if de == 0.0 {
            return 0.0;
        }
        ((level - self.a[i]) / de).clamp(0.0, 1.0)
    }
}

fn robot_length(e: &[f64]) -> f64 {
    e.iter().copied().fold(0.0, f64::max)
}

/// The 1-based step in which path time `t` is first seen moving: the first k with t_k > t.
fn step_after(times: &[f64], t: f64) -> usize {
    (times.partition_point(|&x| x <= t) + 1).clamp(1, times.len().max(1))
}

/// Every Sec. V.E sequence violation along the path, in the order of the legs.
fn sequence(
    robot: &Robot,
    deployment: &Deployment,
    times: &[f64],
    identical: bool,
) -> Vec<Violation> {
    let mut out = Vec::new();
    for w in deployment.waypoints.windows(2) {
        let leg = Leg {
            t0: w[0].t,
            t1: w[1].t,
            a: &w[0].configuration.extension,
            b: &w[1].configuration.extension,
        };
        out.extend(retractions(robot, &leg, times));
        if !identical {
            out.extend(behind_the_tip(robot, &leg, times));
        }
        out.extend(unequal_advance(robot, &leg, times));
        out.extend(transitions(robot, deployment, &leg, times));
        out.extend(varying(robot, &leg, times));
    }
    out
}

fn moving<'l>(leg: &'l Leg<'_>) -> impl Iterator<Item = usize> + 'l {
    (0..leg.a.len()).filter(|&i| leg.b[i] - leg.a[i] > LENGTH_EPS)
}

fn retractions(robot: &Robot, leg: &Leg, times: &[f64]) -> Vec<Violation> {
    let step = step_after(times, leg.t0);
    (0..leg.a.len())
        .filter(|&i| leg.b[i] - leg.a[i] < -LENGTH_EPS)
        .map(|i| Violation::Retracted {
            tube: tube_ref(robot, i),
            step,
            t: times[step - 1],
        })
        .collect()
}

/// Moving tubes that come out behind the tip, or move while behind it. On a leg, e_i − L is
/// concave (L = max e_j is convex), so a moving tube is at the tip wherever it is present
/// if it is at the tip where it comes out (or at the leg's start) and at the leg's end; a
/// tube that falls behind by the leg's end does so because another one present then
/// advances by more, which [`unequal_advance`] reports.
fn behind_the_tip(robot: &Robot, leg: &Leg, times: &[f64]) -> Vec<Violation> {
    moving(leg)
        .filter(|&i| leg.b[i] > 0.0)
        .filter_map(|i| tip_violation(robot, leg, times, i))
        .collect()
}

/// Whether moving tube `i` (present at the leg's end) is behind the tip where it is present.
fn tip_violation(robot: &Robot, leg: &Leg, times: &[f64], i: usize) -> Option<Violation> {
    let tube = tube_ref(robot, i);
    let emerges = leg.a[i] <= 0.0;
    let f = if emerges { leg.reaches(i, 0.0) } else { 0.0 };
    let e = leg.at(f);
    let (t, step) = (leg.time(f), step_after(times, leg.time(f)));
    let tip = robot_length(&e);
    if emerges && tip > LENGTH_EPS {
        let robot_length = tip;
        return Some(Violation::AppearsBehindTip {
            tube,
            step,
            t,
            robot_length,
        });
    }
    let t = times[step - 1];
    if e[i] < tip - LENGTH_EPS {
        let behind = tip - e[i];
        return Some(Violation::MovesBehindTip {
            tube,
            step,
            t,
            behind,
        });
    }
    if emerges && leg.b[i] < robot_length(leg.b) - LENGTH_EPS {
        // Came out with the tip but slower than another tube: behind it right after.
        let e = leg.at(((t.min(leg.t1) - leg.t0) / (leg.t1 - leg.t0)).clamp(0.0, 1.0));
        let behind = robot_length(&e) - e[i];
        return Some(Violation::MovesBehindTip {
            tube,
            step,
            t,
            behind,
        });
    }
    None
}

/// Moving tubes present at the leg's end that advance by different lengths.
fn unequal_advance(robot: &Robot, leg: &Leg, times: &[f64]) -> Vec<Violation> {
    let de = |i: usize| leg.b[i] - leg.a[i];
    let present: Vec<usize> = moving(leg).filter(|&i| leg.b[i] > 0.0).collect();
    let Some(&first) = present.first() else {
        return Vec::new();
    };
    let step = step_after(times, leg.t0);
    present[1..]
        .iter()
        .filter(|&&i| (de(i) - de(first)).abs() > LENGTH_EPS)
        .map(|&i| Violation::UnequalAdvance {
            a: tube_ref(robot, first),
            b: tube_ref(robot, i),
            step,
        })
        .collect()
}

/// Moving precurved tubes whose transition to the straight part enters s > 0.
fn transitions(robot: &Robot, deployment: &Deployment, leg: &Leg, times: &[f64]) -> Vec<Violation> {
    let tubes = robot.tubes();
    let mut out = Vec::new();
    for i in moving(leg) {
        let t = &tubes[i];
        let c = form(t);
        let no_break = c.curvature == 0.0
            && (t.precurvature.constant_form().is_some() || c.curved_length >= t.length);
        if no_break || leg.b[i] - c.curved_length <= LENGTH_EPS {
            continue;
        }
        let f = leg.reaches(i, form(t).curved_length + LENGTH_EPS);
        let step = step_after(times, leg.time(f));
        let at = times[step - 1].min(leg.t1);
        let s = deployment.configuration_at(at).extension[i] - form(t).curved_length;
        out.push(Violation::TransitionEnters {
            tube: tube_ref(robot, i),
            step,
            s,
        });
    }
    out
}

// ---------------------------------------------------------------------------------------
// Base angles and stability.

/// Precurved tubes whose base angle ψ_i(0) changes: over the solved steps, and for
/// `rotation` inputs also on the path's legs where the tube is present.
fn base_angles(
    robot: &Robot,
    deployment: &Deployment,
    run: &DeploymentRun,
    curved: &[usize],
) -> Vec<Violation> {
    let mut out = Vec::new();
    for &i in curved {
        let mut angles: Vec<f64> = run.solutions.iter().filter_map(|s| s.psi(i, 0.0)).collect();
        angles.extend(path_base_angles(deployment, i));
        let Some(&first) = angles.first() else {
            continue;
        };
        let change = angles.iter().map(|a| (a - first).abs()).fold(0.0, f64::max);
        if change > ANGLE_EPS {
            out.push(Violation::BaseAngleChanges {
                tube: tube_ref(robot, i),
                change,
                torsion: form(&robot.tubes()[i]).torsion,
            });
        }
    }
    out
}

/// ψ_i(0) at both ends of every leg where tube `i` is present, for `rotation` inputs.
fn path_base_angles(deployment: &Deployment, i: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for w in deployment.waypoints.windows(2) {
        let (a, b) = (&w[0].configuration, &w[1].configuration);
        let present = a.extension[i].max(b.extension[i]) > 0.0;
        if let (true, Rotation::Base(ra), Rotation::Base(rb)) = (present, &a.rotation, &b.rotation)
        {
            out.extend([ra[i], rb[i]]);
        }
    }
    out
}

/// Stability of opposed tubes: λ < π²/4 for two (Sec. V.C), else det(∂r/∂x) > 0 throughout.
fn stability(run: &DeploymentRun, lambda: Option<f64>) -> Option<Violation> {
    match lambda {
        Some(l) if l >= PI * PI / 4.0 => Some(Violation::Bifurcation { lambda: l }),
        Some(_) => None,
        None => run
            .solutions
            .iter()
            .any(|s| s.stats().jacobian_determinant.is_some_and(|d| d <= 0.0))
            .then_some(Violation::LosesStability),
    }
}

/// The largest overlapped precurved length of two tubes on the path, over the solved steps,
/// the waypoints and every point of a leg where the overlap can have a kink.
fn largest_overlap(robot: &Robot, deployment: &Deployment, run: &DeploymentRun) -> f64 {
    let t = robot.tubes();
    let overlap = |e: &[f64]| {
        let lo = |i: usize| (e[i] - precurved_extent(&t[i])).max(0.0);
        (e[0].min(e[1]) - lo(0).max(lo(1))).max(0.0)
    };
    let mut best = run
        .configurations
        .iter()
        .map(|c| overlap(&c.extension))
        .fold(0.0, f64::max);
    for w in deployment.waypoints.windows(2) {
        let (a, b) = (&w[0].configuration.extension, &w[1].configuration.extension);
        let leg = Leg {
            t0: w[0].t,
            t1: w[1].t,
            a,
            b,
        };
        for f in overlap_kinks(robot, &leg) {
            best = best.max(overlap(&leg.at(f)));
        }
    }
    best
}

/// Fractions of a leg where two of e_1, e_2, e_1 − c_1, e_2 − c_2 and 0 cross, and its ends.
fn overlap_kinks(robot: &Robot, leg: &Leg) -> Vec<f64> {
    let t = robot.tubes();
    let line = |k: usize| -> (f64, f64) {
        match k {
            0 | 1 => (leg.a[k], leg.b[k]),
            2 | 3 => (
                leg.a[k - 2] - precurved_extent(&t[k - 2]),
                leg.b[k - 2] - precurved_extent(&t[k - 2]),
            ),
            _ => (0.0, 0.0),
        }
    };
    let mut out = vec![0.0, 1.0];
    for p in 0..5 {
        for q in p + 1..5 {
            let ((p0, p1), (q0, q1)) = (line(p), line(q));
            let slope = (p1 - p0) - (q1 - q0);
            if slope != 0.0 {
                let f = (q0 - p0) / slope;
                if (0.0..=1.0).contains(&f) {
                    out.push(f);
                }
            }
        }
    }
    out
}

/// Moving tubes present at the leg's end whose exposed precurvature varies along them (a
/// sampled profile at the tip): what is at a given s changes as they advance.
fn varying(robot: &Robot, leg: &Leg, times: &[f64]) -> Vec<Violation> {
    let step = step_after(times, leg.t0);
    moving(leg)
        .filter(|&i| leg.b[i] > 0.0 && varies_at_tip(&robot.tubes()[i]))
        .map(|i| Violation::PrecurvatureVaries {
            tube: tube_ref(robot, i),
            step,
        })
        .collect()
}

/// Largest |eq. 10| / EI between consecutive solved steps, by finite differences in t.
fn eq10_residual(robot: &Robot, run: &DeploymentRun) -> f64 {
    let tubes = robot.tubes();
    let n = tubes.len();
    let mut worst: f64 = 0.0;
    for k in 1..run.solutions.len() {
        let (sa, sb) = (&run.solutions[k - 1], &run.solutions[k]);
        let (ca, cb) = (&run.configurations[k - 1], &run.configurations[k]);
        let dt = run.times[k] - run.times[k - 1];
        let l = sa.length().min(sb.length());
        for m in 0..=32 {
            let s = l * (m as f64 + 0.5) / 33.0;
            let present_a: Vec<bool> = (0..n).map(|i| ca.extension[i] >= s).collect();
            let present_b: Vec<bool> = (0..n).map(|i| cb.extension[i] >= s).collect();
            if present_a != present_b {
                continue;
            }
            let Some(first) = (0..n).find(|&i| present_a[i]) else {
                continue;
            };
            let (psi_a, psi_b) = (sa.psi_all(s), sb.psi_all(s));
            let (Some(p1a), Some(p1b)) = (psi_a[first], psi_b[first]) else {
                continue;
            };
            let p1 = 0.5 * (p1a + p1b);
            let (mut r1, mut r2, mut ei) = (0.0, 0.0, 0.0);
            for j in (0..n).filter(|&j| present_a[j]) {
                let (Some(pa), Some(pb)) = (psi_a[j], psi_b[j]) else {
                    continue;
                };
                let t = &tubes[j];
                let dpsi = (pb - pa) / dt;
                let d = 0.5 * (pa + pb) - p1;
                let w = t.bending_stiffness;
                ei += w;
                if t.precurvature.constant_form().is_some() {
                    let ka = kappa_at(t, ca.extension[j], s);
                    let kb = kappa_at(t, cb.extension[j], s);
                    let (kap, dk) = (0.5 * (ka + kb), (kb - ka) / dt);
                    r1 += w * (d.cos() * kap * dpsi + d.sin() * dk);
                    r2 += w * (d.sin() * kap * dpsi - d.cos() * dk);
                    continue;
                }
                // Eq. 10 with u*_xy = U complex: Σ w e^{iΔ}(i ψ̇ U + U̇) = 0, r1 its
                // imaginary part, r2 minus its real part (the form above for real U).
                let (ua, ub) = (
                    u_xy_at(t, ca.extension[j], s),
                    u_xy_at(t, cb.extension[j], s),
                );
                let (ux, uy) = (0.5 * (ua.0 + ub.0), 0.5 * (ua.1 + ub.1));
                let (dux, duy) = ((ub.0 - ua.0) / dt, (ub.1 - ua.1) / dt);
                let (zx, zy) = (dux - dpsi * uy, duy + dpsi * ux);
                let (c, sn) = (d.cos(), d.sin());
                r1 += w * (sn * zx + c * zy);
                r2 -= w * (c * zx - sn * zy);
            }
            if ei > 0.0 {
                worst = worst.max(r1.abs() / ei).max(r2.abs() / ei);
            }
        }
    }
    worst
}
