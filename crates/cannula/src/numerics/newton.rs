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
}

/// Settings of [`Newton`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Newton {
    /// Converged when every residual is at most this.
    pub tolerance: f64,
    /// Iterations allowed per attempt; over all attempts of a solve at most
    /// [`MAX_ATTEMPTS`] times this.
    pub max_iterations: usize,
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

impl Newton {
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
        let mut pass = Pass {
            sys,
            x,
            approx,
            progress,
            mu,
            resolution,
            tol,
            fine: resolution == Resolution::Fine,
            reuse: false,
            res: 0.0,
            has_jac: true,
            has_solution: false,
            stale: chord,
            rate: None,
            r_old: Vec::new(),
            x_old: Vec::new(),
        };
        pass.begin(chord);
        for _ in 0..=self.max_iterations {
            if pass.res <= tol {
                pass.finish();
                return true;
            }
            if pass.progress.iterations >= self.max_iterations * MAX_ATTEMPTS {
                break;
            }
            if let Some(done) = pass.hand_over() {
                return done;
            }
            if pass.chord() {
                continue;
            }
            if !pass.newton() {
                return false;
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
        let mut mu: f64 = 0.0;
        let mut dmu: f64 = 0.25;
        let mut prev_x = x.clone();
        let mut prev_mu = 0.0;
        while mu < 1.0 {
            let next = (mu + dmu).min(1.0);
            let mut trial: Vec<f64> = x.clone();
            if mu > prev_mu {
                let f = (next - mu) / (mu - prev_mu);
                for i in 0..trial.len() {
                    trial[i] += f * (x[i] - prev_x[i]);
                }
            }
            progress.stages += 1;
            if self.solve(sys, &mut trial, next, progress) {
                prev_x.clone_from(x);
                prev_mu = mu;
                *x = trial;
                mu = next;
                dmu *= 1.5;
            } else {
                dmu *= 0.5;
                if dmu < 1e-3 {
                    return false;
                }
            }
        }
        true
    }
}

/// One damped Newton pass at one resolution ([`Newton::iterate`]): the system, the iterate
/// and what the loop knows about them between iterations.
struct Pass<'p, S> {
    sys: &'p mut S,
    x: &'p mut [f64],
    /// The Jacobian kept by a system that reuses Jacobians, corrected by Broyden's update.
    approx: &'p mut Option<nalgebra::DMatrix<f64>>,
    progress: &'p mut Progress,
    mu: f64,
    resolution: Resolution,
    tol: f64,
    /// Whether this is the fine resolution (the one the solution is recorded on).
    fine: bool,
    /// [`NewtonSystem::reuse_jacobian`].
    reuse: bool,
    /// max |r_i| at `x`.
    res: f64,
    /// Whether the system holds a Jacobian to step with.
    has_jac: bool,
    /// Whether the last evaluation recorded the solution.
    has_solution: bool,
    /// Whether the Jacobian at hand is from an earlier iterate (the coarse one, at first).
    stale: bool,
    /// The last chord step's contraction of the residual.
    rate: Option<f64>,
    /// The last iterate's residual, for Broyden's update (reusing systems only).
    r_old: Vec<f64>,
    /// The last iterate, for Broyden's update (reusing systems only).
    x_old: Vec<f64>,
}

impl<S: NewtonSystem> Pass<'_, S> {
    /// The first evaluation at `x`: the residual alone with `chord` (the coarse Jacobian is
    /// reused), else with the Jacobian.
    fn begin(&mut self, chord: bool) {
        let first = if chord {
            Output::Residual
        } else {
            Output::Jacobian
        };
        self.res = self.sys.evaluate(self.x, self.mu, self.resolution, first);
        self.reuse = self.sys.reuse_jacobian();
        if self.reuse && !(chord && self.approx.is_some()) {
            *self.approx = Some(jacobian_of(self.sys));
        }
        if self.reuse {
            self.r_old = self.sys.residual().to_vec();
            self.x_old = self.x.to_vec();
        }
        self.progress.residual = self.res;
    }

    /// Converged: on the fine resolution, records the solution if the last evaluation did
    /// not.
    fn finish(&mut self) {
        if self.fine && !self.has_solution {
            self.res = self
                .sys
                .evaluate(self.x, self.mu, self.resolution, Output::Solution);
            self.progress.residual = self.res;
        }
    }

    /// A reusing system on the coarse resolution hands over to the fine one without
    /// evaluating a step predicted to land within `tol` (quadratic convergence after a fresh
    /// Jacobian, the last contraction after a chord step): the fine resolution evaluates it
    /// anyway. `Some(converged)` when the pass ends here.
    fn hand_over(&mut self) -> Option<bool> {
        if !(self.reuse && !self.fine && self.has_jac) {
            return None;
        }
        let predicted = if self.stale {
            self.rate.map_or(f64::INFINITY, |q| q * self.res)
        } else {
            self.res * self.res
        };
        if predicted <= self.tol {
            let Some(dx) = newton_step(self.sys, self.approx.as_ref()) else {
                return Some(false);
            };
            self.progress.iterations += 1;
            for (xi, d) in self.x.iter_mut().zip(dx.iter()) {
                *xi += d;
            }
            return Some(true);
        }
        None
    }

    /// A reusing system with an earlier iterate's Jacobian tries a chord step; `true` when
    /// it was taken. When it fails, the Jacobian is evaluated at `x` for a Newton step.
    fn chord(&mut self) -> bool {
        if !(self.reuse && self.has_jac && self.stale) {
            return false;
        }
        self.progress.iterations += 1;
        let sys = &mut *self.sys;
        let jm = self.approx.get_or_insert_with(|| jacobian_of(sys));
        let (mu, resolution, fine, tol) = (self.mu, self.resolution, self.fine, self.tol);
        match chord_step(sys, Some(jm), self.x, self.res, mu, resolution, fine, tol) {
            Some((r, solution)) => {
                self.rate = (r / self.res < CHORD_CONTRACTION).then_some(r / self.res);
                self.res = r;
                self.has_solution = solution;
                self.progress.residual = self.res;
                broyden(jm, self.x, &self.x_old, sys.residual(), &self.r_old);
                self.x_old.copy_from_slice(self.x);
                self.r_old.clone_from_slice(sys.residual());
                true
            }
            None => {
                self.res = sys.evaluate(self.x, mu, resolution, Output::Jacobian);
                self.has_jac = true;
                *self.approx = Some(jacobian_of(sys));
                false
            }
        }
    }

    /// One damped Newton step with the Jacobian at hand (evaluated first if there is none);
    /// `false` when J is singular or the line search fails.
    fn newton(&mut self) -> bool {
        if !self.has_jac {
            self.res = self
                .sys
                .evaluate(self.x, self.mu, self.resolution, Output::Jacobian);
            if self.reuse {
                *self.approx = Some(jacobian_of(self.sys));
            }
        }
        self.progress.iterations += 1;
        let Some(dx) = newton_step(self.sys, self.approx.as_ref()) else {
            return false;
        };
        let output = if self.fine && self.res <= PREDICT_FINAL {
            Output::Solution
        } else if self.reuse {
            Output::Residual
        } else {
            Output::Jacobian
        };
        let (mu, resolution, tol) = (self.mu, self.resolution, self.tol);
        match line_search(self.sys, self.x, &dx, mu, resolution, output, tol) {
            Ok(r) => self.res = r,
            Err(r) => {
                self.progress.residual = r;
                return false;
            }
        }
        // A reusing system keeps the Jacobian it had, now from an earlier iterate.
        self.has_jac = self.reuse || output == Output::Jacobian;
        self.stale = output != Output::Jacobian;
        self.has_solution = output == Output::Solution;
        self.progress.residual = self.res;
        if self.reuse {
            self.update(output);
        }
        true
    }

    /// After a Newton step of a reusing system: the fresh Jacobian, or Broyden's update of the
    /// one at hand; the step's end becomes the last iterate.
    fn update(&mut self, output: Output) {
        if output == Output::Jacobian {
            *self.approx = Some(jacobian_of(self.sys));
        } else if let Some(jm) = self.approx.as_mut() {
            broyden(jm, self.x, &self.x_old, self.sys.residual(), &self.r_old);
        }
        self.x_old.copy_from_slice(self.x);
        self.r_old.clone_from_slice(self.sys.residual());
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
