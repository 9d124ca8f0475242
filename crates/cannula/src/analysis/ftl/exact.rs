//! The exact follow-the-leader conditions (Sec. IV–V): the constraints of eq. 10 along a
//! deployment, the tube-set cases of Sec. V.D and the deployment sequence of Sec. V.E.
//!
//! The verdict is judged from these conditions, not from the error metric E:
//!
//! 1. **Sequence (Sec. V.E).** Between consecutive shapes no tube retracts; the tubes that move
//!    are exactly tubes whose tips are at the robot's tip, and they move together by the same
//!    length (so all tubes advance overlapped, then stop one after another, and a tube that has
//!    stopped never moves again); no step change of precurvature moves inside the exposed
//!    length [0, L] (a straight-then-curved tube advancing with its transition beyond s = 0);
//!    every precurved tube keeps its base angle ψ_i(0) (with `actuator_rotation` a helical
//!    tube's actuator must turn by τ_i per unit of insertion for that).
//! 2. **Tube set (Sec. V.D, extended to N tubes as in Sec. VI).** At most one precurved tube;
//!    or precurved tubes of equal torsion (all circular, or helices of equal torsion) whose
//!    curvatures lie in one plane, ψ_j(0) − ψ_i(0) = nπ, for every pair that overlaps.
//! 3. **Stability (Sec. V.C).** For two tubes in the opposed (odd n) configuration, λ of eq. 13
//!    over their largest overlapped precurved length must stay below π²/4. For more tubes the
//!    paper gives no criterion; the sign of the shooting Jacobian's determinant along the
//!    deployment is used (it changes where the solution loses stability).
//!
//! The paper's footnote 2 case — precurvatures equal and aligned, where a tube ending inside
//! the robot may move without changing the curve — relaxes the "only tubes at the tip move"
//! rule.

use std::f64::consts::PI;

use crate::analysis::ftl::run::DeploymentRun;
use crate::model::Deployment;
use crate::model::Tube;
use crate::model::{bifurcation_parameter, Robot};

/// Lengths (m) closer than this are equal.
const LENGTH_EPS: f64 = 1e-12;
/// Angles (rad) closer than this are equal.
const ANGLE_EPS: f64 = 1e-9;

/// The Sec. V.D case a tube set falls in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
}

/// The outcome of the exact-FTL check of a deployment.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactVerdict {
    /// Whether this deployment of this tube set meets the exact-FTL conditions.
    pub possible: bool,
    /// A plain sentence saying why.
    pub reason: String,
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

fn label(robot: &Robot, i: usize) -> String {
    match &robot.tubes()[i].name {
        Some(n) => format!("{} (\"{n}\")", i + 1),
        None => format!("{}", i + 1),
    }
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

/// Precurvature of tube `t` at extension `e`, at arc length `s` (0 where straight or absent).
fn kappa_at(t: &Tube, e: f64, s: f64) -> f64 {
    if s <= e && s >= e - t.curved_length {
        t.curvature
    } else {
        0.0
    }
}

/// Checks the exact-FTL conditions of `deployment` of `robot`, using its solved steps `run`.
pub fn exact_conditions(
    robot: &Robot,
    deployment: &Deployment,
    run: &DeploymentRun,
) -> ExactVerdict {
    let tubes = robot.tubes();
    let n = tubes.len();
    let mut configs = vec![deployment.configuration_at(0.0)];
    configs.extend(run.configurations.iter().cloned());
    let curved: Vec<usize> = (0..n).filter(|&i| tubes[i].curvature != 0.0).collect();

    // λ over the largest overlapped precurved length, for two tubes.
    let lambda = if n == 2 {
        let overlap = configs
            .iter()
            .map(|c| {
                let lo = |i: usize| (c.extension[i] - tubes[i].curved_length).max(0.0);
                let hi = c.extension[0].min(c.extension[1]);
                (hi - lo(0).max(lo(1))).max(0.0)
            })
            .fold(0.0, f64::max);
        Some(bifurcation_parameter(&tubes[0], &tubes[1], overlap))
    } else {
        None
    };
    let margin = lambda.map(|l| PI * PI / 4.0 - l);
    let eq10 = eq10_residual(robot, run);
    let verdict = |possible: bool, reason: String, case: Option<ExactCase>| ExactVerdict {
        possible,
        reason,
        case,
        eq10_residual: eq10,
        bifurcation_parameter: lambda,
        bifurcation_margin: margin,
    };

    // Tube set (Sec. V.D).
    let case;
    if curved.len() <= 1 {
        case = Some(ExactCase::OneCurved);
    } else {
        let tau0 = tubes[curved[0]].torsion;
        for &j in &curved[1..] {
            if tubes[j].torsion != tau0 {
                let (a, b) = (curved[0], j);
                let what = if tau0 == 0.0 || tubes[j].torsion == 0.0 {
                    "one is circular and the other helical".to_string()
                } else {
                    format!(
                        "they are helices of unequal torsion ({} and {} 1/m)",
                        tubes[a].torsion, tubes[b].torsion
                    )
                };
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tubes {} and {} are precurved but {what}; only equal torsions can (Sec. V.B)",
                        label(robot, a),
                        label(robot, b)
                    ),
                    None,
                );
            }
        }
        // Planarity of every pair, where they first overlap (that the angles then stay is
        // checked with the sequence below).
        let mut opposed = false;
        for (ai, &a) in curved.iter().enumerate() {
            for &b in &curved[ai + 1..] {
                let first = run
                    .solutions
                    .iter()
                    .find_map(|s| Some((s.psi(a, 0.0)?, s.psi(b, 0.0)?)));
                {
                    let Some((pa, pb)) = first else { continue };
                    let delta = pb - pa;
                    let turns = delta / PI;
                    if (turns - turns.round()).abs() * PI > ANGLE_EPS {
                        let shape = if tau0 == 0.0 {
                            "circular"
                        } else {
                            "helical with equal torsion"
                        };
                        return verdict(
                            false,
                            format!(
                                "cannot follow the leader: tubes {} and {} are {shape} but {} apart; only 0° or 180° can",
                                label(robot, a),
                                label(robot, b),
                                apart(delta)
                            ),
                            None,
                        );
                    }
                    if (turns.round() as i64).rem_euclid(2) == 1 {
                        opposed = true;
                    }
                }
            }
        }
        case = Some(if tau0 == 0.0 {
            ExactCase::CoplanarCircular { opposed }
        } else {
            ExactCase::EqualTorsionHelices { opposed }
        });
    }
    // Footnote 2: equal, aligned precurvatures.
    let identical = curved.len() >= 2
        && curved
            .iter()
            .all(|&i| tubes[i].curvature == tubes[curved[0]].curvature)
        && matches!(
            case,
            Some(ExactCase::CoplanarCircular { opposed: false })
                | Some(ExactCase::EqualTorsionHelices { opposed: false })
        );

    // Sequence (Sec. V.E).
    for k in 1..configs.len() {
        let (a, b) = (&configs[k - 1], &configs[k]);
        let tip = a.robot_length();
        let step = k;
        let moving: Vec<usize> = (0..n)
            .filter(|&i| b.extension[i] - a.extension[i] > LENGTH_EPS)
            .collect();
        for i in 0..n {
            let de = b.extension[i] - a.extension[i];
            if de < -LENGTH_EPS {
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tube {} is retracted at step {step} (t = {:.4}); every tube must advance or stay",
                        label(robot, i),
                        run.times[k - 1]
                    ),
                    case,
                );
            }
        }
        for &i in &moving {
            let present_before = a.extension[i] > 0.0;
            if present_before && a.extension[i] < tip - LENGTH_EPS && !identical {
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tube {} moves at step {step} (t = {:.4}) while its tip is inside the robot, {:.1} mm behind the tip; once a tube has stopped behind the tip it must stay (Sec. V.E)",
                        label(robot, i),
                        run.times[k - 1],
                        (tip - a.extension[i]) * 1e3
                    ),
                    case,
                );
            }
            let de = b.extension[i] - a.extension[i];
            let de0 = b.extension[moving[0]] - a.extension[moving[0]];
            if (de - de0).abs() > LENGTH_EPS && present_before {
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tubes {} and {} advance by different lengths at step {step}; tubes at the tip must advance together",
                        label(robot, moving[0]),
                        label(robot, i)
                    ),
                    case,
                );
            }
            let t = &tubes[i];
            if t.curvature != 0.0 && b.extension[i] - t.curved_length > LENGTH_EPS {
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tube {} advances with the start of its precurved part inside the robot (at s = {:.1} mm at step {step}); a step change of precurvature must not enter the exposed length (Sec. V.E)",
                        label(robot, i),
                        (b.extension[i] - t.curved_length) * 1e3
                    ),
                    case,
                );
            }
        }
    }
    // Base angles of precurved tubes are held.
    for &i in &curved {
        let angles: Vec<f64> = run.solutions.iter().filter_map(|s| s.psi(i, 0.0)).collect();
        if let (Some(first), Some(worst)) = (
            angles.first(),
            angles
                .iter()
                .map(|a| (a - angles[0]).abs())
                .reduce(f64::max),
        ) {
            if worst > ANGLE_EPS {
                let _ = first;
                let hint = if tubes[i].torsion != 0.0 {
                    format!(
                        "; a helical tube's actuator must turn by τ = {} rad per metre of insertion to hold it",
                        tubes[i].torsion
                    )
                } else {
                    String::new()
                };
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader: tube {}'s angle at s = 0 changes by {:.3}° during the deployment; it must stay fixed{hint}",
                        label(robot, i),
                        worst.to_degrees()
                    ),
                    case,
                );
            }
        }
    }
    // Stability of the opposed solutions.
    if let Some(ExactCase::CoplanarCircular { opposed: true })
    | Some(ExactCase::EqualTorsionHelices { opposed: true }) = case
    {
        if let Some(l) = lambda {
            if l >= PI * PI / 4.0 {
                return verdict(
                    false,
                    format!(
                        "cannot follow the leader reliably: the tubes are opposed (180°) and λ = {l:.3} is not below π²/4 = {:.3}, so that configuration can snap (Sec. V.C)",
                        PI * PI / 4.0
                    ),
                    case,
                );
            }
        } else if run
            .solutions
            .iter()
            .any(|s| s.stats().jacobian_determinant.is_some_and(|d| d <= 0.0))
        {
            return verdict(
                false,
                "cannot follow the leader reliably: some tubes are opposed and the solution loses stability along the deployment (the shooting Jacobian's determinant changes sign)".into(),
                case,
            );
        }
    }
    let what = match case {
        Some(ExactCase::OneCurved) if curved.is_empty() => "no tube is precurved".to_string(),
        Some(ExactCase::OneCurved) => format!("only tube {} is precurved", label(robot, curved[0])),
        Some(ExactCase::CoplanarCircular { opposed }) => format!(
            "the circular tubes lie in one plane ({})",
            if opposed { "opposed" } else { "aligned" }
        ),
        Some(ExactCase::EqualTorsionHelices { opposed }) => format!(
            "the helices have equal torsion and lie in one plane ({})",
            if opposed { "opposed" } else { "aligned" }
        ),
        None => String::new(),
    };
    let stab = match (case, margin) {
        (Some(ExactCase::CoplanarCircular { opposed: true }), Some(m))
        | (Some(ExactCase::EqualTorsionHelices { opposed: true }), Some(m)) => {
            format!("; λ = {:.3} is {m:.3} below π²/4", lambda.unwrap_or(0.0))
        }
        _ => String::new(),
    };
    verdict(
        true,
        format!("follows the leader exactly: {what} and the deployment keeps the sequence of Sec. V.E{stab}"),
        case,
    )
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
                let ka = kappa_at(&tubes[j], ca.extension[j], s);
                let kb = kappa_at(&tubes[j], cb.extension[j], s);
                let (kap, dk) = (0.5 * (ka + kb), (kb - ka) / dt);
                let dpsi = (pb - pa) / dt;
                let d = 0.5 * (pa + pb) - p1;
                let w = tubes[j].bending_stiffness;
                r1 += w * (d.cos() * kap * dpsi + d.sin() * dk);
                r2 += w * (d.sin() * kap * dpsi - d.cos() * dk);
                ei += w;
            }
            if ei > 0.0 {
                worst = worst.max(r1.abs() / ei).max(r2.abs() / ei);
            }
        }
    }
    worst
}
