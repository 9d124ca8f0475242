//! Settings of the optimiser, with their defaults and checks.

use crate::model::Robot;

/// Settings of [`optimize`](super::optimize) (the `[optimize]` table of an input file). The
/// defaults are chosen so that the paper's pair (κ = 12 1/m, 160°, 10 cm) is optimised in well
/// under a minute on two cores; see `docs/optimize.md`.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeSettings {
    /// K, the number of interior knots (at t_j = 1 − (1 − j/(K + 1))², denser towards the
    /// end). Default 3.
    pub knots: usize,
    /// Number of E evaluations (eq. 14) the search may spend, coarse and full resolution
    /// together (the baselines and the final report come on top). Default 3000 (the paper
    /// pair's search is within a few per cent of its level there; docs/optimize.md).
    pub budget: usize,
    /// Seed of the search's random numbers. Default 0.
    pub seed: u64,
    /// Shapes of the optimised deployment (its `steps`), at which E is minimised and reported.
    /// Default 200, as in the paper.
    pub steps: usize,
    /// Samples per shape (its `samples`). Default 1000, as in the paper.
    pub samples: usize,
    /// Shapes per deployment during the coarse global phase (at most `steps`). Default 50 (a
    /// divisor of the default `steps`, so the coarse shapes are among the final ones).
    pub coarse_steps: usize,
    /// Samples per shape during the coarse global phase (at most `samples`). Default 250.
    pub coarse_samples: usize,
    /// Share of `budget` spent on the local refinement at full resolution, in [0, 1).
    /// Default 0.02 (each full-resolution evaluation costs ~6 coarse ones, and on the paper
    /// pair the coarse optimum is within 1 % of the full-resolution one).
    pub refine_share: f64,
    /// Extensions never decrease (insertion only: a needle in tissue cannot back out).
    /// Default true.
    pub insertion_only: bool,
    /// The largest distance (rad) a tube's rotation input may leave the straight line between
    /// its start and target values; `None` (the default) for no bound.
    pub max_rotation_excursion: Option<f64>,
    /// Tubes (numbered from 1, innermost first) whose rotation input is held on that straight
    /// line (constant when the start is the default one). Default none.
    pub fixed_rotation: Vec<usize>,
    /// Initial step of the global phase, in the search's units (rad for rotations; for
    /// extensions, the relative weight of a knot interval). Default 0.5.
    pub step_size: f64,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            knots: 3,
            budget: 3000,
            seed: 0,
            steps: 200,
            samples: 1000,
            coarse_steps: 50,
            coarse_samples: 250,
            refine_share: 0.02,
            insertion_only: true,
            max_rotation_excursion: None,
            fixed_rotation: Vec::new(),
            step_size: 0.5,
        }
    }
}

/// A bad setting: the key (within `[optimize]`) and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("optimize.{key}: {problem}")]
pub struct SettingError {
    /// The key, e.g. `knots`.
    pub key: String,
    /// What is wrong.
    pub problem: String,
}

impl OptimizeSettings {
    /// The names of the settings, as keys of the `[optimize]` table.
    pub const KEYS: &'static [&'static str] = &[
        "knots",
        "budget",
        "seed",
        "steps",
        "samples",
        "coarse_steps",
        "coarse_samples",
        "refine_share",
        "insertion_only",
        "max_rotation_excursion",
        "fixed_rotation",
        "step_size",
    ];

    /// Checks every setting against `robot`: K ≥ 1, a budget of at least 1, at least one
    /// shape and two samples at both resolutions, `refine_share` in [0, 1), a positive finite
    /// excursion and step, and fixed tubes that exist, each named once.
    pub fn validate(&self, robot: &Robot) -> Result<(), SettingError> {
        let bad = |key: &str, problem: String| {
            Err(SettingError {
                key: key.into(),
                problem,
            })
        };
        if self.knots == 0 {
            return bad(
                "knots",
                "must be at least 1 (interior waypoints), got 0".into(),
            );
        }
        if self.budget == 0 {
            return bad("budget", "must be at least 1 (E evaluations), got 0".into());
        }
        for (key, v, min) in [
            ("steps", self.steps, 1),
            ("samples", self.samples, 2),
            ("coarse_steps", self.coarse_steps, 1),
            ("coarse_samples", self.coarse_samples, 2),
        ] {
            if v < min {
                return bad(key, format!("must be at least {min}, got {v}"));
            }
        }
        if !(0.0..1.0).contains(&self.refine_share) {
            return bad(
                "refine_share",
                format!("must be in [0, 1), got {}", self.refine_share),
            );
        }
        if let Some(x) = self.max_rotation_excursion {
            if !(x.is_finite() && x > 0.0) {
                return bad(
                    "max_rotation_excursion",
                    format!("must be a positive number of radians, got {x}"),
                );
            }
        }
        if !(self.step_size.is_finite() && self.step_size > 0.0) {
            return bad(
                "step_size",
                format!("must be positive, got {}", self.step_size),
            );
        }
        for (i, &k) in self.fixed_rotation.iter().enumerate() {
            if k == 0 || k > robot.len() {
                return bad(
                    &format!("fixed_rotation[{}]", i + 1),
                    format!("tube {k} does not exist (tubes are 1..{})", robot.len()),
                );
            }
            if self.fixed_rotation[..i].contains(&k) {
                return bad(
                    &format!("fixed_rotation[{}]", i + 1),
                    format!("tube {k} is named twice"),
                );
            }
        }
        Ok(())
    }
}
