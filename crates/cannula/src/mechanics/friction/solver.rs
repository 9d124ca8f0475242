//! The frictional solver: cold solves from the `initial` state and quasi-static steps from a
//! previous equilibrium (docs/friction.md, sections 1 and 4).

use std::sync::Arc;

use super::active_set::Slip;
use super::contacts::{self, Contact, DEFAULT_RADIUS};
use super::gll::Gll;
use super::grid::{BaseCondition, Grid};
use super::kinematics::Kinematics;
use super::solution::{FrictionSolution, GridShape, History};
use super::step::{slip_of, Law, StepReport, StepWork, MIN_ZETA};
use crate::mechanics::torsion::problem::Problem;
use crate::mechanics::torsion::{Solution, Solver};
use crate::mechanics::SolverOptions;
use crate::mechanics::{SolveError, Stats};
use crate::model::{Configuration, Friction, FrictionInitial, Robot};

/// The model's description in messages.
const MODEL: &str = "the friction model (`[friction]`)";

/// What of `robot` the grid has no equations for (keys, precurvature that varies along a
/// piece or leaves the tube's plane).
fn unsupported_part(robot: &Robot) -> String {
    let tubes = robot.tubes();
    if let Some(i) = tubes.iter().position(|t| t.key.is_some()) {
        return format!("keyed tubes (tubes[{}] is keyed)", i + 1);
    }
    let planar_constant = |t: &crate::model::Tube| {
        let pieces = t.precurvature.pieces(t.length);
        pieces.iter().all(|p| p.is_constant() && p.u_near.y == 0.0)
    };
    match tubes.iter().position(|t| !planar_constant(t)) {
        Some(i) => format!(
            "tubes[{}] with its precurvature given as `{}`, varying along a piece or out of \
             the tube's plane",
            i + 1,
            tubes[i].precurvature.key()
        ),
        None => "a precurvature the grid cannot read".into(),
    }
}

/// Refuses a problem the friction model has no equations for: one with a general segment
/// (keyed tubes, precurvature that varies along a piece or leaves the tube's plane), naming
/// what of `robot` it is. Tubes of the constant form and planar `segments` are taken.
pub(super) fn supported(robot: &Robot, p: &Problem) -> Result<(), SolveError> {
    let one_tube_bodies = p.bodies.iter().all(|b| b.members.len() == 1);
    if p.general.is_empty() && one_tube_bodies {
        return Ok(());
    }
    Err(SolveError::Unsupported {
        model: MODEL,
        problem: format!(
            "takes unkeyed tubes whose precurvature is constant on each piece and in the \
             tube's plane (the constant form, or `segments` whose `precurvature` has no y \
             component) so far; this robot has {}",
            unsupported_part(robot)
        ),
    })
}

/// Options of the frictional solver. Every field has a documented default.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionOptions {
    /// A step's Newton iteration stops when its largest change of angle is at most this (rad).
    /// Default 1e-11.
    pub tolerance: f64,
    /// Proximal Newton iterations allowed per step (and per round of the point bounds).
    /// Default 60.
    pub max_iterations: usize,
    /// Rounds of the fixed point on the point bounds μ_c·C(ψ) allowed. Default 50.
    pub max_bound_rounds: usize,
    /// Longest element (m). Default 0.001 m.
    pub max_element_length: f64,
    /// Elements are also short enough that the frame turns and the tube angles oscillate by
    /// at most about this much over one (rad), the torsion model's rule for its steps.
    /// Default 0.3 rad.
    pub max_element_angle: f64,
    /// Polynomial degree of the elements (GLL nodes per element: degree + 1), 1 to 8.
    /// Default 1: linear elements, whose stiffness matrix is an M-matrix, so a stuck region
    /// stays exactly stuck (docs/friction.md, section 3).
    pub degree: usize,
    /// Options of the torsion model's solver: the frictionless model (without friction, and
    /// for the `"frictionless"` initial state).
    pub frictionless: SolverOptions,
    /// Solve on the grid even without friction (τ = μ_c = 0), instead of handing the solve to
    /// the torsion model: for checking the discretisation against it. Default false.
    pub grid_without_friction: bool,
}

impl Default for FrictionOptions {
    fn default() -> Self {
        FrictionOptions {
            tolerance: 1e-11,
            max_iterations: 60,
            max_bound_rounds: 50,
            max_element_length: 0.001,
            max_element_angle: 0.3,
            degree: 1,
            frictionless: SolverOptions::default(),
            grid_without_friction: false,
        }
    }
}

impl FrictionOptions {
    /// Rejects options that cannot work.
    pub fn validate(&self) -> Result<(), SolveError> {
        let bad = |option, problem: String| Err(SolveError::Options { option, problem });
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return bad(
                "tolerance",
                format!("must be a positive number, got {}", self.tolerance),
            );
        }
        if self.max_iterations == 0 || self.max_bound_rounds == 0 {
            return bad("max_iterations", "must be at least 1".into());
        }
        for (option, v) in [
            ("max_element_length", self.max_element_length),
            ("max_element_angle", self.max_element_angle),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return bad(option, format!("must be a positive number, got {v}"));
            }
        }
        if !(1..=8).contains(&self.degree) {
            return bad("degree", format!("must be 1 to 8, got {}", self.degree));
        }
        self.frictionless.validate()
    }
}

/// The frictional model's solver; keeps its scratch space between solves.
#[derive(Debug, Clone)]
pub struct FrictionSolver {
    friction: Friction,
    options: FrictionOptions,
    pub(super) torsion: Solver,
    gll: Arc<Gll>,
    pub(super) work: StepWork,
}

/// A step's start: the previous state, and each tube's change of extension since.
pub(super) struct Start<'a> {
    history: &'a dyn History,
    /// Per robot tube, e_i(now) − e_i(then).
    delta_e: Vec<f64>,
    /// The previous grid state, for the contact sets.
    warm: Option<&'a GridShape>,
}

/// The untwisted angles of a grid's tubes, ψ_j(s) = ψ_j(0) + ∫₀ˢ u*_jz: the `"assembled"`
/// state (and the angle of a tube that was not there before).
struct Untwisted<'a>(&'a Grid);

impl History for Untwisted<'_> {
    fn angle(&self, tube: usize, s: f64) -> Option<f64> {
        let g = self.0;
        let p = &g.problem;
        let j = p.active.iter().position(|&i| i == tube)?;
        let start = match g.base[j] {
            BaseCondition::Fixed(v) => v,
            BaseCondition::Spring { rest, .. } => rest,
        };
        let mut angle = start;
        for (si, seg) in p.segments.iter().enumerate() {
            if seg.s0 >= s || j >= seg.np {
                break;
            }
            angle += g.uz(si, j) * (s.min(seg.s1) - seg.s0);
        }
        if s < 0.0 {
            angle += s * p.segments.first().map_or(0.0, |_| g.uz(0, j));
        }
        Some(angle)
    }
}

impl FrictionSolver {
    /// A solver for `friction` (validated) with these options (checked).
    pub fn new(friction: Friction, options: FrictionOptions) -> Result<Self, SolveError> {
        friction.validate()?;
        options.validate()?;
        Ok(FrictionSolver {
            friction,
            torsion: Solver::new(options.frictionless.clone())?,
            gll: Arc::new(Gll::new(options.degree)),
            options,
            work: StepWork::default(),
        })
    }

    /// The friction it solves with.
    pub fn friction(&self) -> &Friction {
        &self.friction
    }

    /// The options.
    pub fn options(&self) -> &FrictionOptions {
        &self.options
    }

    pub(super) fn frictionless(&self) -> bool {
        self.friction.is_zero() && !self.options.grid_without_friction
    }

    /// The state from `friction.initial` at `config`: the frictionless equilibrium with every
    /// pair stuck and no friction torque, or the equilibrium one step reaches from the
    /// untwisted assembly. Without friction, the torsion model's solution.
    pub fn solve(
        &mut self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<FrictionSolution, SolveError> {
        config.validate(robot, "")?;
        if self.frictionless() {
            return Ok(FrictionSolution::Frictionless(
                self.torsion.solve(robot, config)?,
            ));
        }
        let zero = vec![0.0; robot.len()];
        match self.friction.initial {
            FrictionInitial::Frictionless => {
                let start = self.torsion.solve(robot, config)?;
                Ok(FrictionSolution::Grid(self.advance(
                    robot,
                    config,
                    Begin::Frictionless(&start),
                )?))
            }
            FrictionInitial::Assembled => {
                let p = self.problem(robot, config)?;
                let grid = Grid::new(
                    p,
                    Arc::clone(&self.gll),
                    Grid::is_actuator(&config.rotation),
                    robot,
                );
                let untwisted = Untwisted(&grid);
                let start = Start {
                    history: &untwisted,
                    delta_e: zero,
                    warm: None,
                };
                Ok(FrictionSolution::Grid(self.advance(
                    robot,
                    config,
                    Begin::Step(start),
                )?))
            }
        }
    }

    /// The equilibrium reached quasi-statically at `config` from `previous`, the equilibrium at
    /// `previous_config`: the minimiser of elastic energy plus the step's friction work, the
    /// history read at the material points (docs/friction.md). Without friction, the torsion
    /// model's warm-started solve.
    pub fn solve_step(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &FrictionSolution,
        previous_config: &Configuration,
    ) -> Result<FrictionSolution, SolveError> {
        config.validate(robot, "")?;
        previous_config.validate(robot, "previous ")?;
        if self.frictionless() {
            return Ok(FrictionSolution::Frictionless(match previous {
                FrictionSolution::Frictionless(prev) => {
                    self.torsion.solve_warm(robot, config, prev)?
                }
                FrictionSolution::Grid(_) | FrictionSolution::Saturated(_) => {
                    self.torsion.solve(robot, config)?
                }
            }));
        }
        let delta_e = config
            .extension
            .iter()
            .zip(&previous_config.extension)
            .map(|(a, b)| a.max(0.0) - b.max(0.0))
            .collect();
        let start = Start {
            history: previous,
            delta_e,
            warm: previous.grid(),
        };
        Ok(FrictionSolution::Grid(self.advance(
            robot,
            config,
            Begin::Step(start),
        )?))
    }

    fn problem(&self, robot: &Robot, config: &Configuration) -> Result<Arc<Problem>, SolveError> {
        let o = &self.options;
        let p = Problem::new(robot, config, o.max_element_length, o.max_element_angle)?;
        supported(robot, &p)?;
        Ok(Arc::new(p))
    }

    /// The grid of `config` and its contacts: what a solve on it works on besides the start.
    pub(super) fn layout(
        &self,
        robot: &Robot,
        config: &Configuration,
    ) -> Result<Layout, SolveError> {
        let p = self.problem(robot, config)?;
        let grid = Arc::new(Grid::new(
            Arc::clone(&p),
            Arc::clone(&self.gll),
            Grid::is_actuator(&config.rotation),
            robot,
        ));
        let radius: Vec<f64> = p
            .active
            .iter()
            .map(|&i| {
                robot.tubes()[i]
                    .inner_diameter
                    .map_or(DEFAULT_RADIUS, |d| 0.5 * d)
            })
            .collect();
        let contacts = Arc::new(contacts::build(&grid, &radius));
        Ok(Layout { grid, contacts })
    }

    /// The grid, contacts and start of one solve on `layout`.
    fn case(&self, layout: &Layout, begin: &Begin) -> Case {
        let (grid, contacts) = (Arc::clone(&layout.grid), Arc::clone(&layout.contacts));
        let p = &grid.problem;
        let nc = contacts.len();
        let untwisted = Untwisted(&grid);
        let mut law = Law {
            bound: vec![0.0; nc],
            zeta: vec![0.0; nc],
            phi_bar: vec![0.0; nc],
            saturate: None,
        };
        let mut state = vec![Slip::Stick; nc];
        let psi = match begin {
            Begin::Frictionless(sol) => hold(&grid, solution_angles(&grid, sol)),
            Begin::Saturated(sigma, guess) => {
                law.saturate = Some(*sigma);
                state.iter_mut().for_each(|s| *s = Slip::of(*sigma));
                match guess {
                    Guess::Nodal(v) if v.len() == grid.n_dof => hold(&grid, v.clone()),
                    Guess::Nodal(_) => {
                        hold(&grid, history_angles(&grid, &untwisted, &[], &untwisted))
                    }
                }
            }
            Begin::Step(st) => {
                let then = history_angles(&grid, st.history, &st.delta_e, &untwisted);
                for (c, ct) in contacts.iter().enumerate() {
                    let (a, b) = (p.active[ct.a], p.active[ct.b]);
                    law.zeta[c] = (st.delta_e[b] - st.delta_e[a]).abs() / ct.radius;
                    law.phi_bar[c] = then[ct.db] - then[ct.da];
                }
                if let Some(prev) = st.warm {
                    state = warm_sets(&grid, &contacts, prev);
                }
                hold(&grid, then)
            }
        };
        let distributed = distributed_of(&self.friction, &contacts);
        Case {
            force: vec![0.0; nc],
            grid,
            contacts,
            law,
            distributed,
            psi,
            state,
        }
    }

    /// One solve on the grid of `config`: a step from a history, the frictionless state
    /// (from the torsion solution, with no friction, then every pair stuck), or a side of the
    /// band (friction saturated one way).
    pub(super) fn advance(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        begin: Begin,
    ) -> Result<GridShape, SolveError> {
        let layout = self.layout(robot, config)?;
        self.advance_on(robot, config, &layout, begin)
    }

    /// [`FrictionSolver::advance`] on the grid and contacts of `config` already built.
    pub(super) fn advance_on(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        layout: &Layout,
        begin: Begin,
    ) -> Result<GridShape, SolveError> {
        let mut case = self.case(layout, &begin);
        let frictionless = matches!(begin, Begin::Frictionless(_));
        let none = vec![0.0; case.contacts.len()];
        let first = if frictionless {
            none
        } else {
            case.distributed.clone()
        };
        let Case {
            grid,
            contacts,
            law,
            psi,
            state,
            force,
            distributed,
        } = &mut case;
        let (report, rounds) =
            self.relax(grid, contacts, &first, law, psi, state, force, frictionless);
        if !report.converged {
            return Err(SolveError::NotConverged {
                iterations: report.iterations,
                residual: report.residual,
                lambda: robot.bifurcation_parameter(grid.problem.length),
            });
        }
        if frictionless {
            // The frictionless state: every pair stuck where it is, no torque, nothing dissipated.
            law.phi_bar = contacts.iter().map(|c| psi[c.db] - psi[c.da]).collect();
            law.bound = bounds(
                self.friction.moment_jump_coefficient,
                grid,
                contacts,
                distributed,
                psi,
            );
        }
        let warm = matches!(begin, Begin::Step(_));
        Ok(self.finish(robot, config, case, report, rounds, warm))
    }

    /// Minimises the step, repeating it while the point bounds μ_c·C(ψ) change.
    #[allow(clippy::too_many_arguments)]
    fn relax(
        &mut self,
        grid: &Grid,
        contacts: &[Contact],
        distributed: &[f64],
        law: &mut Law,
        psi: &mut [f64],
        state: &mut [Slip],
        force: &mut [f64],
        no_friction: bool,
    ) -> (StepReport, usize) {
        let mu = if no_friction {
            0.0
        } else {
            self.friction.moment_jump_coefficient
        };
        let bounds = |psi: &[f64]| bounds(mu, grid, contacts, distributed, psi);
        let (tolerance, max_iterations, max_rounds) = (
            self.options.tolerance,
            self.options.max_iterations,
            self.options.max_bound_rounds,
        );
        let mut total = StepReport::default();
        law.bound = bounds(psi);
        for round in 1..=max_rounds {
            let r = self.work.minimise(
                grid,
                contacts,
                law,
                psi,
                state,
                force,
                tolerance,
                max_iterations,
            );
            total.iterations += r.iterations;
            total.active_iterations += r.active_iterations;
            total.residual = r.residual;
            total.converged = r.converged;
            if !r.converged || mu == 0.0 {
                return (total, round);
            }
            let next = bounds(psi);
            let scale = next.iter().fold(0.0f64, |a, v| a.max(*v));
            // Every bound to 1e-12 of itself (bounds below 1e-6 of the largest to 1e-18 of
            // it), so that a slipping contact's torque is its bound to that.
            let settled = next
                .iter()
                .zip(&law.bound)
                .all(|(x, y)| (x - y).abs() <= 1e-12 * x.max(1e-6 * scale));
            law.bound = next;
            if settled {
                return (total, round);
            }
        }
        total.converged = false;
        (total, max_rounds)
    }

    /// Every contact's torque where the active-set method did not solve for it, the
    /// dissipation, the base torques, the backbone: the shape.
    fn finish(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        case: Case,
        report: StepReport,
        rounds: usize,
        warm: bool,
    ) -> GridShape {
        let Case {
            grid,
            contacts,
            law,
            mut state,
            mut force,
            distributed,
            psi,
        } = case;
        let mut dissipation = 0.0;
        for (c, ct) in contacts.iter().enumerate() {
            let x = slip_of(ct, &psi, law.phi_bar[c]);
            let (b, z) = (law.bound[c], law.zeta[c]);
            if let Some(sigma) = law.saturate {
                force[c] = sigma * b;
                continue;
            }
            dissipation += b * law.work(c, x);
            if z > MIN_ZETA {
                force[c] = b * x / x.hypot(z);
                state[c] = if x == 0.0 { Slip::Stick } else { Slip::of(x) };
            } else if b == 0.0
                || (grid.fixed_value(ct.da).is_some() && grid.fixed_value(ct.db).is_some())
            {
                force[c] = if x == 0.0 { 0.0 } else { b * x.signum() };
                state[c] = if x == 0.0 { Slip::Stick } else { Slip::of(x) };
            }
        }
        let base = self.work.base_torques(&grid, &contacts, &psi, &force);
        let p = &grid.problem;
        let mut base_torque = vec![None; p.n_tubes];
        let mut offsets = vec![None; p.n_tubes];
        for (j, &tube) in p.active.iter().enumerate() {
            base_torque[tube] = Some(base[j]);
            offsets[tube] = Some(robot.tubes()[tube].length - config.extension[tube]);
        }
        let kinematics = Kinematics::new(&grid, &psi);
        let stats = Stats {
            iterations: report.iterations,
            integrations: report.active_iterations,
            steps: kinematics.steps,
            residual: report.residual,
            continuation_stages: rounds.saturating_sub(1),
            warm_started: warm,
            jacobian_determinant: None,
            restarts: 0,
            load_steps: 0,
        };
        GridShape {
            grid,
            psi,
            contacts,
            law,
            state,
            force,
            distributed,
            dissipation,
            base_torque,
            offsets,
            kinematics,
            stats,
        }
    }
}

/// How a solve on the grid begins.
pub(super) enum Begin<'a> {
    /// The frictionless state from the torsion model's solution.
    Frictionless(&'a Solution),
    /// A quasi-static step.
    Step(Start<'a>),
    /// Friction saturated one way (σ = ±1), or at a fraction σ of its bound, from a guess.
    Saturated(f64, Guess),
}

/// Where Newton's method starts on a side of the band.
pub(super) enum Guess {
    /// Nodal angles on the configuration's grid.
    Nodal(Vec<f64>),
}

/// The grid of one configuration and its contacts (shared by the two sides of the band).
pub(super) struct Layout {
    pub(super) grid: Arc<Grid>,
    contacts: Arc<Vec<Contact>>,
}

/// Everything one solve on the grid works on.
struct Case {
    grid: Arc<Grid>,
    contacts: Arc<Vec<Contact>>,
    law: Law,
    distributed: Vec<f64>,
    psi: Vec<f64>,
    state: Vec<Slip>,
    force: Vec<f64>,
}

/// Every contact's bound: its distributed part plus μ·C(ψ) at a point.
fn bounds(
    mu: f64,
    grid: &Grid,
    contacts: &[Contact],
    distributed: &[f64],
    psi: &[f64],
) -> Vec<f64> {
    contacts
        .iter()
        .zip(distributed)
        .map(|(c, d)| {
            d + if mu > 0.0 && c.point.is_some() {
                mu * contacts::couple(grid, c, psi)
            } else {
                0.0
            }
        })
        .collect()
}

/// τ × the length each contact stands for.
fn distributed_of(friction: &Friction, contacts: &[Contact]) -> Vec<f64> {
    contacts
        .iter()
        .map(|c| friction.torque_per_length * c.weight)
        .collect()
}

/// The angles of the torsion model's solution at every node (one evaluation of its state per
/// node).
pub(super) fn solution_angles(grid: &Grid, sol: &Solution) -> Vec<f64> {
    let p = &grid.problem;
    let mut psi = vec![0.0; grid.n_dof];
    for (k, &s) in grid.node_s.iter().enumerate() {
        let all = sol.psi_all(s.min(p.length));
        for j in 0..grid.node_np[k] {
            psi[grid.dof(k, j)] = all[p.active[j]]
                .or_else(|| sol.psi(p.active[j], p.ext[j]))
                .unwrap_or(0.0);
        }
    }
    psi
}

/// The angle of `history` at the material point now at every unknown's node (s − Δe of its
/// tube), the untwisted angle where the history has none.
fn history_angles(
    grid: &Grid,
    history: &dyn History,
    delta_e: &[f64],
    untwisted: &Untwisted,
) -> Vec<f64> {
    if delta_e.iter().all(|&d| d == 0.0) {
        if let Some(psi) = history.nodal(grid) {
            return psi.to_vec();
        }
    }
    let p = &grid.problem;
    let mut psi = vec![0.0; grid.n_dof];
    for (k, &s) in grid.node_s.iter().enumerate() {
        for j in 0..grid.node_np[k] {
            let tube = p.active[j];
            let back = s - delta_e.get(tube).copied().unwrap_or(0.0);
            psi[grid.dof(k, j)] = history
                .angle(tube, back)
                .or_else(|| untwisted.angle(tube, s))
                .unwrap_or(0.0);
        }
    }
    psi
}

/// `psi` with the held angles at s = 0 set to their values: a step's start.
fn hold(grid: &Grid, mut psi: Vec<f64>) -> Vec<f64> {
    for (i, v) in psi
        .iter_mut()
        .enumerate()
        .take(grid.node_np.first().copied().unwrap_or(0))
    {
        if let Some(x) = grid.fixed_value(i) {
            *v = x;
        }
    }
    psi
}

/// The previous step's contact sets as this step's start: per pair, the state of the nearest
/// node (the same node when the grid is the same).
fn warm_sets(grid: &Grid, contacts: &[Contact], prev: &GridShape) -> Vec<Slip> {
    let same = prev.grid.node_s == grid.node_s && prev.contacts.len() == contacts.len();
    if same {
        return prev.state.clone();
    }
    let (pa, na) = (&prev.grid.problem.active, &grid.problem.active);
    contacts
        .iter()
        .map(|c| {
            let s = grid.node_s[c.node];
            prev.contacts
                .iter()
                .enumerate()
                .filter(|(_, q)| pa[q.a] == na[c.a] && pa[q.b] == na[c.b])
                .min_by(|(_, x), (_, y)| {
                    let dx = (prev.grid.node_s[x.node] - s).abs();
                    let dy = (prev.grid.node_s[y.node] - s).abs();
                    dx.total_cmp(&dy)
                })
                .map_or(Slip::Stick, |(i, _)| prev.state[i])
        })
        .collect()
}
