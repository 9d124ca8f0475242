//! Bounds on inputs and on work (docs/limits.md): what no tube can be, and how large a
//! deployment, a sampling or a solve may get before it is refused up front, with an error
//! naming the key, instead of running for hours or aborting on memory.

use std::f64::consts::PI;

use crate::model::{Configuration, Loads, ModelError, Robot, Tube};

/// Most turns (2π rad) a tube's precurvature or precurved torsion may make over its curved
/// part: |κ|·curved_length, |τ|·curved_length and the torsional wavenumber
/// |κ|·√(EI/GJ)·curved_length (the rate at which eq. 7 twists the tube) are each at most
/// 2π·`MAX_TURNS` rad. A real tube makes well under one turn.
pub const MAX_TURNS: f64 = 100.0;
/// Largest bending strain r·κ at the outer surface, `outer_diameter / 2 × |curvature|`,
/// checked where the diameters are given: 1 (100 %). Superelastic nitinol takes about 8 %.
pub const MAX_STRAIN: f64 = 1.0;
/// Smallest bending or torsional stiffness accepted (N·m²); below it products of stiffness
/// (eq. 13) underflow.
pub const MIN_STIFFNESS: f64 = 1e-30;
/// Largest bending or torsional stiffness accepted (N·m²); above it they overflow.
pub const MAX_STIFFNESS: f64 = 1e30;
/// Most Runge–Kutta steps one integration over [0, L] may take; a configuration whose grid
/// needs more is refused with [`crate::SolveError::TooMuchWork`] before any integration.
/// Each step is kept for the dense output, 8·(2N + 12) + 16 bytes (176 B for 4 tubes).
pub const MAX_INTEGRATION_STEPS: usize = 50_000;
/// Most shapes (`deployment.steps`) a deployment may take.
pub const MAX_DEPLOYMENT_STEPS: usize = 100_000;
/// Most samples per shape (`deployment.samples`).
pub const MAX_SAMPLES: usize = 1_000_000;
/// Most sampled points of a whole deployment, `steps × samples`: the error metric keeps them
/// all (24 bytes each, so 240 MB at the limit).
pub const MAX_DEPLOYMENT_POINTS: usize = 10_000_000;
/// Most waypoints of a deployment.
pub const MAX_WAYPOINTS: usize = 100_000;
/// Most backbone points a solution may be sampled at (`cannula solve --points`), 13 numbers
/// of 8 bytes each in the CSV rows.
pub const MAX_POINTS: usize = 10_000_000;

/// Most points of a sweep (`cannula sweep --count`), each a solve or a deployment whose
/// results are kept (about a kilobyte each, more with deployments).
pub const MAX_SWEEP_COUNT: usize = 100_000;

/// Most bytes an input or task file may have (32 MiB), checked before it is read (from its
/// size, and by a bounded read where it has none, such as a pipe). A real input is a few
/// kilobytes (a measured tube profile or a long deployment, a few hundred); a file at the
/// limit that is mostly comment or one long string is read in well under a second.
pub const MAX_INPUT_BYTES: u64 = 32 << 20;

/// Most values (numbers, strings, booleans, arrays and tables, counted alike) an input or
/// task file may have: 4 Mi, counted before the TOML parser builds its document (about 180
/// bytes a number, so at most about 750 MB) and as a JSON file is read (values of unknown
/// keys are skipped uncounted). The largest input the other bounds allow, 100 000 waypoints
/// of six tubes, has about 1.6 million.
pub const MAX_INPUT_VALUES: usize = 4 << 20;

/// Most tubes a robot may have (6). Real concentric tube robots have two to six. The work
/// that grows fastest with the number N is the torsion model's search for a stable
/// equilibrium when Newton lands on an unstable one: it scans a grid of 6^(N − 1) points of
/// the torus of relative tip angles (one coarse integration each), 7 776 at six tubes (about
/// a second), 279 936 at eight (about 30 s) and ten million at ten; each Newton iteration
/// besides costs about N³ per Runge–Kutta step (N variational columns of N states).
pub const MAX_TUBES: usize = 6;

/// Most turns the loads may give the tip of the straight robot in linear theory: the sum of
/// the loads' bending numbers Θ = ∫₀ᴸ m(s)/EI(s) ds ([`Loads::bending_numbers`]) is at most
/// 2π·`MAX_LOAD_TURNS` rad ([`max_load_angle`]). A tip moment past it coils the robot 100
/// times; a tip force past it has F L²/EI > 400π on one tube, so the shooting from the base
/// under tension amplifies rounding by e^√(F L²/EI) > e^35 ≈ 1/ε: no double-precision
/// solution exists, and under compression it is past the twentieth of Euler's buckling loads.
/// As [`MAX_TURNS`] for precurvature, a real tube is loaded far less.
pub const MAX_LOAD_TURNS: f64 = 100.0;

/// Most stages of the loaded model's continuation in the load (each a Newton solve at a
/// larger fraction of the loads); past them the solve fails with the fraction reached
/// ([`crate::SolveError::LoadRampStopped`]). A solve that succeeds takes at most about 15.
pub const MAX_LOAD_STAGES: usize = 50;

/// Most Runge–Kutta steps one loaded solve may integrate, over all its integrations (each a
/// pass over the grid, with or without its variational columns): Newton takes no further
/// iteration and the continuation no further stage once they are spent, and the solve fails
/// with the load fraction reached. Of 314 random loaded solves that succeeded (bending
/// numbers Θ from 0.01 to 630 rad) the costliest integrated 1.7 million; one step takes about
/// a microsecond, so a failing solve ends within a few seconds.
pub const MAX_LOAD_WORK: usize = 2_000_000;

/// Most Runge–Kutta steps of one stage of the continuation in the load (and of each Newton
/// solve before it: from the previous step's shape, at the full load directly, at zero
/// load): a stage that needs more fails, and a shorter one is tried.
pub const MAX_LOAD_STAGE_WORK: usize = 500_000;

/// The largest bending number of the loads, 2π·[`MAX_LOAD_TURNS`] rad.
pub fn max_load_angle() -> f64 {
    2.0 * PI * MAX_LOAD_TURNS
}

/// Rejects loads whose bending number at `config` (the sum over the loads of
/// [`Loads::bending_numbers`]) is above [`max_load_angle`], naming the load with the largest
/// number. Called by the loaded solver before anything is built or integrated.
pub fn check_loads(robot: &Robot, config: &Configuration, loads: &Loads) -> Result<(), ModelError> {
    let numbers = loads.bending_numbers(robot, &config.extension);
    let total: f64 = numbers.iter().map(|n| n.1).sum();
    let limit = max_load_angle();
    if total > limit {
        let (key, number) = numbers
            .into_iter()
            .reduce(|a, b| if b.1 > a.1 { b } else { a })
            .unwrap_or_default();
        return Err(ModelError::LoadTooLarge {
            key,
            number,
            total,
            limit,
        });
    }
    Ok(())
}

/// Checks the number of tubes against [`MAX_TUBES`] (called by [`Robot::new`]).
pub(crate) fn check_tube_count(count: usize) -> Result<(), ModelError> {
    if count > MAX_TUBES {
        return Err(ModelError::TooManyTubes {
            count,
            limit: MAX_TUBES,
        });
    }
    Ok(())
}

/// Bytes a `count` of items of `size` bytes need, for messages: "1.2 GB".
pub fn memory(count: f64, size: f64) -> String {
    let b = count * size;
    let (v, unit) = if b >= 1e9 {
        (b / 1e9, "GB")
    } else if b >= 1e6 {
        (b / 1e6, "MB")
    } else if b >= 1e3 {
        (b / 1e3, "kB")
    } else {
        (b, "B")
    };
    format!("{v:.3} {unit}")
}

/// Checks a count against its maximum: `Err(problem)` naming the memory it would need.
pub fn check_count(count: usize, max: usize, item_bytes: f64, what: &str) -> Result<(), String> {
    if count > max {
        return Err(format!(
            "{count} is more than the maximum of {max} {what} (it would need about {} of memory; docs/limits.md)",
            memory(count as f64, item_bytes)
        ));
    }
    Ok(())
}

/// Rejects what no tube can be (called by [`Tube::validate`] after the basic checks):
/// stiffness outside [`MIN_STIFFNESS`, `MAX_STIFFNESS`], a strain above [`MAX_STRAIN`],
/// more than [`MAX_TURNS`] turns of curvature, torsion or torsional wavenumber.
pub(crate) fn check_tube(t: &Tube, index: usize) -> Result<(), ModelError> {
    let bad = |key: &'static str, problem: String| ModelError::Tube {
        index,
        key: key.into(),
        problem,
    };
    for (key, v) in [
        ("bending_stiffness", t.bending_stiffness),
        ("torsional_stiffness", t.torsional_stiffness),
    ] {
        if !(MIN_STIFFNESS..=MAX_STIFFNESS).contains(&v) {
            return Err(bad(key, format!(
                "{v:e} N·m² is outside the accepted range [{MIN_STIFFNESS:e}, {MAX_STIFFNESS:e}] (docs/limits.md)"
            )));
        }
    }
    let (curvature, torsion) = (t.precurvature.max_curvature(), t.precurvature.max_torsion());
    if let Some(od) = t.outer_diameter {
        let strain = 0.5 * od * curvature;
        if strain > MAX_STRAIN {
            return Err(bad("curvature", format!(
                "{} 1/m bends the outer surface by a strain outer_diameter / 2 × curvature = {:.3e} % (outer_diameter {od} m), more than {} %: no tube can be bent that far (docs/limits.md)",
                curvature, strain * 100.0, MAX_STRAIN * 100.0
            )));
        }
    }
    let wavenumber = curvature * (t.bending_stiffness / t.torsional_stiffness).sqrt();
    let curved_length = t.precurvature.curved_length(t.length);
    for (key, what, rate) in [
        ("curvature", "curvature × curved_length", curvature),
        ("torsion", "torsion × curved_length", torsion),
        (
            "torsional_stiffness",
            "curvature × √(bending_stiffness / torsional_stiffness) × curved_length",
            wavenumber,
        ),
    ] {
        let angle = rate * curved_length;
        if angle > 2.0 * PI * MAX_TURNS {
            return Err(bad(key, format!(
                "{what} = {angle:.3e} rad is {:.3e} turns over the curved part, more than the {MAX_TURNS} turns any tube can make (docs/limits.md)",
                angle / (2.0 * PI)
            )));
        }
    }
    Ok(())
}
