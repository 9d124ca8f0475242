//! The hysteresis loop of a rotation cycle (docs/friction.md, section 5; the data behind
//! `cannula hysteresis`): tube K's rotation input runs r0 → r0 + A → r0 − A → r0 + A, later
//! cycles repeating the last two legs, each step solved from the previous one.

use thiserror::Error;

use super::band::relative_tip_angle;
use super::solution::FrictionSolution;
use super::solver::FrictionSolver;
use crate::mechanics::SolveError;
use crate::model::{Configuration, Robot, Rotation};

/// Tip angles that differ from the reversal's by more than this (rad) have moved.
pub const DEAD_BAND_THRESHOLD: f64 = 1e-9;

/// What to run: tube K, the amplitude A, the cycles C and the step S.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HysteresisSpec {
    /// Tube K (0-based, innermost first) whose rotation input is cycled.
    pub tube: usize,
    /// Amplitude A (rad), positive.
    pub amplitude: f64,
    /// Cycles C ≥ 1.
    pub cycles: usize,
    /// Largest input step S (rad), positive: each leg is split into ⌈|Δ|/S⌉ equal steps.
    pub step: f64,
}

impl HysteresisSpec {
    /// One cycle of amplitude `amplitude` for tube `tube` in steps of 0.01 rad.
    pub fn new(tube: usize, amplitude: f64) -> Self {
        HysteresisSpec {
            tube,
            amplitude,
            cycles: 1,
            step: 0.01,
        }
    }
}

/// One point of the loop.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HysteresisPoint {
    /// Tube K's rotation input (rad).
    pub rotation: f64,
    /// ψ_i at each tube's end (rad; `None` for a retracted tube).
    pub tip_angles: Vec<Option<f64>>,
    /// p(L) (m).
    pub tip_position: [f64; 3],
    /// The friction work of the step that reached this point (J).
    pub dissipation: f64,
    /// The torque of tube K's actuator (N·m), `None` without friction.
    pub input_torque: Option<f64>,
}

/// The loop: its points and its measures over the last cycle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HysteresisLoop {
    /// Every point from the start on.
    pub points: Vec<HysteresisPoint>,
    /// The largest difference in input between the falling and rising branches of the last
    /// cycle at equal ψ_N − ψ_1 at the tip (rad).
    pub width: f64,
    /// The input travel after the last reversal during which the tip angles relative to the
    /// innermost tube's stay within 1e-9 rad of their values there (rad; to within one step;
    /// the whole last leg if they never move).
    pub dead_band: f64,
    /// Σ dissipation over the last cycle (J).
    pub dissipated_energy: f64,
    /// The work tube K's actuator put in over the last cycle (J), by the trapezoidal rule on
    /// its torque; `None` without friction.
    pub input_work: Option<f64>,
}

impl HysteresisLoop {
    /// Every number of the loop: each point's present tip angles, tip position, rotation,
    /// dissipation and input torque, then the width, dead band, dissipated energy and input
    /// work — what a caller checks for finiteness before writing the loop.
    pub fn numbers(&self) -> impl Iterator<Item = &f64> + '_ {
        self.points
            .iter()
            .flat_map(|p| {
                p.tip_angles
                    .iter()
                    .flatten()
                    .chain(&p.tip_position)
                    .chain([&p.rotation, &p.dissipation])
                    .chain(p.input_torque.iter())
            })
            .chain([&self.width, &self.dead_band, &self.dissipated_energy])
            .chain(self.input_work.iter())
    }
}

/// Why a loop could not be run.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum HysteresisError {
    /// A setting is invalid.
    #[error("{key}: {problem}")]
    Input {
        /// The setting: `tube`, `amplitude`, `cycles` or `step`.
        key: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// A step's solve failed.
    #[error("the step to rotation {rotation} (point {point}) failed: {source}")]
    Solve {
        /// Index of the point.
        point: usize,
        /// Tube K's input there (rad).
        rotation: f64,
        /// The solver's error.
        #[source]
        source: SolveError,
    },
}

fn input(key: &'static str, problem: String) -> HysteresisError {
    HysteresisError::Input { key, problem }
}

/// Checks `spec` against `robot` and `config` (tube K exists and is extended).
fn check(
    robot: &Robot,
    config: &Configuration,
    spec: &HysteresisSpec,
) -> Result<(), HysteresisError> {
    let n = robot.len();
    if spec.tube >= n {
        return Err(input(
            "tube",
            format!(
                "tube {} does not exist (the robot has {n} tube{}, 1 to {n})",
                spec.tube + 1,
                if n == 1 { "" } else { "s" }
            ),
        ));
    }
    if !(spec.amplitude > 0.0 && spec.amplitude.is_finite()) {
        return Err(input(
            "amplitude",
            format!(
                "must be a positive number of radians, got {}",
                spec.amplitude
            ),
        ));
    }
    if !(spec.step > 0.0 && spec.step.is_finite()) {
        return Err(input(
            "step",
            format!("must be a positive number of radians, got {}", spec.step),
        ));
    }
    if spec.cycles == 0 {
        return Err(input("cycles", "must be at least 1".into()));
    }
    let legs = (2.0 * spec.amplitude / spec.step).ceil();
    if legs > 1e6 {
        return Err(input(
            "step",
            format!(
                "{} rad makes {legs:.0} steps per leg of amplitude {}, more than 10⁶",
                spec.step, spec.amplitude
            ),
        ));
    }
    if config.extension.get(spec.tube).is_some_and(|&e| e <= 0.0) {
        return Err(input(
            "tube",
            format!(
                "tube {} is retracted (extension ≤ 0): turning it moves nothing",
                spec.tube + 1
            ),
        ));
    }
    Ok(())
}

/// Tube K's inputs after the start: the legs r0 → r0 + A → r0 − A → r0 + A (then C − 1 more
/// of the last two), each in ⌈|Δ|/S⌉ equal steps; and the index where each leg ends.
pub fn rotation_inputs(r0: f64, spec: &HysteresisSpec) -> (Vec<f64>, Vec<usize>) {
    let a = spec.amplitude;
    let mut targets = vec![r0 + a];
    for _ in 0..spec.cycles {
        targets.push(r0 - a);
        targets.push(r0 + a);
    }
    let (mut out, mut ends, mut from) = (Vec::new(), Vec::new(), r0);
    for to in targets {
        let n = ((to - from).abs() / spec.step).ceil().max(1.0) as usize;
        out.extend((1..=n).map(|k| {
            if k == n {
                to
            } else {
                from + (to - from) * k as f64 / n as f64
            }
        }));
        ends.push(out.len());
        from = to;
    }
    (out, ends)
}

/// `config` with tube K's input set to `r`.
fn with_rotation(config: &Configuration, tube: usize, r: f64) -> Configuration {
    let mut c = config.clone();
    match &mut c.rotation {
        Rotation::Base(v) | Rotation::Actuator(v) => v[tube] = r,
    }
    c
}

/// The equilibria along tube K's inputs `inputs`, from the solver's initial state at `config`
/// (first element) then one step per input.
pub fn run_rotation(
    solver: &mut FrictionSolver,
    robot: &Robot,
    config: &Configuration,
    tube: usize,
    inputs: &[f64],
) -> Result<Vec<FrictionSolution>, HysteresisError> {
    let r0 = config.rotation.values().get(tube).copied().unwrap_or(0.0);
    let fail = |point, rotation| {
        move |source| HysteresisError::Solve {
            point,
            rotation,
            source,
        }
    };
    let mut out = vec![solver.solve(robot, config).map_err(fail(0, r0))?];
    let mut previous = config.clone();
    for (k, &r) in inputs.iter().enumerate() {
        let next = with_rotation(config, tube, r);
        let sol = solver
            .solve_step(robot, &next, &out[k], &previous)
            .map_err(fail(k + 1, r))?;
        out.push(sol);
        previous = next;
    }
    Ok(out)
}

/// Runs the loop of `spec` from the solver's initial state at `config`.
pub fn hysteresis(
    solver: &mut FrictionSolver,
    robot: &Robot,
    config: &Configuration,
    spec: &HysteresisSpec,
) -> Result<HysteresisLoop, HysteresisError> {
    check(robot, config, spec)?;
    config
        .validate(robot, "")
        .map_err(|e| HysteresisError::Solve {
            point: 0,
            rotation: 0.0,
            source: e.into(),
        })?;
    let r0 = config.rotation.values()[spec.tube];
    let (inputs, ends) = rotation_inputs(r0, spec);
    let point = |rotation: f64, s: &FrictionSolution| {
        let p = s.tip_position();
        HysteresisPoint {
            rotation,
            tip_angles: s.tip_angles(),
            tip_position: [p.x, p.y, p.z],
            dissipation: s.dissipation(),
            input_torque: s.base_torques()[spec.tube],
        }
    };
    // Only the previous state is kept: a state holds its whole grid.
    let fail = |point, rotation| {
        move |source| HysteresisError::Solve {
            point,
            rotation,
            source,
        }
    };
    let mut state = solver.solve(robot, config).map_err(fail(0, r0))?;
    let mut points = Vec::with_capacity(inputs.len() + 1);
    points.push(point(r0, &state));
    let mut previous = config.clone();
    for (k, &r) in inputs.iter().enumerate() {
        let next = with_rotation(config, spec.tube, r);
        state = solver
            .solve_step(robot, &next, &state, &previous)
            .map_err(fail(k + 1, r))?;
        points.push(point(r, &state));
        previous = next;
    }
    // Points of the last cycle: the falling leg from its start, the rising leg from its start.
    let (fall_start, rise_start) = (ends[ends.len() - 3], ends[ends.len() - 2]);
    let fall = &points[fall_start..=rise_start];
    let rise = &points[rise_start..];
    Ok(HysteresisLoop {
        width: width(fall, rise),
        dead_band: dead_band(rise),
        dissipated_energy: points[fall_start + 1..].iter().map(|p| p.dissipation).sum(),
        input_work: input_work(&points[fall_start..]),
        points,
    })
}

/// The work of tube K's actuator along `points` (trapezoidal rule).
fn input_work(points: &[HysteresisPoint]) -> Option<f64> {
    points
        .windows(2)
        .map(|w| {
            Some(0.5 * (w[0].input_torque? + w[1].input_torque?) * (w[1].rotation - w[0].rotation))
        })
        .sum()
}

/// Inputs where the branch `points` has output `y` (linear interpolation; both ends of a flat
/// piece at y).
fn inputs_at(points: &[(f64, f64)], y: f64, out: &mut Vec<f64>) {
    out.clear();
    for w in points.windows(2) {
        let ((r0, y0), (r1, y1)) = (w[0], w[1]);
        if y0 == y1 {
            if y0 == y {
                out.extend([r0, r1]);
            }
        } else if (y0 - y) * (y1 - y) <= 0.0 {
            out.push(r0 + (y - y0) * (r1 - r0) / (y1 - y0));
        }
    }
}

/// The loop's width: the largest |r_fall − r_rise| at equal ψ_N − ψ_1 at the tip, every point
/// of each branch against the other branch.
fn width(fall: &[HysteresisPoint], rise: &[HysteresisPoint]) -> f64 {
    let branch = |b: &[HysteresisPoint]| -> Vec<(f64, f64)> {
        b.iter()
            .map(|p| (p.rotation, relative_tip_angle(&p.tip_angles)))
            .collect()
    };
    let (f, r) = (branch(fall), branch(rise));
    let mut widest = 0.0f64;
    let mut found = Vec::new();
    for (this, other) in [(&f, &r), (&r, &f)] {
        for &(rin, y) in this.iter() {
            inputs_at(other, y, &mut found);
            for &x in &found {
                widest = widest.max((rin - x).abs());
            }
        }
    }
    widest
}

/// The input travel after the branch's first point during which every tip angle relative to
/// the innermost tube's stays within [`DEAD_BAND_THRESHOLD`] of its value there.
fn dead_band(branch: &[HysteresisPoint]) -> f64 {
    let relative = |p: &HysteresisPoint| -> Vec<f64> {
        let first = p.tip_angles.iter().find_map(|a| *a).unwrap_or(0.0);
        p.tip_angles
            .iter()
            .map(|a| a.map_or(0.0, |v| v - first))
            .collect()
    };
    let start = relative(&branch[0]);
    let mut travel = 0.0;
    for p in &branch[1..] {
        let moved = relative(p)
            .iter()
            .zip(&start)
            .any(|(a, b)| (a - b).abs() > DEAD_BAND_THRESHOLD);
        if moved {
            return travel;
        }
        travel = (p.rotation - branch[0].rotation).abs();
    }
    travel
}
