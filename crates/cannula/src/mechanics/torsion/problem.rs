//! The torsional boundary value problem of one configuration, cut into segments on which
//! the coefficients of eq. 7–9 are constant (or, on a sampled profile's piece, linear in s).
//!
//! The torsional unknowns are *bodies*: a tube, or a chain of keyed tubes (docs/tubes.md,
//! "Keyed tubes"), which turns as one, ψ_m = ψ_b + offset_m for each member m. Bodies that
//! are present (some member's extension e > 0) are renumbered in *compact* order: by
//! extension (a body's is its longest member's), longest first, ties innermost first. The
//! bodies present on a segment are then a prefix `0..np` of that order, and compact body 0
//! (the longest) is present on all of [0, L].
//!
//! A body's state is its angle ψ_b and w_b = M_b/G_0J_0, its torsional moment over a
//! reference stiffness (its root member's); ψ_b' = r·w_b + τ_b with r = G_0J_0/Σ G_mJ_m and
//! τ_b = Σ G_mJ_m u*_mz / Σ G_mJ_m over the members present (r = 1 and τ_b = u*_z for a body
//! of one tube, where w_b is the strain u_z − u*_z of eq. 7). The bending of eq. 9 and the
//! torsion source of every member enter through the body's precurvature moment
//! K_b = Σ_m E_mI_m e^{i·offset_m} (u*_mx + i u*_my), a complex number: in the Bishop frame
//! S = Σ_b e^{iψ_b} K_b, u_xy = S/EI and w_b' = Im(e^{iψ_b} K_b S̄)/(G_0J_0 EI), which for one
//! tube of u* = [κ, 0, τ] is eq. 7 exactly.
//!
//! *Classic* segments (every present body one tube with u*_y = 0 and constant u*) keep the
//! real coefficients `seg_k` = E_jI_jκ_j, `seg_tau`, `seg_coef` of the paper's form and are
//! integrated by the same arithmetic as ever; other segments carry [`General`]
//! coefficients.

use nalgebra::Vector3;

use crate::mechanics::SolveError;
use crate::model::limits::MAX_INTEGRATION_STEPS;
use crate::model::{Configuration, Piece, Robot, Rotation, Tube};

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
/// constant (or linear in s, on a profile's piece).
#[derive(Debug, Clone)]
pub(crate) struct Segment {
    /// Lower end (m).
    pub s0: f64,
    /// Upper end (m).
    pub s1: f64,
    /// Number of present bodies: compact bodies `0..np` (those with e_b ≥ s1).
    pub np: usize,
    /// Compact index of the body of the innermost present tube: its material frame is the
    /// backbone frame.
    pub frame: usize,
    /// ψ of the innermost present tube less its body's angle (rad): the backbone frame is
    /// B R_z(ψ_frame + frame_offset).
    pub frame_offset: f64,
    /// Σ E_mI_m over the present tubes (N·m²), the EI of eq. 7 and 9.
    pub ei: f64,
    /// Runge–Kutta steps on this segment.
    pub steps: usize,
    /// Steps on the coarse grid used for the first Newton iterations.
    pub coarse_steps: usize,
    /// The segment's general coefficients (index into [`Problem::general`]), `None` for a
    /// classic segment.
    pub general: Option<usize>,
}

/// The coefficients of a segment that is not classic, per compact body (index `j`), as
/// functions of t = s − s0: K_b(t) = (kx + t·dkx) + i(ky + t·dky) and τ_b(t) = tau + t·dtau.
#[derive(Debug, Clone, Default)]
pub(crate) struct General {
    /// Re K_b at s0 (N·m² · 1/m).
    pub kx: Vec<f64>,
    /// Im K_b at s0.
    pub ky: Vec<f64>,
    /// dRe K_b/ds.
    pub dkx: Vec<f64>,
    /// dIm K_b/ds.
    pub dky: Vec<f64>,
    /// τ_b at s0 (1/m).
    pub tau: Vec<f64>,
    /// dτ_b/ds.
    pub dtau: Vec<f64>,
    /// r = G_0J_0 / Σ G_mJ_m.
    pub ratio: Vec<f64>,
    /// 1 / (G_0J_0 · EI): w_b' = g · Im(e^{iψ_b} K_b S̄).
    pub g: Vec<f64>,
    /// The present tubes, for the elastic energy: (body, E_mI_m, G_mJ_m, u* at s0, du*/ds).
    pub members: Vec<MemberTerm>,
    /// Whether only τ_b varies: every body one tube of u* = [κ, 0, τ_b(t)] with the classic
    /// coefficients `seg_k`, `seg_coef` of its segment (K_b = `kx` constant and real, r = 1),
    /// integrated by the classic arithmetic with the linear τ_b (the friction model's
    /// saturated equilibria). False for the segments [`Problem::new`] builds.
    pub twist_only: bool,
}

/// One present tube on a general segment (see [`General::members`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct MemberTerm {
    /// The tube.
    pub tube: usize,
    /// Compact body.
    pub body: usize,
    /// E_mI_m (N·m²).
    pub ei: f64,
    /// G_mJ_m (N·m²).
    pub gj: f64,
    /// u* at s0 (1/m, material frame).
    pub u: Vector3<f64>,
    /// du*/ds on the segment.
    pub du: Vector3<f64>,
}

/// A torsional unknown: the tubes that turn as one (one tube, or a keyed chain), with each
/// member's angle less the body's (its key offset relative to the root, the outermost).
#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// (tube index, offset) of each member, innermost first; the last is the root.
    pub members: Vec<(usize, f64)>,
}

/// A configuration's boundary value problem, ready to integrate.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    /// Number of tubes in the robot (N).
    pub n_tubes: usize,
    /// Compact index → the body's root tube (the tube itself for an unkeyed one).
    pub active: Vec<usize>,
    /// Compact index → the body's members.
    pub bodies: Vec<Body>,
    /// Tube index → (compact body, offset), `None` for a retracted tube.
    pub tube_body: Vec<Option<(usize, f64)>>,
    /// Tube index → extension e_i (m).
    pub tube_ext: Vec<f64>,
    /// Compact body extensions e_b (m), non-increasing.
    pub ext: Vec<f64>,
    /// Compact bending stiffness E_jI_j of a body's root (classic bodies: the tube's).
    pub bend: Vec<f64>,
    /// Compact reference torsional stiffness G_0J_0 (the root's): the state is w = M/G_0J_0.
    pub tors: Vec<f64>,
    /// Compact start of the curved part, e_j − curved_length_j (may be ≤ 0), for bodies of
    /// one tube of the constant form's shape (see [`Problem::is_classic`]); 0 otherwise.
    pub transition: Vec<f64>,
    /// Compact precurvature κ_j and torsion τ_j of the curved part, as `transition`.
    pub kappa: Vec<f64>,
    /// See `kappa`.
    pub tau: Vec<f64>,
    /// Segments in increasing s.
    pub segments: Vec<Segment>,
    /// Per segment and compact body (`seg * n + j`): E_jI_j κ_j(s), or 0 where straight,
    /// absent or on a general segment.
    pub seg_k: Vec<f64>,
    /// Per segment and compact body: τ_j(s) on classic segments.
    pub seg_tau: Vec<f64>,
    /// Per segment and compact body: E_jI_j κ_j / (G_jJ_j · EI), the coupling of eq. 7.
    pub seg_coef: Vec<f64>,
    /// The coefficients of the general segments.
    pub general: Vec<General>,
    /// Robot length L = max e_j (m).
    pub length: f64,
    /// Compact held length d_j = length_j − e_j for `actuator_rotation`, else 0.
    pub held: Vec<f64>,
    /// Compact ∫ u*_z over the held part for `actuator_rotation`, else 0.
    pub held_twist: Vec<f64>,
    /// Compact target angle: ψ_b(0) or α_j.
    pub target: Vec<f64>,
    /// Compact tip angle of each body when nothing is twisted (w = 0 everywhere).
    untwisted: Vec<f64>,
    /// Whether every body is one tube of the constant form's shape (`transition`, `kappa`
    /// and `tau` describe it).
    constant_form: bool,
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
        let bodies = present_bodies(robot, config);
        let n = bodies.len();
        let root = |b: &Body| b.members.last().map_or(0, |m| m.0);
        let active: Vec<usize> = bodies.iter().map(root).collect();
        let pick = |f: &dyn Fn(usize) -> f64| active.iter().map(|&i| f(i)).collect::<Vec<f64>>();
        let ext: Vec<f64> = bodies.iter().map(|b| body_extension(b, config)).collect();
        let bend = pick(&|i| tubes[i].bending_stiffness);
        let tors = pick(&|i| tubes[i].torsional_stiffness);
        let (kappa, tau, transition, constant_form) = constant_forms(tubes, &bodies, &active, &ext);
        let target = pick(&|i| config.rotation.values()[i]);
        let (held, held_twist) = held_parts(tubes, config, &active);
        let length = ext.first().copied().unwrap_or(0.0);
        let mut tube_body = vec![None; tubes.len()];
        for (j, b) in bodies.iter().enumerate() {
            for &(i, offset) in &b.members {
                tube_body[i] = Some((j, offset));
            }
        }
        let cuts = cuts(robot, config, &bodies, length);
        let mut p = Problem {
            n_tubes: tubes.len(),
            active,
            bodies,
            tube_body,
            tube_ext: config.extension.clone(),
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
            general: Vec::new(),
            length,
            held,
            held_twist,
            target,
            untwisted: Vec::new(),
            constant_form,
        };
        let mut work = Work::default();
        for w in cuts.windows(2) {
            match p.segment(tubes, w[0], w[1], max_step, max_step_angle, &mut work) {
                Some(seg) => p.segments.push(seg),
                None => break,
            }
        }
        work.check(&p)?;
        p.untwisted = (0..n).map(|j| p.untwisted_angle(j, tubes)).collect();
        Ok(p)
    }

    /// The segment [s0, s1]: its present bodies, coefficients and step counts. Counts the
    /// steps in `work` and returns `None` when they would be too many to store.
    fn segment(
        &mut self,
        tubes: &[Tube],
        s0: f64,
        s1: f64,
        max_step: f64,
        max_step_angle: f64,
        work: &mut Work,
    ) -> Option<Segment> {
        let np = self.ext.iter().take_while(|&&e| e >= s1).count();
        let mid = 0.5 * (s0 + s1);
        let members = self.members_on(tubes, s0, s1, mid, np);
        let (frame, frame_offset) = members
            .iter()
            .min_by_key(|m| m.tube)
            .map_or((0, 0.0), |m| (m.body, m.offset));
        let ei: f64 = members
            .iter()
            .map(|m| tubes[m.tube].bending_stiffness)
            .sum();
        let classic = members.iter().all(|m| m.classic);
        let rates = if classic {
            self.classic_coefficients(&members, np, ei)
        } else {
            self.general_coefficients(tubes, &members, np, ei, s0, s1)
        };
        let general = (!classic).then(|| self.general.len() - 1);
        let (steps, coarse_steps) = self.steps(rates, s0, s1, max_step, max_step_angle, work)?;
        Some(Segment {
            s0,
            s1,
            np,
            frame,
            frame_offset,
            ei,
            steps,
            coarse_steps,
            general,
        })
    }

    /// The tubes present on [s0, s1] (those with e ≥ s1), each with its precurvature piece.
    fn members_on(&self, tubes: &[Tube], s0: f64, s1: f64, mid: f64, np: usize) -> Vec<OnSegment> {
        let mut out = Vec::new();
        for (j, b) in self.bodies.iter().enumerate().take(np) {
            for &(i, offset) in &b.members {
                let e = self.tube_ext[i];
                if e < s1 {
                    continue;
                }
                let t = &tubes[i];
                let d = e - mid;
                let piece = t
                    .precurvature
                    .pieces(t.length)
                    .into_iter()
                    .find(|p| d >= p.near && d <= p.far);
                let piece = piece.unwrap_or(Piece {
                    near: 0.0,
                    far: t.length,
                    u_near: Vector3::zeros(),
                    u_far: Vector3::zeros(),
                });
                let classic = b.members.len() == 1 && piece.is_constant() && piece.u_near.y == 0.0;
                out.push(OnSegment {
                    tube: i,
                    body: j,
                    offset,
                    u0: piece.at(e - s0),
                    du: -piece.slope(),
                    u_mid: piece.at(d),
                    classic,
                });
            }
        }
        out
    }

    /// The classic coefficients of a segment (every present body one tube of planar constant
    /// u*): `seg_k`, `seg_tau`, `seg_coef`, by the arithmetic of eq. 7 as written. Returns the
    /// segment's rates for its step size.
    fn classic_coefficients(&mut self, members: &[OnSegment], np: usize, ei: f64) -> Rates {
        let n = self.ext.len();
        let mut r = Rates::default();
        for j in 0..n {
            let m = members.iter().find(|m| m.body == j).filter(|_| j < np);
            let (k, t) = match m {
                Some(m) if m.u_mid.x != 0.0 || m.u_mid.z != 0.0 => {
                    (self.bend[j] * m.u_mid.x, m.u_mid.z)
                }
                _ => (0.0, 0.0),
            };
            let c = if j < np { k / (self.tors[j] * ei) } else { 0.0 };
            self.seg_k.push(k);
            self.seg_tau.push(t);
            self.seg_coef.push(c);
            r.add(self.active[j], k.abs() / ei, t.abs(), c.abs(), k.abs());
        }
        r
    }

    /// The general coefficients of a segment ([`General`]); `seg_k`, `seg_tau` and
    /// `seg_coef` get zeros. Returns the segment's rates for its step size.
    fn general_coefficients(
        &mut self,
        tubes: &[Tube],
        members: &[OnSegment],
        np: usize,
        ei: f64,
        s0: f64,
        s1: f64,
    ) -> Rates {
        let n = self.ext.len();
        let mut g = General::default();
        let mut r = Rates::default();
        let (mut gj_sum, mut tz, mut dtz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut kx, mut ky, mut dkx, mut dky) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for m in members {
            let t = &tubes[m.tube];
            let (b, sb) = (t.bending_stiffness, t.torsional_stiffness);
            let (so, co) = m.offset.sin_cos();
            let rot = |x: f64, y: f64| (b * (co * x - so * y), b * (so * x + co * y));
            let (a, c) = rot(m.u0.x, m.u0.y);
            let (da, dc) = rot(m.du.x, m.du.y);
            kx[m.body] += a;
            ky[m.body] += c;
            dkx[m.body] += da;
            dky[m.body] += dc;
            gj_sum[m.body] += sb;
            tz[m.body] += sb * m.u0.z;
            dtz[m.body] += sb * m.du.z;
            g.members.push(MemberTerm {
                tube: m.tube,
                body: m.body,
                ei: b,
                gj: sb,
                u: m.u0,
                du: m.du,
            });
        }
        let h = s1 - s0;
        for j in 0..n {
            let present = j < np && gj_sum[j] > 0.0;
            let (ratio, tau, dtau) = match present {
                true => (
                    self.tors[j] / gj_sum[j],
                    tz[j] / gj_sum[j],
                    dtz[j] / gj_sum[j],
                ),
                false => (0.0, 0.0, 0.0),
            };
            let gg = if present {
                1.0 / (self.tors[j] * ei)
            } else {
                0.0
            };
            let k_max = kx[j]
                .hypot(ky[j])
                .max((kx[j] + h * dkx[j]).hypot(ky[j] + h * dky[j]));
            let t_max = tau.abs().max((tau + h * dtau).abs());
            r.add(self.active[j], k_max / ei, t_max, k_max * gg, k_max);
            g.kx.push(kx[j]);
            g.ky.push(ky[j]);
            g.dkx.push(dkx[j]);
            g.dky.push(dky[j]);
            g.tau.push(tau);
            g.dtau.push(dtau);
            g.ratio.push(ratio);
            g.g.push(gg);
            self.seg_k.push(0.0);
            self.seg_tau.push(0.0);
            self.seg_coef.push(0.0);
        }
        self.general.push(g);
        r
    }

    /// The Runge–Kutta steps of a segment with these `rates` (fine and coarse), counted in
    /// `work`; `None` when they would be too many.
    fn steps(
        &self,
        r: Rates,
        s0: f64,
        s1: f64,
        max_step: f64,
        max_step_angle: f64,
        work: &mut Work,
    ) -> Option<(usize, usize)> {
        let coupling = (r.max_coef * r.sum_k).sqrt();
        let rate = r.bend_rate.max(coupling).max(r.max_tau);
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
            (self.active.first().copied().unwrap_or(0), "length")
        } else if rate == r.bend_rate {
            (r.causes[0].0, "curvature")
        } else if rate == r.max_tau {
            (r.causes[1].0, "torsion")
        } else {
            (r.causes[2].0, "torsional_stiffness")
        };
        work.add(steps_f, cause);
        if !work.fits() {
            return None;
        }
        let steps = steps_f as usize;
        let coarse_steps = if rate > 0.0 {
            (((s1 - s0) * rate / COARSE_STEP_ANGLE).ceil() as usize).clamp(1, steps)
        } else {
            1
        };
        Some((steps, coarse_steps))
    }

    /// Number of present bodies.
    pub fn n(&self) -> usize {
        self.ext.len()
    }

    /// Number of Newton unknowns: the tip angles of compact bodies 1.., relative to body 0's.
    pub fn unknowns(&self) -> usize {
        self.n().saturating_sub(1)
    }

    /// Whether every segment is classic and every body one tube of the constant form: the
    /// problems the loaded model and the actuation Jacobian take.
    pub fn is_classic(&self) -> bool {
        self.general.is_empty() && self.constant_form
    }

    /// The angle compact body j has at its tip when no tube is twisted (w = 0): the target
    /// carried along the precurved torsion.
    pub fn untwisted_tip_angle(&self, j: usize) -> f64 {
        self.untwisted[j]
    }

    /// [`Problem::untwisted_tip_angle`], computed: for a body of one tube of the constant form
    /// τ·(exposed curved length), else ∫ τ_b ds over the segments where it is present.
    fn untwisted_angle(&self, j: usize, tubes: &[Tube]) -> f64 {
        let single = self.bodies[j].members.len() == 1;
        let start = self.target[j] + self.held_twist[j];
        let t = &tubes[self.active[j]];
        if let Some(c) = t.precurvature.uniform_distal(t.length).filter(|_| single) {
            let transition = self.ext[j] - c.curved_length;
            let exposed_curved = self.ext[j] - transition.max(0.0);
            return start + c.torsion * exposed_curved.max(0.0);
        }
        let n = self.n();
        let mut twist = 0.0;
        for (si, seg) in self.segments.iter().enumerate().filter(|(_, s)| j < s.np) {
            let h = seg.s1 - seg.s0;
            twist += match seg.general {
                Some(gi) => {
                    let g = &self.general[gi];
                    (g.tau[j] + 0.5 * h * g.dtau[j]) * h
                }
                None => self.seg_tau[si * n + j] * h,
            };
        }
        start + twist
    }

    /// The tube whose end is body `j`'s tip (its longest member, the innermost of equals),
    /// with its offset: the body's tip angle is that tube's tip angle less the offset.
    pub fn tip_tube(&self, j: usize) -> (usize, f64) {
        let b = &self.bodies[j];
        let e = |i: usize| self.tube_ext[i];
        b.members.iter().copied().fold(
            b.members[0],
            |best, m| if e(m.0) > e(best.0) { m } else { best },
        )
    }

    /// Body `j`'s tip angle from every tube's tip angle (`None` where a tube is absent).
    pub fn body_tip_angle(&self, j: usize, tips: &[Option<f64>]) -> Option<f64> {
        let (tube, offset) = self.tip_tube(j);
        Some(tips.get(tube).copied().flatten()? - offset)
    }

    /// u_z of compact body `j` (its angle's rate ψ_b') at arc length `s` on segment `si`, with
    /// state `w`: w + τ on a classic segment, r·w + τ_b(s) on a general one.
    pub fn body_twist(&self, si: usize, j: usize, w: f64, s: f64) -> f64 {
        let seg = &self.segments[si];
        match seg.general {
            None => w + self.seg_tau[si * self.n() + j],
            Some(gi) => {
                let g = &self.general[gi];
                g.ratio[j] * w + (g.tau[j] + (s - seg.s0) * g.dtau[j])
            }
        }
    }

    /// u*_z of tube `tube` at arc length `s` on segment `si` (where it is present).
    pub fn tube_torsion(&self, si: usize, tube: usize, s: f64) -> f64 {
        let seg = &self.segments[si];
        match seg.general {
            None => self.tube_body[tube].map_or(0.0, |(j, _)| self.seg_tau[si * self.n() + j]),
            Some(gi) => self.general[gi]
                .members
                .iter()
                .find(|m| m.tube == tube)
                .map_or(0.0, |m| m.u.z + (s - seg.s0) * m.du.z),
        }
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

/// Per compact body, for bodies of one tube of the constant form's shape: κ, τ and the
/// start of the curved part e − curved_length (0, 0, 0 for other bodies); and whether every
/// body is such a tube.
fn constant_forms(
    tubes: &[Tube],
    bodies: &[Body],
    active: &[usize],
    ext: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, bool) {
    let form = |j: usize| {
        let t = &tubes[active[j]];
        t.precurvature
            .uniform_distal(t.length)
            .filter(|_| bodies[j].members.len() == 1)
    };
    let n = bodies.len();
    let kappa = (0..n)
        .map(|j| form(j).map_or(0.0, |c| c.curvature))
        .collect();
    let tau = (0..n).map(|j| form(j).map_or(0.0, |c| c.torsion)).collect();
    let transition = (0..n)
        .map(|j| form(j).map_or(0.0, |c| ext[j] - c.curved_length))
        .collect();
    (kappa, tau, transition, (0..n).all(|j| form(j).is_some()))
}

/// Per compact body (its root tube), under `actuator_rotation`: the held length d = length − e
/// behind s = 0 and the twist ∫ u*_z over it; zeros for `rotation`.
fn held_parts(tubes: &[Tube], config: &Configuration, active: &[usize]) -> (Vec<f64>, Vec<f64>) {
    let actuator = matches!(config.rotation, Rotation::Actuator(_));
    let each = |f: &dyn Fn(&Tube, f64) -> f64| -> Vec<f64> {
        active
            .iter()
            .map(|&i| match actuator {
                true => f(&tubes[i], config.extension[i]),
                false => 0.0,
            })
            .collect()
    };
    (
        each(&|t, e| t.length - e),
        each(&|t, e| t.precurvature.held_twist(t.length, e)),
    )
}

/// A present tube on a segment, with its precurvature there.
#[derive(Debug, Clone, Copy)]
struct OnSegment {
    tube: usize,
    body: usize,
    offset: f64,
    /// u* at s0.
    u0: Vector3<f64>,
    /// du*/ds.
    du: Vector3<f64>,
    /// u* at the segment's middle.
    u_mid: Vector3<f64>,
    /// Alone in its body, with constant planar u*.
    classic: bool,
}

/// What sets a segment's step size: the bending rate Σ|K|/EI, the largest torsion, the
/// largest coupling and Σ|K|, with the tubes that cause the first three.
#[derive(Debug, Clone, Copy, Default)]
struct Rates {
    bend_rate: f64,
    max_tau: f64,
    max_coef: f64,
    sum_k: f64,
    causes: [(usize, f64); 3],
}

impl Rates {
    fn add(&mut self, tube: usize, bend: f64, tau: f64, coef: f64, k: f64) {
        for (slot, v) in self.causes.iter_mut().zip([bend, tau, coef]) {
            if v > slot.1 {
                *slot = (tube, v);
            }
        }
        self.bend_rate += bend;
        self.sum_k += k;
        self.max_coef = self.max_coef.max(coef);
        self.max_tau = self.max_tau.max(tau);
    }
}

/// The bodies of tubes present (e > 0) in compact order: keyed chains split at retracted
/// tubes (a key acts only where both tubes are present), by extension, longest first, ties
/// innermost first. Offsets are relative to each body's root, its outermost member.
fn present_bodies(robot: &Robot, config: &Configuration) -> Vec<Body> {
    let mut bodies: Vec<Body> = Vec::new();
    for chain in robot.chains() {
        let mut run: Vec<usize> = Vec::new();
        for &i in chain.iter().chain(std::iter::once(&usize::MAX)) {
            if i != usize::MAX && config.extension[i] > 0.0 {
                run.push(i);
                continue;
            }
            if let Some(&root) = run.last() {
                let base = robot.key_offset(root);
                let members = run
                    .iter()
                    .map(|&m| (m, robot.key_offset(m) - base))
                    .collect();
                bodies.push(Body { members });
            }
            run.clear();
        }
    }
    let e = |b: &Body| body_extension(b, config);
    let first = |b: &Body| b.members[0].0;
    bodies.sort_by(|a, b| {
        e(b).partial_cmp(&e(a))
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(first(a).cmp(&first(b)))
    });
    bodies
}

/// A body's extension: its longest member's.
fn body_extension(b: &Body, config: &Configuration) -> f64 {
    b.members
        .iter()
        .map(|&(i, _)| config.extension[i])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The break points of the backbone, sorted: 0, L, every present tube's end and every break
/// of its precurvature that lies in (0, e).
fn cuts(robot: &Robot, config: &Configuration, bodies: &[Body], length: f64) -> Vec<f64> {
    let mut cuts: Vec<f64> = Vec::new();
    if !bodies.is_empty() {
        cuts.push(0.0);
        cuts.push(length);
        for b in bodies {
            for &(i, _) in &b.members {
                let t = &robot.tubes()[i];
                let e = config.extension[i];
                cuts.push(e);
                for piece in t.precurvature.pieces(t.length).iter().skip(1) {
                    let s = e - piece.near;
                    if s > 0.0 && s < e {
                        cuts.push(s);
                    }
                }
            }
        }
    }
    cuts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    cuts.dedup();
    cuts
}
