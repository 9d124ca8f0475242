//! Sweeps: a base file, a parameter and its values, every variant validated when the sweep
//! is built, and their parallel run.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::apply::apply;
use super::error::{EvaluateError, SweepError};
use super::evaluate::{evaluate, Measure, SweepPoint};
use super::path::ParamPath;
use crate::mechanics::SolverOptions;
use crate::numerics::parallel;
use crate::study::Scenario;

/// `count` evenly spaced values from `from` to `to`, ends included exactly (`[from]` for a count
/// of 1, empty for 0).
pub fn linspace(from: f64, to: f64, count: usize) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![from],
        _ => (0..count)
            .map(|i| {
                if i + 1 == count {
                    to
                } else {
                    from + (to - from) * i as f64 / (count - 1) as f64
                }
            })
            .collect(),
    }
}

/// A sweep: a base file, a parameter and its values. Every variant is built and validated by
/// [`Sweep::new`], so a sweep that exists can be run.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The file varied.
    pub base: Scenario,
    /// The parameter varied.
    pub path: ParamPath,
    /// The values, in order.
    pub values: Vec<f64>,
    /// What is computed for each value.
    pub measure: Measure,
    variants: Vec<Scenario>,
}

impl Sweep {
    /// Builds and validates every variant of `base` with `path` set to each of `values`.
    pub fn new(base: Scenario, path: ParamPath, values: Vec<f64>) -> Result<Self, SweepError> {
        let measure = Measure::for_path(&base, &path)?;
        path.values_in(&base)?;
        let variants = values
            .iter()
            .map(|&v| apply(&base, &path, v))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Sweep {
            base,
            path,
            values,
            measure,
            variants,
        })
    }

    /// The variants, one per value.
    pub fn variants(&self) -> &[Scenario] {
        &self.variants
    }
}

/// Progress of a run: variants done and in all.
pub type Progress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Runs one sweep in parallel; see [`run_sweeps`].
pub fn run_sweep(
    sweep: &Sweep,
    options: &SolverOptions,
    progress: Progress<'_>,
) -> Result<Vec<SweepPoint>, SweepError> {
    let mut all = run_sweeps(std::slice::from_ref(sweep), options, progress)?;
    Ok(all.pop().expect("one sweep"))
}

/// Runs several sweeps at once: every variant of every sweep is an independent job, and the
/// jobs run in parallel (rayon; E's metric is parallel too, and rayon shares the cores between
/// the two levels). Identical variants (the same file and measure, e.g. a point two sweeps
/// share) are evaluated once. `progress(done, total)` is called before and after each job,
/// from any thread (before it, so that a caller that stops the run by unwinding from its
/// callback, as Python's Ctrl-C does, stops the jobs rayon has not begun at once: rayon runs
/// a panicking job's siblings to their end). Returns the points of each sweep in the order
/// of its values; the first error (in sweep and value order) if any variant fails.
pub fn run_sweeps(
    sweeps: &[Sweep],
    options: &SolverOptions,
    progress: Progress<'_>,
) -> Result<Vec<Vec<SweepPoint>>, SweepError> {
    // Distinct jobs, and for every (sweep, value) the job it needs.
    let mut jobs: Vec<(&Scenario, Measure, f64)> = Vec::new();
    let mut job_of: Vec<Vec<usize>> = Vec::with_capacity(sweeps.len());
    for s in sweeps {
        let mut ids = Vec::with_capacity(s.variants.len());
        for (v, &value) in s.variants.iter().zip(&s.values) {
            let id = match jobs.iter().position(|(f, m, _)| *m == s.measure && *f == v) {
                Some(id) => id,
                None => {
                    jobs.push((v, s.measure, value));
                    jobs.len() - 1
                }
            };
            ids.push(id);
        }
        job_of.push(ids);
    }
    let total = jobs.len();
    let done = AtomicUsize::new(0);
    progress(0, total);
    let results: Vec<Result<SweepPoint, EvaluateError>> =
        parallel::map_each(&jobs, |&(file, measure, value)| {
            progress(done.load(Ordering::Relaxed), total);
            let r = evaluate(file, measure, value, options);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        });
    sweeps
        .iter()
        .zip(&job_of)
        .map(|(s, ids)| {
            s.values
                .iter()
                .zip(ids)
                .map(|(&value, &id)| match &results[id] {
                    Ok(point) => Ok(SweepPoint {
                        value,
                        ..point.clone()
                    }),
                    Err(source) => Err(SweepError::Evaluate {
                        path: s.path.to_string(),
                        value,
                        source: Box::new(source.clone()),
                    }),
                })
                .collect()
        })
        .collect()
}
