//! Stop lengths that put the tip on the target, on the closed-form chain of a tube set.
//!
//! The rotation θ about z turns the whole chain rigidly, so it keeps the tip's height z and
//! its distance ρ from the z axis; θ then only sets the azimuth. The stop lengths must
//! therefore solve two equations, `ρ(x) = ρ_t` and `z(x) = z_t`, in the N segment lengths x:
//! one tube has one unknown and can only come within tolerance (the local minima of the
//! distance are found); a pair has isolated solutions (every grid cell where both residuals
//! change sign starts a Newton solve, so all of them are found at the grid's resolution);
//! three tubes have a one-parameter family, sampled along the length of the segment where
//! all three overlap, each sample solved as for a pair; four (keyed) tubes a two-parameter
//! family, sampled on a grid of the two segments nearest the base. Newton steps are damped
//! (Levenberg–Marquardt) and kept inside the feasible lengths.

use nalgebra::{Matrix2, Vector2, Vector3};

use crate::geometry::helix::{chain_pose, chain_tip_derivatives};
use crate::study::design::sets::{TubeSet, MAX_SET};

/// The target as distance from the z axis and height.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Goal {
    pub rho: f64,
    pub z: f64,
}

impl Goal {
    pub(crate) fn new(point: &Vector3<f64>) -> Goal {
        Goal {
            rho: point.x.hypot(point.y),
            z: point.z,
        }
    }
}

/// Segment lengths, from the base.
pub(crate) type Lengths = [f64; MAX_SET];

/// Residuals converged below this (m) are roots.
const ROOT: f64 = 1e-13;
/// Solutions closer than this (m, in every length) are the same.
const SAME: f64 = 1e-8;
/// Turning angle (rad) per grid cell of the search.
const CELL_TURN: f64 = 0.2;

fn tip(set: &TubeSet, x: &Lengths) -> Vector3<f64> {
    let pieces = set.pieces(x);
    chain_pose(0.0, &pieces[..set.len()], f64::INFINITY).0
}

fn residual(set: &TubeSet, goal: Goal, x: &Lengths) -> Vector2<f64> {
    let p = tip(set, x);
    Vector2::new(p.x.hypot(p.y) - goal.rho, p.z - goal.z)
}

/// Residual and its derivatives with respect to every segment length.
fn residual_jacobian(
    set: &TubeSet,
    goal: Goal,
    x: &Lengths,
) -> (Vector2<f64>, [Vector2<f64>; MAX_SET]) {
    let pieces = set.pieces(x);
    let mut d = [Vector3::zeros(); MAX_SET];
    let (p, _) = chain_tip_derivatives(0.0, &pieces[..set.len()], &mut d);
    let rho = p.x.hypot(p.y);
    let r = Vector2::new(rho - goal.rho, p.z - goal.z);
    let mut j = [Vector2::zeros(); MAX_SET];
    for m in 0..set.len() {
        let drho = if rho > 1e-300 {
            (p.x * d[m].x + p.y * d[m].y) / rho
        } else {
            d[m].x.hypot(d[m].y)
        };
        j[m] = Vector2::new(drho, d[m].z);
    }
    (r, j)
}

/// Damped Newton on the `free` lengths (one or two), from `x`; returns |r| at the end.
pub(crate) fn levenberg_marquardt(
    set: &TubeSet,
    goal: Goal,
    x: &mut Lengths,
    free: &[usize],
) -> f64 {
    set.project(x);
    let (mut r, mut jac) = residual_jacobian(set, goal, x);
    let mut cost = r.norm_squared();
    let mut mu = 1e-6;
    for _ in 0..60 {
        if cost.sqrt() < ROOT {
            break;
        }
        let mut a = Matrix2::identity();
        let mut g = Vector2::zeros();
        for (p, &i) in free.iter().enumerate() {
            g[p] = jac[i].dot(&r);
            for (q, &k) in free.iter().enumerate() {
                a[(p, q)] = jac[i].dot(&jac[k]);
            }
        }
        let scale = a.trace().max(1e-300);
        let mut improved = false;
        for _ in 0..12 {
            let mut damped = a;
            for p in 0..free.len() {
                damped[(p, p)] += mu * scale;
            }
            let Some(step) = damped.lu().solve(&(-g)) else {
                mu *= 10.0;
                continue;
            };
            let mut trial = *x;
            for (p, &i) in free.iter().enumerate() {
                trial[i] += step[p];
            }
            set.project(&mut trial);
            let rt = residual(set, goal, &trial);
            let ct = rt.norm_squared();
            if ct < cost {
                let moved = (0..set.len())
                    .map(|m| (trial[m] - x[m]).abs())
                    .fold(0.0, f64::max);
                *x = trial;
                cost = ct;
                mu = (mu / 10.0).max(1e-12);
                improved = moved > 1e-16;
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
        (r, jac) = residual_jacobian(set, goal, x);
    }
    cost.sqrt()
}

fn push_unique(out: &mut Vec<(Lengths, f64)>, x: Lengths, miss: f64) {
    let same = |a: &Lengths| (0..MAX_SET).all(|m| (a[m] - x[m]).abs() < SAME);
    if let Some(k) = out.iter().position(|(a, _)| same(a)) {
        if miss < out[k].1 {
            out[k] = (x, miss);
        }
    } else {
        out.push((x, miss));
    }
}

fn cells(turn: f64, lo: usize, hi: usize) -> usize {
    ((turn / CELL_TURN).ceil() as usize + 4).clamp(lo, hi)
}

/// The local minima of the distance along the one tube's length.
fn single(set: &TubeSet, goal: Goal) -> Vec<(Lengths, f64)> {
    let cap = set.caps[0];
    let n = cells(set.k[0].hypot(set.tau) * cap, 32, 400);
    let at = |i: usize| {
        let mut x: Lengths = [0.0; MAX_SET];
        x[0] = cap * i as f64 / n as f64;
        (x, residual(set, goal, &x).norm())
    };
    let samples: Vec<(Lengths, f64)> = (0..=n).map(at).collect();
    let mut out = Vec::new();
    for i in 0..=n {
        let left = if i > 0 {
            samples[i - 1].1
        } else {
            f64::INFINITY
        };
        let right = if i < n {
            samples[i + 1].1
        } else {
            f64::INFINITY
        };
        if samples[i].1 <= left && samples[i].1 <= right {
            let mut x = samples[i].0;
            let miss = levenberg_marquardt(set, goal, &mut x, &[0]);
            push_unique(&mut out, x, miss);
        }
    }
    out
}

/// Roots (and the best near miss) of the two free lengths `free`, the others fixed in `base`,
/// on a grid of the feasible region mapped onto the unit square.
fn pair(set: &TubeSet, goal: Goal, base: Lengths, free: [usize; 2], out: &mut Vec<(Lengths, f64)>) {
    let [i, k] = free;
    let turn = |m: usize| set.k[m].hypot(set.tau) * set.caps[set.len() - 1 - m];
    let n = cells(turn(i) + turn(k), 10, 40);
    let point = |a: f64, b: f64| {
        let mut x = base;
        x[i] = a * set.room(&x, i);
        x[k] = b * set.room(&x, k);
        x
    };
    let grid: Vec<Vec<Vector2<f64>>> = (0..=n)
        .map(|ia| {
            (0..=n)
                .map(|ib| {
                    residual(
                        set,
                        goal,
                        &point(ia as f64 / n as f64, ib as f64 / n as f64),
                    )
                })
                .collect()
        })
        .collect();
    let mut best = (f64::INFINITY, 0, 0);
    for ia in 0..n {
        for ib in 0..n {
            let corners = [
                grid[ia][ib],
                grid[ia + 1][ib],
                grid[ia][ib + 1],
                grid[ia + 1][ib + 1],
            ];
            let changes = |c: usize| {
                let lo = corners.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min);
                let hi = corners
                    .iter()
                    .map(|v| v[c])
                    .fold(f64::NEG_INFINITY, f64::max);
                lo <= 0.0 && hi >= 0.0
            };
            let size = corners[0].norm();
            if size < best.0 {
                best = (size, ia, ib);
            }
            if changes(0) && changes(1) {
                let mut x = point((ia as f64 + 0.5) / n as f64, (ib as f64 + 0.5) / n as f64);
                let miss = levenberg_marquardt(set, goal, &mut x, &free);
                push_unique(out, x, miss);
            }
        }
    }
    if out.iter().all(|(_, miss)| *miss > ROOT) {
        let mut x = point(best.1 as f64 / n as f64, best.2 as f64 / n as f64);
        let miss = levenberg_marquardt(set, goal, &mut x, &free);
        push_unique(out, x, miss);
    }
}

/// Samples of the three-tube family's parameter.
pub(crate) fn family_samples(set: &TubeSet) -> usize {
    cells(set.k[0].hypot(set.tau) * set.caps[2], 12, 32)
}

/// Samples per parameter of the four-tube family (fewer than the three-tube family's: it has
/// their square).
fn family_grid(set: &TubeSet) -> usize {
    (family_samples(set) / 2).max(6)
}

/// The four-tube family: the two segments nearest the base (all four tubes, then three)
/// sampled on a grid of their feasible lengths, each sample solved as a pair in the other
/// two.
fn two_parameter_family(set: &TubeSet, goal: Goal) -> Vec<(Lengths, f64)> {
    let m = family_grid(set);
    let mut out = Vec::new();
    for a in 1..=m {
        for b in 0..m {
            let mut base = [0.0; MAX_SET];
            base[0] = set.room(&base, 0) * a as f64 / m as f64;
            base[1] = set.room(&base, 1) * b as f64 / m as f64;
            let mut found = Vec::new();
            pair(set, goal, base, [2, 3], &mut found);
            for (x, miss) in found {
                push_unique(&mut out, x, miss);
            }
        }
    }
    out
}

/// Candidate segment lengths of `set` for `goal`, each with its distance from the target
/// (ρ, z), best first. For three tubes, the samples of the one-parameter family.
pub(crate) fn candidates(set: &TubeSet, goal: Goal) -> Vec<(Lengths, f64)> {
    let mut out = match set.len() {
        1 => single(set, goal),
        2 => {
            let mut out = Vec::new();
            pair(set, goal, [0.0; MAX_SET], [0, 1], &mut out);
            out
        }
        3 => {
            let cap = set.caps[2];
            let m = family_samples(set);
            let mut out = Vec::new();
            for step in 1..=m {
                let mut base = [0.0; MAX_SET];
                base[0] = cap * step as f64 / m as f64;
                let mut found = Vec::new();
                pair(set, goal, base, [1, 2], &mut found);
                for (x, miss) in found {
                    push_unique(&mut out, x, miss);
                }
            }
            out
        }
        _ => two_parameter_family(set, goal),
    };
    out.sort_by(|a, b| a.1.total_cmp(&b.1));
    out
}
