//! The method: CMA-ES (the `cmaes` crate) with restarts of growing population.

use cmaes::{CMAESOptions, DVector};

use super::objective::{Objective, INFEASIBLE};

/// What a phase reports after each generation: evaluations so far (of this phase) and the
/// best value so far.
pub(crate) type Report<'a> = &'a (dyn Fn(usize, f64) + Sync);

/// The best point of a phase and its value.
#[derive(Debug, Clone)]
pub(crate) struct Best {
    pub x: Vec<f64>,
    pub value: f64,
}

/// Default CMA-ES population for n variables, 4 + ⌊3 ln n⌋ (Hansen's).
fn population(n: usize) -> usize {
    4 + (3.0 * (n.max(1) as f64).ln()).floor() as usize
}

/// Minimises the objective over the variables after `head` (held fixed) from `start` (the
/// full point, head included, and its known value) with CMA-ES, initial step `sigma`, within `budget`
/// evaluations; when a run stops early (its own tolerances) it restarts from the best point
/// with twice the population (IPOP) and the next seed. Candidates of one generation are
/// evaluated in parallel (rayon); the outcome depends only on the seed.
pub(crate) fn cmaes_phase(
    objective: &Objective,
    start: &Best,
    sigma: f64,
    budget: usize,
    seed: u64,
    head: usize,
    report: Report,
) -> Best {
    let mut best = start.clone();
    let fixed = start.x[..head].to_vec();
    let full = |y: &[f64]| -> Vec<f64> { fixed.iter().chain(y).copied().collect() };
    let n = start.x.len() - head;
    let before = objective.count();
    let used = || objective.count() - before;
    let mut lambda = population(n);
    let mut restart = 0u64;
    while n > 0 && budget.saturating_sub(used()) >= lambda {
        let generations = (budget - used()) / lambda;
        let f = |y: &DVector<f64>| objective.penalised(&full(y.as_slice()));
        let options = CMAESOptions::new(best.x[head..].to_vec(), sigma)
            .population_size(lambda)
            .max_generations(generations)
            .seed(seed.wrapping_add(restart.wrapping_mul(0x9E37_79B9_7F4A_7C15)))
            .tol_fun(1e-13)
            .tol_x(1e-11);
        let Ok(mut cmaes) = options.build(f) else {
            break;
        };
        loop {
            let done = cmaes.next_parallel();
            if let Some(ind) = cmaes.overall_best_individual() {
                if ind.value < best.value {
                    best = Best {
                        x: full(ind.point.as_slice()),
                        value: ind.value,
                    };
                }
            }
            report(used(), best.value);
            if done.is_some() {
                break;
            }
        }
        restart += 1;
        lambda *= 2;
    }
    if best.value >= INFEASIBLE {
        best.value = INFEASIBLE;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::population;

    #[test]
    fn default_population() {
        assert_eq!(population(1), 4);
        assert_eq!(population(14), 11);
    }
}
