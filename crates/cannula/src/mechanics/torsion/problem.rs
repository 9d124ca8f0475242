//! The torsional boundary value problem of one configuration, cut into segments of
//! constant coefficients (eq. 7–8).
//!
//! Tubes that are present (extension e_i > 0) are renumbered in *compact* order: by
//! extension, longest first, ties innermost first. The tubes present on a segment are then a
//! prefix `0..np` of that order, and compact tube 0 (the longest) is present on all of [0, L].

use crate::mechanics::SolveError;
use crate::model::limits::MAX_INTEGRATION_STEPS;
use crate::model::Robot;
use crate::model::{Configuration, Rotation};

/// Steps of the coarse grid, used for the first Newton iterations, turn the frame or the
/// tube angles by about this much (rad): enough for Newton on the coarse grid to land in the
/// fine grid's quadratic basin.
const COARSE_STEP_ANGLE: f64 = 0.8;

/// The Runge–Kutta steps of one integration, counted while the grid is built, and what
/// makes the finest segment fine: a tube (its index in the robot) and its key.
#[derive(Debug, Default)]
struct Work {
    steps: f64,
    worst: f64,
    cause: (usize, &'static str),
}

impl Work {
    fn add(&mut self, steps: f64, cause: (usize, &'static str)) {
        self.steps += steps;
        if steps > self.worst {
            self.worst = steps;
            self.cause = cause;
        }
    }

    fn fits(&self) -> bool {
        self.steps <= MAX_INTEGRATION_STEPS as f64
    }

    /// [`SolveError::TooMuchWork`] if the steps are more than [`MAX_INTEGRATION_STEPS`].
    fn check(&self, p: &Problem) -> Result<(), SolveError> {
        if self.fits() {
            return Ok(());
        }
        let (tube, key) = self.cause;
        Err(SolveError::TooMuchWork {
            tube,
            key,
            steps: self.steps,
            limit: MAX_INTEGRATION_STEPS,
            length: p.length,
        })
    }
}

/// One arc-length interval on which the set of present tubes and their precurvatures are
/// constant.
#[derive(Debug, Clone)]
pub(crate) struct Segment {
    /// Lower end (m).
    pub s0: f64,
    /// Upper end (m).
    pub s1: f64,
    /// Number of present tubes: compact tubes `0..np` (those with e_j ≥ s1).
    pub np: usize,
    /// Compact index of the innermost present tube: its material frame is the backbone frame.
    pub frame: usize,
    /// Σ E_jI_j over the present tubes (N·m²), the EI of eq. 7 and 9.
    pub ei: f64,
    /// Runge–Kutta steps on this segment.
    pub steps: usize,
    /// Steps on the coarse grid used for the first Newton iterations.
    pub coarse_steps: usize,
}

/// A configuration's boundary value problem, ready to integrate.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    /// Number of tubes in the robot (N).
    pub n_tubes: usize,
    /// Compact index → tube index.
    pub active: Vec<usize>,
    /// Compact extensions e_j (m), non-increasing.
    pub ext: Vec<f64>,
    /// Compact bending stiffness E_jI_j.
    pub bend: Vec<f64>,
    /// Compact torsional stiffness G_jJ_j.
    pub tors: Vec<f64>,
    /// Compact start of the curved part, e_j − curved_length_j (may be ≤ 0).
    pub transition: Vec<f64>,
    /// Compact precurvature κ_j and torsion τ_j of the curved part.
    pub kappa: Vec<f64>,
    /// See `kappa`.
    pub tau: Vec<f64>,
    /// Segments in increasing s.
    pub segments: Vec<Segment>,
    /// Per segment and compact tube (`seg * n + j`): E_jI_j κ_j(s), or 0 where straight/absent.
    pub seg_k: Vec<f64>,
    /// Per segment and compact tube: τ_j(s).
    pub seg_tau: Vec<f64>,
    /// Per segment and compact tube: E_jI_j κ_j / (G_jJ_j · EI), the coupling of eq. 7.
    pub seg_coef: Vec<f64>,
    /// Robot length L = max e_j (m).
    pub length: f64,
    /// Compact held length d_j = length_j − e_j for `actuator_rotation`, else 0.
    pub held: Vec<f64>,
    /// Compact ∫ τ_j over the held part for `actuator_rotation`, else 0.
    pub held_twist: Vec<f64>,
    /// Compact target angle: ψ_j(0) or α_j.
    pub target: Vec<f64>,
}

impl Problem {
    /// Builds the problem; `robot` and `config` must have been validated together.
    /// Steps are at most `max_step` long and turn the frame or the tube angles by at most
    /// about `max_step_angle` rad. Fails with [`SolveError::TooMuchWork`], before anything is
    /// integrated, when one integration would need more than [`MAX_INTEGRATION_STEPS`].
    pub fn new(
        robot: &Robot,
        config: &Configuration,
        max_step: f64,
        max_step_angle: f64,
    ) -> Result<Self, SolveError> {
        let tubes = robot.tubes();
        let mut active: Vec<usize> = (0..tubes.len())
            .filter(|&i| config.extension[i] > 0.0)
            .collect();
        active.sort_by(|&a, &b| {
            config.extension[b]
                .partial_cmp(&config.extension[a])
                .unwrap_or(std::cmp::Ordering::Equal)
                .then(a.cmp(&b))
        });
        let n = active.len();
        let pick = |f: &dyn Fn(usize) -> f64| active.iter().map(|&i| f(i)).collect::<Vec<f64>>();
        let ext = pick(&|i| config.extension[i]);
        let bend = pick(&|i| tubes[i].bending_stiffness);
        let tors = pick(&|i| tubes[i].torsional_stiffness);
        // The constant form: straight, then [κ, 0, τ] over the distal curved length.
        let form = |i: usize| {
            tubes[i]
                .precurvature
                .constant_form()
                .expect("the torsion model's problem takes tubes of the constant form")
        };
        let kappa = pick(&|i| form(i).curvature);
        let tau = pick(&|i| form(i).torsion);
        let transition = pick(&|i| config.extension[i] - form(i).curved_length);
        let actuator = matches!(config.rotation, Rotation::Actuator(_));
        let target = pick(&|i| config.rotation.values()[i]);
        let held = pick(&|i| {
            if actuator {
                tubes[i].length - config.extension[i]
            } else {
                0.0
            }
        });
        let held_twist = pick(&|i| {
            if actuator {
                tubes[i].precurvature.held_twist(config.extension[i])
            } else {
                0.0
            }
        });
        let length = ext.first().copied().unwrap_or(0.0);

        let mut cuts: Vec<f64> = Vec::with_capacity(2 * n + 2);
        if n > 0 {
            cuts.push(0.0);
            cuts.push(length);
            for j in 0..n {
                cuts.push(ext[j]);
                if transition[j] > 0.0 && transition[j] < ext[j] {
                    cuts.push(transition[j]);
                }
            }
        }
        cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
        cuts.dedup();

        let mut p = Problem {
            n_tubes: tubes.len(),
            active,
            ext,
            bend,
            tors,
            transition,
            kappa,
            tau,
            segments: Vec::with_capacity(cuts.len()),
            seg_k: Vec::new(),
            seg_tau: Vec::new(),
            seg_coef: Vec::new(),
            length,
            held,
            held_twist,
            target,
        };
        let mut work = Work::default();
        for w in cuts.windows(2) {
            match p.segment(w[0], w[1], max_step, max_step_angle, &mut work) {
                Some(seg) => p.segments.push(seg),
                None => break,
            }
        }
        work.check(&p)?;
        Ok(p)
    }

    /// The segment [s0, s1]: its present tubes, coefficients and step counts. Counts the
    /// steps in `work` and returns `None` when they would be too many to store.
    fn segment(
        &mut self,
        s0: f64,
        s1: f64,
        max_step: f64,
        max_step_angle: f64,
        work: &mut Work,
    ) -> Option<Segment> {
        let n = self.ext.len();
        let np = self.ext.iter().take_while(|&&e| e >= s1).count();
        let frame = (0..np).min_by_key(|&j| self.active[j]).unwrap_or(0);
        let ei: f64 = self.bend[..np].iter().sum();
        let mid = 0.5 * (s0 + s1);
        let (mut bend_rate, mut sum_k, mut max_coef, mut max_tau) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut causes = [(0usize, 0.0f64); 3];
        for j in 0..n {
            let curved = j < np && mid > self.transition[j];
            let k = if curved {
                self.bend[j] * self.kappa[j]
            } else {
                0.0
            };
            let t = if curved { self.tau[j] } else { 0.0 };
            let c = if j < np { k / (self.tors[j] * ei) } else { 0.0 };
            self.seg_k.push(k);
            self.seg_tau.push(t);
            self.seg_coef.push(c);
            for (slot, v) in causes.iter_mut().zip([k.abs() / ei, t.abs(), c.abs()]) {
                if v > slot.1 {
                    *slot = (j, v);
                }
            }
            bend_rate += k.abs() / ei;
            sum_k += k.abs();
            max_coef = max_coef.max(c.abs());
            max_tau = max_tau.max(t.abs());
        }
        let coupling = (max_coef * sum_k).sqrt();
        let rate = bend_rate.max(coupling).max(max_tau);
        let mut h = max_step.min(if rate > 0.0 {
            max_step_angle / rate
        } else {
            f64::INFINITY
        });
        if h.is_nan() || h <= 0.0 {
            h = s1 - s0;
        }
        let steps_f = ((s1 - s0) / h).ceil().max(1.0);
        let cause = if h >= max_step {
            (0, "length")
        } else if rate == bend_rate {
            (causes[0].0, "curvature")
        } else if rate == max_tau {
            (causes[1].0, "torsion")
        } else {
            (causes[2].0, "torsional_stiffness")
        };
        work.add(steps_f, (self.active[cause.0], cause.1));
        if !work.fits() {
            return None;
        }
        let steps = steps_f as usize;
        let coarse_steps = if rate > 0.0 {
            (((s1 - s0) * rate / COARSE_STEP_ANGLE).ceil() as usize).clamp(1, steps)
        } else {
            1
        };
        Some(Segment {
            s0,
            s1,
            np,
            frame,
            ei,
            steps,
            coarse_steps,
        })
    }

    /// Number of present tubes.
    pub fn n(&self) -> usize {
        self.ext.len()
    }

    /// Number of Newton unknowns: the tip angles of compact tubes 1.., relative to tube 0's.
    pub fn unknowns(&self) -> usize {
        self.n().saturating_sub(1)
    }

    /// The angle compact tube j has at its tip when no tube is twisted (u_z = u_z*):
    /// the target carried along the precurved torsion.
    pub fn untwisted_tip_angle(&self, j: usize) -> f64 {
        let exposed_curved = self.ext[j] - self.transition[j].max(0.0);
        self.target[j] + self.held_twist[j] + self.tau[j] * exposed_curved.max(0.0)
    }

    /// Total Runge–Kutta steps of one integration over [0, L] (saturating at `usize::MAX`).
    pub fn total_steps(&self) -> usize {
        self.segments
            .iter()
            .fold(0usize, |total, s| total.saturating_add(s.steps))
    }

    /// Whether the coarse grid has fewer steps than the fine one.
    pub fn has_coarse_grid(&self) -> bool {
        self.segments.iter().any(|s| s.coarse_steps < s.steps)
    }
}
