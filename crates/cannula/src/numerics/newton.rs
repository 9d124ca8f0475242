//! Damped Newton's method on a square nonlinear system r(x; μ) = 0, with a coarse-then-fine
//! schedule and continuation in a parameter μ ∈ [0, 1].
//!
//! A model's shooting problem implements [`NewtonSystem`]; the loop, the line search, the
//! trust region and the continuation schedule live here once for every model.

/// How finely a system is discretised for one evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Resolution {
    /// The resolution the caller asked for: the one the solution is returned on.
    Fine,
    /// A cheaper one for the first iterations (see [`NewtonSystem::has_coarse`]).
    Coarse,
}

/// What an evaluation must compute besides the residual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Output {
    /// The residual alone.
    Residual,
    /// The residual and its Jacobian ∂r/∂x.
    Jacobian,
    /// The residual, recording whatever the returned solution needs (for a shooting
    /// problem: the dense shape). The evaluation expected to be the last is of this kind.
    Solution,
}

/// A square system r(x; μ) = 0 that Newton's method can solve.
pub(crate) trait NewtonSystem {
    /// Number of unknowns (and residuals).
    fn unknowns(&self) -> usize;

    /// Whether [`Resolution::Coarse`] differs from [`Resolution::Fine`].
    fn has_coarse(&self) -> bool;

    /// Evaluates at `x` and parameter `mu`; returns max |r_i|, or +∞ if any r_i is not finite.
    fn evaluate(&mut self, x: &[f64], mu: f64, resolution: Resolution, output: Output) -> f64;

    /// The residual of the last evaluation.
    fn residual(&self) -> &[f64];

    /// The Jacobian (row-major) of the last evaluation with [`Output::Jacobian`]; it must
    /// stay as it was through later evaluations without one.
    fn jacobian(&self) -> &[f64];

    /// Whether a Jacobian is worth reusing at later iterates (the chord, or modified Newton,
    /// step): when a residual costs much less than a Jacobian, as for the loaded model's
    /// many variational columns. A reused Jacobian is kept only while each step shrinks the
    /// residual by [`CHORD_CONTRACTION`]; otherwise it is recomputed at the current iterate.
    fn reuse_jacobian(&self) -> bool {
        false
    }

    /// Whether the system's work budget is spent: Newton then takes no further iteration
    /// (as when its iterations are spent) and a bounded continuation no further stage.
    fn exhausted(&self) -> bool {
        false
    }
}

/// Iterations and the residual reached, accumulated over every attempt of one solve.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Progress {
    /// Newton iterations (Jacobian solves).
    pub iterations: usize,
    /// Largest residual component after the last evaluation.
    pub residual: f64,
    /// Continuation stages tried.
    pub stages: usize,
    /// The parameter μ of the last converged continuation stage (0 before any).
    pub reached: f64,
}

/// Bounds on the work of a continuation ([`Newton::continuation_within`]): the loaded
/// model's ramp in the load, whose stages can each be costly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct RampLimits {
    /// Most stages tried, successful or not.
    pub stages: usize,
    /// Most Newton iterations of one stage (both resolutions); a stage that needs more
    /// fails, and the next is shorter.
    pub stage_iterations: usize,
}

/// How a continuation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RampEnd {
    /// μ = 1 was reached.
    Reached,
    /// The stage length fell below [`MIN_STAGE`] (every shorter stage failed too).
    StageTooShort,
    /// [`RampLimits::stages`] stages were tried.
    Stages,
    /// The solve's Newton iterations ([`Newton::total_iterations`]) are spent.
    Iterations,
    /// The system's work budget is spent ([`NewtonSystem::exhausted`]).
    Work,
}

/// Settings of [`Newton`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Newton {
    /// Converged when every residual is at most this.
    pub tolerance: f64,
    /// Iterations allowed per attempt.
    pub max_iterations: usize,
    /// Iterations allowed over all attempts of a solve ([`Newton::new`]: [`MAX_ATTEMPTS`]
    /// times `max_iterations`).
    pub total_iterations: usize,
}

/// Coarse Newton hands over to the fine resolution below this residual.
pub(crate) const COARSE_SWITCH: f64 = 1e-6;
/// A fine step from a residual below this is expected to be the last.
const PREDICT_FINAL: f64 = 1e-5;
/// A chord step (an earlier iterate's Jacobian) is accepted when it shrinks the residual
/// at least by this factor.
pub(crate) const CHORD_CONTRACTION: f64 = 0.25;
/// Newton iterations over all attempts are capped at this many times `max_iterations`.
pub(crate) const MAX_ATTEMPTS: usize = 8;
/// Steps halve at most this many times in the line search.
const MIN_STEP: f64 = 1.0 / 1024.0;
/// A continuation gives up when its stages would be shorter than this (in μ).
const MIN_STAGE: f64 = 1e-3;

impl Newton {
    /// Newton's method with this tolerance and these iterations per attempt, at most
    /// [`MAX_ATTEMPTS`] times as many over all attempts.
    pub fn new(tolerance: f64, max_iterations: usize) -> Self {
        Newton {
            tolerance,
            max_iterations,
            total_iterations: max_iterations * MAX_ATTEMPTS,
        }
    }

    /// Newton from `x`: first on the coarse resolution down to [`COARSE_SWITCH`], then on the
    /// fine one down to the tolerance. On success the system's last evaluation is an
    /// [`Output::Solution`] at the returned `x`.
    pub fn solve<S: NewtonSystem>(
        &self,
        sys: &mut S,
        x: &mut Vec<f64>,
        mu: f64,
        progress: &mut Progress,
    ) -> bool {
        if sys.unknowns() == 0 {
            progress.residual = sys.evaluate(x, mu, Resolution::Fine, Output::Solution);
            return true;
        }
        let mut chord = false;
        let mut approx = None;
        if sys.has_coarse() {
            let mut xc = x.clone();
            if self.iterate(
                sys,
                &mut xc,
                mu,
                Resolution::Coarse,
                COARSE_SWITCH,
                false,
                &mut approx,
                progress,
            ) {
                *x = xc;
                chord = true;
            }
        }
        if !chord {
            approx = None;
        }
        self.iterate(
            sys,
            x,
            mu,
            Resolution::Fine,
            self.tolerance,
            chord,
            &mut approx,
            progress,
        )
    }

    /// Newton from `x` on one resolution down to `tol`, without handing over to another; on
    /// the coarse resolution nothing is recorded (the caller evaluates what it needs).
    pub fn solve_on<S: NewtonSystem>(
        &self,
        sys: &mut S,
        x: &mut [f64],
        mu: f64,
        resolution: Resolution,
        tol: f64,
        progress: &mut Progress,
    ) -> bool {
        let mut approx = None;
        self.iterate(sys, x, mu, resolution, tol, false, &mut approx, progress)
    }

    /// Damped Newton at one resolution. On the fine resolution the evaluation expected to be
    /// the last (the residual before the step is below [`PREDICT_FINAL`]) records the solution
    /// instead of the Jacobian; if it is not the last after all, the Jacobian is recomputed.
    /// With `chord`, the first step reuses the Jacobian left by the coarse resolution (the
    /// coarse solution is within the discretisation error of the fine one, so one step with a
    /// Jacobian accurate to that error lands near the tolerance). A system that reuses
    /// Jacobians ([`NewtonSystem::reuse_jacobian`]) keeps its Jacobian in `approx`, corrected
    /// after every step by Broyden's update, J += (Δr − J Δx) Δxᵀ / (Δxᵀ Δx), which makes
    /// the chord steps converge superlinearly instead of linearly.
    #[allow(clippy::too_many_arguments)]
    fn iterate<S: NewtonSystem>(
        &self,
        sys: &mut S,
        x: &mut [f64],
        mu: f64,
        resolution: Resolution,
        tol: f64,
        chord: bool,
        approx: &mut Option<nalgebra::DMatrix<f64>>,
        progress: &mut Progress,
    ) -> bool {
        let fine = resolution == Resolution::Fine;
        let first = if chord {
            Output::Residual
        } else {
            Output::Jacobian
        };
        let mut res = sys.evaluate(x, mu, resolution, first);
        let (mut has_jac, mut has_solution) = (true, false);
        let reuse = sys.reuse_jacobian();
        if reuse && !(chord && approx.is_some()) {
            *approx = Some(jacobian_of(sys));
        }
        // The last iterate and its residual, for Broyden's update (reusing systems only).
        let (mut r_old, mut x_old) = if reuse {
            (sys.residual().to_vec(), x.to_vec())
        } else {
            (Vec::new(), Vec::new())
        };
        // Whether the Jacobian at hand is from an earlier iterate (the coarse one, here).
        let mut stale = chord;
        // The last chord step's contraction of the residual.
        let mut rate: Option<f64> = None;
        progress.residual = res;
        for _ in 0..=self.max_iterations {
            if res <= tol {
                if fine && !has_solution {
                    res = sys.evaluate(x, mu, resolution, Output::Solution);
                    progress.residual = res;
                }
                return true;
            }
            if progress.iterations >= self.total_iterations || sys.exhausted() {
                break;
            }
            if reuse && !fine && has_jac {
                // Hand over to the fine resolution without evaluating a step predicted to
                // land within `tol` (quadratic convergence after a fresh Jacobian, the last
                // contraction after a chord step): the fine resolution evaluates it anyway.
                let predicted = if stale {
                    rate.map_or(f64::INFINITY, |q| q * res)
                } else {
                    res * res
                };
                if predicted <= tol {
                    let Some(dx) = newton_step(sys, approx.as_ref()) else {
                        return false;
                    };
                    progress.iterations += 1;
                    for (xi, d) in x.iter_mut().zip(dx.iter()) {
                        *xi += d;
                    }
                    return true;
                }
            }
            if reuse && has_jac && stale {
                progress.iterations += 1;
                let jm = approx.get_or_insert_with(|| jacobian_of(sys));
                match chord_step(sys, Some(jm), x, res, mu, resolution, fine, tol) {
                    Some((r, solution)) => {
                        rate = (r / res < CHORD_CONTRACTION).then_some(r / res);
                        res = r;
                        has_solution = solution;
                        progress.residual = res;
                        broyden(jm, x, &x_old, sys.residual(), &r_old);
                        x_old.copy_from_slice(x);
                        r_old.clone_from_slice(sys.residual());
                        continue;
                    }
                    None => {
                        res = sys.evaluate(x, mu, resolution, Output::Jacobian);
                        has_jac = true;
                        *approx = Some(jacobian_of(sys));
                    }
                }
            }
            if !has_jac {
                res = sys.evaluate(x, mu, resolution, Output::Jacobian);
                if reuse {
                    *approx = Some(jacobian_of(sys));
                }
            }
            progress.iterations += 1;
            let Some(dx) = newton_step(sys, approx.as_ref()) else {
                return false;
            };
            let output = if fine && res <= PREDICT_FINAL {
                Output::Solution
            } else if reuse {
                Output::Residual
            } else {
                Output::Jacobian
            };
            match line_search(sys, x, &dx, mu, resolution, output, tol) {
                Ok(r) => res = r,
                Err(r) => {
                    progress.residual = r;
                    return false;
                }
            }
            // A reusing system keeps the Jacobian it had, now from an earlier iterate.
            has_jac = reuse || output == Output::Jacobian;
            stale = output != Output::Jacobian;
            has_solution = output == Output::Solution;
            progress.residual = res;
            if reuse {
                if output == Output::Jacobian {
                    *approx = Some(jacobian_of(sys));
                } else if let Some(jm) = approx.as_mut() {
                    broyden(jm, x, &x_old, sys.residual(), &r_old);
                }
                x_old.copy_from_slice(x);
                r_old.clone_from_slice(sys.residual());
            }
        }
        false
    }

    /// Continuation in μ from 0 (where `x` must be the exact solution) to 1, with a secant
    /// predictor and adaptive stage length. On success `x` solves μ = 1 and the system's last
    /// evaluation is its [`Output::Solution`].
    pub fn continuation<S: NewtonSystem>(
        &self,
        sys: &mut S,
        x: &mut Vec<f64>,
        progress: &mut Progress,
    ) -> bool {
        self.continuation_within(sys, x, progress, None) == RampEnd::Reached
    }

    /// [`Newton::continuation`] within `limits`, if any: at most that many stages, each of at
    /// most that many iterations, and no stage begun once the solve's iterations are spent.
    /// Stages start at 0.25, grow by half after a success and halve after a failure, down to
    /// [`MIN_STAGE`]. Whatever the end, `x` is the solution at `progress.reached`, the μ of
    /// the last converged stage.
    pub fn continuation_within<S: NewtonSystem>(
        &self,
        sys: &mut S,
        x: &mut Vec<f64>,
        progress: &mut Progress,
        limits: Option<RampLimits>,
    ) -> RampEnd {
        let first_stage = progress.stages;
        let mut mu: f64 = 0.0;
        let mut dmu: f64 = 0.25;
        let mut prev_x = x.clone();
        let mut prev_mu = 0.0;
        progress.reached = 0.0;
        while mu < 1.0 {
            let mut stage = *self;
            if let Some(l) = limits {
                if progress.stages - first_stage >= l.stages {
                    return RampEnd::Stages;
                }
                if progress.iterations >= self.total_iterations {
                    return RampEnd::Iterations;
                }
                if sys.exhausted() {
                    return RampEnd::Work;
                }
                stage.total_iterations =
                    (progress.iterations + l.stage_iterations).min(self.total_iterations);
            }
            let next = (mu + dmu).min(1.0);
            let mut trial: Vec<f64> = x.clone();
            if mu > prev_mu {
                let f = (next - mu) / (mu - prev_mu);
                for i in 0..trial.len() {
                    trial[i] += f * (x[i] - prev_x[i]);
                }
            }
            progress.stages += 1;
            let before_its = progress.iterations;
            let ok_trace = stage.solve(sys, &mut trial, next, progress);
            if std::env::var_os("CANNULA_TRACE").is_some() {
                eprintln!("TRACE stage {} mu={mu:.4} next={next:.4} ok={ok_trace} its={} res={:.3e}", progress.stages, progress.iterations - before_its, progress.residual);
            }
            if ok_trace {
                prev_x.clone_from(x);
                prev_mu = mu;
                *x = trial;
                mu = next;
                progress.reached = mu;
                dmu *= 1.5;
            } else {
                dmu *= 0.5;
                if dmu < MIN_STAGE {
                    return RampEnd::StageTooShort;
                }
            }
        }
        RampEnd::Reached
    }
}

/// One chord step from `x` (residual `res`) with the system's earlier Jacobian, taken in
/// full: `Some((residual, whether the solution was recorded))` when it shrinks the residual
/// by [`CHORD_CONTRACTION`] or meets `tol`; otherwise `x` is left as it was and `None`.
#[allow(clippy::too_many_arguments)]
fn chord_step<S: NewtonSystem>(
    sys: &mut S,
    jm: Option<&nalgebra::DMatrix<f64>>,
    x: &mut [f64],
    res: f64,
    mu: f64,
    resolution: Resolution,
    fine: bool,
    tol: f64,
) -> Option<(f64, bool)> {
    let dx = newton_step(sys, jm)?;
    let output = if fine && res <= PREDICT_FINAL {
        Output::Solution
    } else {
        Output::Residual
    };
    let trial: Vec<f64> = x.iter().zip(dx.iter()).map(|(a, b)| a + b).collect();
    let r = sys.evaluate(&trial, mu, resolution, output);
    if r <= CHORD_CONTRACTION * res || r <= tol {
        x.copy_from_slice(&trial);
        Some((r, output == Output::Solution))
    } else {
        None
    }
}

/// The system's last Jacobian as a matrix.
fn jacobian_of<S: NewtonSystem>(sys: &S) -> nalgebra::DMatrix<f64> {
    let c = sys.unknowns();
    nalgebra::DMatrix::from_row_slice(c, c, sys.jacobian())
}

/// Broyden's ("good") update of `jm` for the step from `x_old` to `x`, where the residual
/// went from `r_old` to `r`: J += (Δr − J Δx) Δxᵀ / (Δxᵀ Δx), so that J Δx = Δr; nothing
/// for a zero or non-finite step.
fn broyden(jm: &mut nalgebra::DMatrix<f64>, x: &[f64], x_old: &[f64], r: &[f64], r_old: &[f64]) {
    let c = x.len();
    let dx = nalgebra::DVector::from_iterator(c, x.iter().zip(x_old).map(|(a, b)| a - b));
    let dr = nalgebra::DVector::from_iterator(c, r.iter().zip(r_old).map(|(a, b)| a - b));
    let norm2 = dx.norm_squared();
    if !(norm2 > 0.0 && norm2.is_finite()) || dr.iter().any(|v| !v.is_finite()) {
        return;
    }
    let defect = dr - &*jm * &dx;
    *jm += defect * dx.transpose() / norm2;
}

/// The Newton step −J⁻¹r with `jac` for J (the system's last Jacobian when `None`),
/// shortened so that no unknown moves by more than 1 (trust region); `None` when J is
/// singular or the step is not finite.
fn newton_step<S: NewtonSystem>(
    sys: &S,
    jac: Option<&nalgebra::DMatrix<f64>>,
) -> Option<nalgebra::DVector<f64>> {
    let c = sys.unknowns();
    let rhs = nalgebra::DVector::from_iterator(c, sys.residual().iter().map(|v| -v));
    let jac = jac.cloned().unwrap_or_else(|| jacobian_of(sys));
    let mut dx = jac.lu().solve(&rhs)?;
    if dx.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let big = dx.amax();
    if big > 1.0 {
        dx /= big;
    }
    Some(dx)
}

/// Backtracking (Armijo on |r|²) along `dx` from `x`; returns the new max |r|, or as an error
/// the last one tried when the step had to shrink below [`MIN_STEP`].
fn line_search<S: NewtonSystem>(
    sys: &mut S,
    x: &mut [f64],
    dx: &nalgebra::DVector<f64>,
    mu: f64,
    resolution: Resolution,
    output: Output,
    tol: f64,
) -> Result<f64, f64> {
    let norm2 = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let f0 = norm2(sys.residual());
    let x0 = x.to_vec();
    let mut alpha = 1.0;
    loop {
        for i in 0..x.len() {
            x[i] = x0[i] + alpha * dx[i];
        }
        let res = sys.evaluate(x, mu, resolution, output);
        if norm2(sys.residual()) <= (1.0 - 1e-4 * alpha) * f0 || res <= tol {
            return Ok(res);
        }
        alpha *= 0.5;
        if alpha < MIN_STEP {
            return Err(res);
        }
    }
}
